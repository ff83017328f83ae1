// Benchmark: the paper's grid (112 frequencies in [2, 30] Hz x 60 phases in [0, 2 pi), A = 4 mm,
// N = 1) through run_sweep for each method on 1 thread and on every hardware thread, the CVODE
// schemes side by side, and min_amplitude over 50 frequencies. Prints a table and can write JSON.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "liftoff/batch.hpp"
#include "liftoff/error.hpp"
#include "liftoff/sweep.hpp"

namespace {

using clock_type = std::chrono::steady_clock;

struct Config {
  int repeat = 3;
  std::vector<int> threads;  // empty: 1 and every hardware thread
  std::string json;
  bool quick = false;
  bool schemes = true;
  bool amin = true;
  bool waveforms = true;
  bool motor = true;
  bool substrates = true;
  std::vector<liftoff::Method> methods = {liftoff::Method::cvode, liftoff::Method::exact};
};

// One timed configuration: best of `repeat` runs (the least disturbed by other load).
struct Run {
  std::string section, method, scheme;
  int threads = 1;
  std::size_t cases = 0;
  double best_s = 0.0, mean_s = 0.0;
  double steps_per_case = 0.0;
  double motor_evals_per_case = 0.0;  // the exact method's motor meter (waveforms only)
  double speedup = 1.0, efficiency = 1.0;
  bool identical = true;  // bit-identical to the 1-thread run of the same method
  std::size_t simulations = 0;
};

const char* method_name(liftoff::Method m) { return m == liftoff::Method::cvode ? "cvode" : "exact"; }
const char* scheme_name(liftoff::CvodeScheme s) {
  return s == liftoff::CvodeScheme::adams_fixed_point ? "adams+fixed-point" : "bdf+newton-dense";
}

void print_help() {
  std::printf(
      "liftoff_bench: times run_sweep and min_amplitude on the paper's grid.\n"
      "\n"
      "  paper grid   112 frequencies linspace(2, 30 Hz) x 60 phases 2 pi j / 60, A = 4 mm, N = 1\n"
      "  A_min        min_amplitude over 50 frequencies linspace(2, 30 Hz), phi = pi/2, N = 1\n"
      "\n"
      "Options:\n"
      "  --repeat N      runs per configuration; the best time is reported (default 3)\n"
      "  --threads LIST  comma-separated thread counts, e.g. 1,2,4 (default: 1 and every\n"
      "                  hardware thread); speed-up and efficiency are relative to the first\n"
      "  --method M      cvode, exact or all (default all)\n"
      "  --no-schemes    skip the single-thread CVODE Adams vs BDF comparison\n"
      "  --no-amin       skip the min_amplitude part\n"
      "  --no-waveforms  skip the waveform grids (run_batch) and the batch overhead\n"
      "  --no-motor      skip the motor meter's cost (SolverOptions::motor on against off)\n"
      "  --no-substrates skip the substrates (rigid, compliant, granular on the paper grid)\n"
      "  --quick         a 28 x 15 grid, 12 A_min frequencies and one repeat (a smoke test)\n"
      "  --json FILE     also write the results as JSON to FILE\n"
      "  --help          this text\n"
      "\n"
      "Each sweep is checked bit-identical to the first thread count's. Targets (issue 4):\n"
      "2 threads >= 1.85 x 1 thread; the paper grid < 0.5 s with CVODE on 2 threads.\n");
}

std::vector<int> parse_list(const char* text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const int n = std::atoi(item.c_str());
    if (n <= 0) throw liftoff::InvalidArgument("--threads: '" + item + "' is not a positive count");
    out.push_back(n);
  }
  return out;
}

Config parse(int argc, char** argv) {
  Config c;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) throw liftoff::InvalidArgument(a + ": needs a value");
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      print_help();
      std::exit(0);
    } else if (a == "--repeat") {
      c.repeat = std::max(1, std::atoi(value()));
    } else if (a == "--threads") {
      c.threads = parse_list(value());
    } else if (a == "--json") {
      c.json = value();
    } else if (a == "--quick") {
      c.quick = true;
      c.repeat = 1;
    } else if (a == "--no-schemes") {
      c.schemes = false;
    } else if (a == "--no-amin") {
      c.amin = false;
    } else if (a == "--no-waveforms") {
      c.waveforms = false;
    } else if (a == "--no-substrates") {
      c.substrates = false;
    } else if (a == "--no-motor") {
      c.motor = false;
    } else if (a == "--method") {
      const std::string m = value();
      if (m == "cvode") c.methods = {liftoff::Method::cvode};
      else if (m == "exact") c.methods = {liftoff::Method::exact};
      else if (m != "all") throw liftoff::InvalidArgument("--method: '" + m + "' is not cvode, exact or all");
    } else {
      throw liftoff::InvalidArgument("unknown option '" + a + "' (see --help)");
    }
  }
  if (c.threads.empty()) {
    c.threads = {1};
    const int hw = int(std::max(1u, std::thread::hardware_concurrency()));
    if (hw > 1) c.threads.push_back(hw);
  }
  return c;
}

std::vector<double> linspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(n == 1 ? lo : lo + (hi - lo) * i / (n - 1));
  return v;
}

liftoff::Grid paper_grid(bool quick) {
  liftoff::Grid grid;
  const int nf = quick ? 28 : 112;
  const int np = quick ? 15 : 60;
  grid.frequency = linspace(2.0, 30.0, nf);
  grid.phase.clear();
  for (int j = 0; j < np; ++j) grid.phase.push_back(2.0 * M_PI * j / np);
  grid.amplitude = {0.004};
  grid.cycles = {1.0};
  return grid;
}

double seconds_since(clock_type::time_point t0) {
  return std::chrono::duration<double>(clock_type::now() - t0).count();
}

// Times run_sweep on `grid`; keeps the last result in `out` for the identity check.
Run time_sweep(const liftoff::Grid& grid, const liftoff::SolverOptions& solver, int threads, int repeat,
               liftoff::SweepResult& out) {
  liftoff::SweepOptions options;
  options.threads = threads;
  Run run;
  run.threads = threads;
  run.cases = grid.size();
  run.best_s = 1e300;
  double total = 0.0;
  for (int r = 0; r < repeat; ++r) {
    const auto t0 = clock_type::now();
    out = liftoff::run_sweep(grid, {}, solver, options);
    const double s = seconds_since(t0);
    run.best_s = std::min(run.best_s, s);
    total += s;
  }
  run.mean_s = total / repeat;
  double steps = 0.0;
  for (std::uint32_t s : out.steps) steps += s;
  run.steps_per_case = steps / double(run.cases);
  return run;
}

void print_run(const Run& r) {
  std::printf("  %-6s %-18s %3d thr %9.4f s %10.0f cases/s %8.2f us/case %7.1f steps/case  x%5.2f  eff %5.1f%%  %s\n",
              r.method.c_str(), r.scheme.c_str(), r.threads, r.best_s, double(r.cases) / r.best_s,
              1e6 * r.best_s / double(r.cases), r.steps_per_case, r.speedup, 100.0 * r.efficiency,
              r.identical ? "bit-identical" : "DIFFERS");
}

// The paper grid for one method on each thread count, checked against the first count.
void bench_threads(const Config& cfg, liftoff::Method method, std::vector<Run>& runs) {
  const liftoff::Grid grid = paper_grid(cfg.quick);
  liftoff::SolverOptions solver;
  solver.method = method;
  liftoff::SweepResult reference, result;
  double base = 0.0;
  for (std::size_t k = 0; k < cfg.threads.size(); ++k) {
    Run r = time_sweep(grid, solver, cfg.threads[k], cfg.repeat, k == 0 ? reference : result);
    r.section = "paper_grid";
    r.method = method_name(method);
    r.scheme = method == liftoff::Method::cvode ? scheme_name(solver.scheme) : "-";
    if (k == 0) base = r.best_s;
    r.speedup = base / r.best_s;
    r.efficiency = r.speedup * cfg.threads[0] / cfg.threads[k];
    r.identical = k == 0 || liftoff::bitwise_equal(reference, result);
    print_run(r);
    runs.push_back(r);
  }
}

// Adams + fixed point against BDF + Newton on one thread (the comparison the first bench made).
void bench_schemes(const Config& cfg, std::vector<Run>& runs) {
  const liftoff::Grid grid = paper_grid(cfg.quick);
  liftoff::SweepResult out;
  double adams = 0.0;
  for (auto scheme : {liftoff::CvodeScheme::adams_fixed_point, liftoff::CvodeScheme::bdf_newton_dense}) {
    liftoff::SolverOptions solver;
    solver.method = liftoff::Method::cvode;
    solver.scheme = scheme;
    Run r = time_sweep(grid, solver, 1, cfg.repeat, out);
    r.section = "cvode_schemes";
    r.method = "cvode";
    r.scheme = scheme_name(scheme);
    double h_sum = 0.0;
    for (double h : out.h_max) h_sum += h;
    if (scheme == liftoff::CvodeScheme::adams_fixed_point) adams = r.best_s;
    r.speedup = adams / r.best_s;
    print_run(r);
    std::printf("  %-25s sum h_max %.9f m\n", "", h_sum);
    runs.push_back(r);
  }
}

// min_amplitude over 50 frequencies (the experiment's bisection) on each thread count.
void bench_amin(const Config& cfg, liftoff::Method method, std::vector<Run>& runs) {
  const std::vector<double> f = linspace(2.0, 30.0, cfg.quick ? 12 : 50);
  liftoff::SolverOptions solver;
  solver.method = method;
  std::vector<double> reference;
  double base = 0.0;
  for (std::size_t k = 0; k < cfg.threads.size(); ++k) {
    liftoff::SweepOptions options;
    options.threads = cfg.threads[k];
    Run r;
    r.section = "min_amplitude";
    r.method = method_name(method);
    r.scheme = method == liftoff::Method::cvode ? scheme_name(solver.scheme) : "-";
    r.threads = cfg.threads[k];
    r.cases = f.size();
    r.best_s = 1e300;
    double total = 0.0;
    liftoff::MinAmplitudeResult res;
    for (int i = 0; i < cfg.repeat; ++i) {
      const auto t0 = clock_type::now();
      res = liftoff::min_amplitude_grid(f, {0.5 * M_PI}, {1.0}, {}, {}, solver, options);
      const double s = seconds_since(t0);
      r.best_s = std::min(r.best_s, s);
      total += s;
    }
    r.mean_s = total / cfg.repeat;
    r.simulations = res.simulations;
    if (k == 0) {
      base = r.best_s;
      reference = res.amplitude_min;
    }
    r.speedup = base / r.best_s;
    r.efficiency = r.speedup * cfg.threads[0] / cfg.threads[k];
    r.identical = reference.size() == res.amplitude_min.size() &&
                  std::memcmp(reference.data(), res.amplitude_min.data(), reference.size() * sizeof(double)) == 0;
    std::printf("  %-6s %3d thr %9.4f s for %zu frequencies (%zu cases, %.1f us/case)  x%5.2f  eff %5.1f%%  %s\n",
                r.method.c_str(), r.threads, r.best_s, r.cases, r.simulations, 1e6 * r.best_s / double(r.simulations),
                r.speedup, 100.0 * r.efficiency, r.identical ? "bit-identical" : "DIFFERS");
    runs.push_back(r);
  }
}

// The C2 cubic spline through n + 1 equally spaced samples of a sine, clamped to its end
// velocities (scipy's CubicSpline(bc_type=((1, v0), (1, vT))), by the tridiagonal system for the
// knots' slopes).
liftoff::PiecewisePolynomial clamped_spline(const liftoff::Actuation& sine, int n) {
  const double T = sine.duration(), h = T / n;
  std::vector<double> t(n + 1), y(n + 1), m(n + 1);
  for (int i = 0; i <= n; ++i) {
    t[i] = T * i / n;
    y[i] = sine.at(t[i]).x;
  }
  m[0] = sine.at(0.0).v;
  m[n] = sine.at(T).v;
  // h m[i-1] + 4 h m[i] + h m[i+1] = 3 (y[i+1] - y[i-1]) for the interior slopes (Thomas' algorithm).
  std::vector<double> c(n + 1, 0.0), d(n + 1, 0.0);
  for (int i = 1; i < n; ++i) {
    const double rhs = 3.0 * (y[i + 1] - y[i - 1]) / h - (i == 1 ? m[0] : 0.0) - (i == n - 1 ? m[n] : 0.0);
    const double denom = 4.0 - (i > 1 ? c[i - 1] : 0.0);
    c[i] = 1.0 / denom;
    d[i] = (rhs - (i > 1 ? d[i - 1] : 0.0)) / denom;
  }
  for (int i = n - 1; i >= 1; --i) m[i] = d[i] - (i < n - 1 ? c[i] * m[i + 1] : 0.0);
  liftoff::PiecewisePolynomial p;
  p.breakpoints = t;
  p.coefficients.assign(4, std::vector<double>(n));
  for (int i = 0; i < n; ++i) {
    p.coefficients[0][i] = (2.0 * (y[i] - y[i + 1]) + h * (m[i] + m[i + 1])) / (h * h * h);
    p.coefficients[1][i] = (3.0 * (y[i + 1] - y[i]) - h * (2.0 * m[i] + m[i + 1])) / (h * h);
    p.coefficients[2][i] = m[i];
    p.coefficients[3][i] = y[i];
  }
  return p;
}

// The paper grid's drives as waveforms of one family: the sine itself, harmonics with K = 4 (the
// sine as the first term, three smaller ones), and the sine's 16-piece clamped cubic spline.
std::vector<liftoff::Waveform> waveform_grid(const liftoff::Grid& grid, const std::string& family) {
  std::vector<liftoff::Waveform> out;
  for (double f : grid.frequency) {
    for (double phi : grid.phase) {
      liftoff::Actuation sine;
      sine.frequency = f;
      sine.phase = phi;
      if (family == "sine") {
        out.emplace_back(sine);
      } else if (family == "harmonics") {
        liftoff::Harmonics h;
        h.frequency = f;
        h.amplitudes = {0.004, 0.001, 0.0005, 0.00025};
        h.phases = {phi, 0.3, 1.1, 2.0};
        out.emplace_back(h);
      } else {
        out.emplace_back(clamped_spline(sine, 16));
      }
    }
  }
  return out;
}

// Each family on the paper grid through run_batch, one thread, beside the sine in the same run:
// CVODE, the exact method, and the exact method with the motor's meter off (SolverOptions::motor),
// which shows the meter's share. The repeats go round the three families in turn, so that a change
// of the machine's load falls on all of them alike; each family's best is reported.
void bench_waveforms(const Config& cfg, std::vector<Run>& runs) {
  const liftoff::Grid grid = paper_grid(cfg.quick);
  liftoff::SweepOptions one;
  one.threads = 1;
  const char* families[] = {"sine", "harmonics", "ppoly"};
  std::vector<liftoff::Waveform> waves[3];
  for (int f = 0; f < 3; ++f) waves[f] = waveform_grid(grid, families[f]);
  struct Variant {
    const char* name;
    liftoff::Method method;
    bool motor;
  };
  for (const Variant v : {Variant{"cvode", liftoff::Method::cvode, true}, Variant{"exact", liftoff::Method::exact, true},
                          Variant{"exact-nomotor", liftoff::Method::exact, false}}) {
    liftoff::SolverOptions solver;
    solver.method = v.method;
    solver.motor = v.motor;
    double best[3] = {1e300, 1e300, 1e300};
    liftoff::SweepResult out[3];
    for (int k = 0; k < cfg.repeat; ++k) {
      for (int f = 0; f < 3; ++f) {
        const auto t0 = clock_type::now();
        out[f] = liftoff::run_batch(liftoff::RobotParams{}, waves[f], solver, one);
        best[f] = std::min(best[f], seconds_since(t0));
      }
    }
    for (int f = 0; f < 3; ++f) {
      Run r;
      r.section = "waveforms";
      r.method = v.name;
      r.scheme = families[f];
      r.cases = waves[f].size();
      r.best_s = best[f];
      double steps = 0.0;
      for (std::uint32_t n : out[f].steps) steps += n;
      r.steps_per_case = steps / double(r.cases);
      if (v.method == liftoff::Method::exact && v.motor) {
        // The meter's evaluations of F_m and P_m, from one untimed pass.
        liftoff::Simulator sim(solver);
        liftoff::JumpResult res;
        double motor = 0.0;
        for (const liftoff::Waveform& w : waves[f]) {
          sim.run(liftoff::RobotParams{}, w, res);
          motor += double(res.stats.motor_evals);
        }
        r.motor_evals_per_case = motor / double(r.cases);
      }
      r.speedup = best[f] / best[0];  // here: the time relative to the sine's in the same run
      std::printf("  %-13s %-10s %9.4f s %8.2f us/case %7.1f %s/case", r.method.c_str(), families[f], r.best_s,
                  1e6 * r.best_s / double(r.cases), r.steps_per_case, v.method == liftoff::Method::cvode ? "steps" : "evals");
      if (r.motor_evals_per_case > 0.0) std::printf(" %6.1f motor evals/case", r.motor_evals_per_case);
      else std::printf("                       ");
      std::printf("  x%5.2f the sine's time\n", r.speedup);
      runs.push_back(r);
    }
  }
}

// The motor meter's cost: the paper grid on one Simulator with SolverOptions::motor off and on,
// side by side, with the meter's evaluations per case (its results are in every other row).
void bench_motor(const Config& cfg, std::vector<Run>& runs) {
  const liftoff::Grid grid = paper_grid(cfg.quick);
  for (const liftoff::Method method : cfg.methods) {
    double off_s = 0.0;
    for (const bool motor : {false, true}) {
      liftoff::SolverOptions solver;
      solver.method = method;
      solver.motor = motor;
      liftoff::Simulator sim(solver);
      liftoff::JumpResult r;
      Run run;
      run.section = "motor";
      run.method = method_name(method);
      run.scheme = motor ? "motor on" : "motor off";
      run.cases = grid.size();
      run.best_s = 1e300;
      double evals = 0.0, steps = 0.0;
      for (int k = 0; k < cfg.repeat; ++k) {
        evals = steps = 0.0;
        const auto t0 = clock_type::now();
        for (std::size_t i = 0; i < grid.size(); ++i) {
          const liftoff::GridCase c = grid.at(i);
          sim.run(liftoff::RobotParams{}, c.actuation, r);
          evals += double(r.stats.motor_evals);
          steps += double(r.stats.steps);
        }
        run.best_s = std::min(run.best_s, seconds_since(t0));
      }
      run.steps_per_case = steps / double(run.cases);
      if (!motor) off_s = run.best_s;
      run.speedup = run.best_s / off_s;  // here: the time relative to the meter off
      std::printf("  %-6s %-10s %9.4f s %8.2f us/case %7.1f steps/case %7.1f meter evaluations/case  x%5.2f off's time\n",
                  run.method.c_str(), run.scheme.c_str(), run.best_s, 1e6 * run.best_s / double(run.cases),
                  run.steps_per_case, evals / double(run.cases), run.speedup);
      runs.push_back(run);
    }
  }
}

// The paper grid on each substrate through one Simulator per substrate, 1 thread: rigid ground
// on CVODE (the baseline the ratios are to) and on the exact method, the study's compliant
// platform (m_s = m, k_s = k, zeta_s = 0.05) and the default granular bed, in one run.
void bench_substrates(const Config& cfg, std::vector<Run>& runs) {
  const liftoff::Grid grid = paper_grid(cfg.quick);
  const liftoff::RobotParams rigid;
  liftoff::CompliantPlatform platform;
  platform.m_s = rigid.mass();
  platform.k_s = rigid.k;
  platform.zeta_s = 0.05;
  struct Row {
    const char* name;
    liftoff::Substrate substrate;
    liftoff::Method method;
    liftoff::NonstiffScheme nonstiff;
  };
  // Each substrate's default first, then the other non-stiff scheme (issue 15: report both).
  using liftoff::NonstiffScheme;
  const Row rows[] = {
      {"rigid", liftoff::Substrate(), liftoff::Method::cvode, NonstiffScheme::automatic},
      {"rigid", liftoff::Substrate(), liftoff::Method::exact, NonstiffScheme::automatic},
      {"compliant", liftoff::Substrate(platform), liftoff::Method::cvode, NonstiffScheme::automatic},
      {"compl.+adams", liftoff::Substrate(platform), liftoff::Method::cvode, NonstiffScheme::cvode_adams},
      {"granular", liftoff::Substrate(liftoff::GranularBed{}), liftoff::Method::cvode, NonstiffScheme::automatic},
      {"gran.+adams", liftoff::Substrate(liftoff::GranularBed{}), liftoff::Method::cvode, NonstiffScheme::cvode_adams}};
  double base = 0.0;
  for (const Row& row : rows) {
    liftoff::RobotParams robot = rigid;
    robot.substrate = row.substrate;
    liftoff::SolverOptions solver;
    solver.method = row.method;
    solver.nonstiff = row.nonstiff;
    liftoff::Simulator sim(solver);
    liftoff::JumpResult r;
    Run run;
    run.section = "substrates";
    run.method = method_name(row.method);
    run.scheme = row.name;
    run.cases = grid.size();
    run.best_s = 1e300;
    double steps = 0.0, rhs = 0.0;
    for (int k = 0; k < cfg.repeat; ++k) {
      steps = rhs = 0.0;
      const auto t0 = clock_type::now();
      for (std::size_t i = 0; i < grid.size(); ++i) {
        sim.run(robot, grid.at(i).actuation, r);
        steps += double(r.stats.steps);
        rhs += double(r.stats.rhs_evals);
      }
      run.best_s = std::min(run.best_s, seconds_since(t0));
    }
    run.steps_per_case = steps / double(run.cases);
    if (base == 0.0) base = run.best_s;
    run.speedup = run.best_s / base;  // here: the time relative to rigid ground on CVODE
    std::printf("  %-12s %-6s %9.4f s %8.2f us/case %7.1f steps/case %7.1f rhs/case  x%5.2f rigid CVODE's time\n",
                row.name, run.method.c_str(), run.best_s, 1e6 * run.best_s / double(run.cases), run.steps_per_case,
                rhs / double(run.cases), run.speedup);
    runs.push_back(run);
  }
}

// A batch of 100 exact sine cases through run_batch against the same cases in a plain loop over
// one Simulator: the batch's own cost (validation, the pool, the result columns) per batch.
void bench_batch_overhead(const Config& cfg, std::vector<Run>& runs) {
  std::vector<liftoff::Waveform> waves;
  for (int i = 0; i < 100; ++i) {
    liftoff::Actuation a;
    a.frequency = 4.0 + 0.2 * i;
    a.phase = 0.05 * i;
    waves.emplace_back(a);
  }
  liftoff::SolverOptions solver;
  solver.method = liftoff::Method::exact;
  const int reps = cfg.quick ? 20 : 200;
  double loop_best = 1e300;
  liftoff::Simulator sim(solver);
  liftoff::JumpResult result;
  for (int k = 0; k < reps; ++k) {
    const auto t0 = clock_type::now();
    for (const auto& w : waves) sim.run(liftoff::RobotParams{}, w, result);
    loop_best = std::min(loop_best, seconds_since(t0));
  }
  std::printf("  loop over Simulator::run: %8.1f us per 100 cases (best of %d)\n", 1e6 * loop_best, reps);
  for (int threads : cfg.threads) {
    liftoff::SweepOptions options;
    options.threads = threads;
    double best = 1e300;
    for (int k = 0; k < reps; ++k) {
      const auto t0 = clock_type::now();
      const liftoff::SweepResult out = liftoff::run_batch(liftoff::RobotParams{}, waves, solver, options);
      best = std::min(best, seconds_since(t0));
    }
    Run r;
    r.section = "batch_overhead";
    r.method = "exact";
    r.scheme = "100 sines";
    r.threads = threads;
    r.cases = waves.size();
    r.best_s = best;
    r.speedup = loop_best / best;
    std::printf("  run_batch, %d thr:         %8.1f us per 100 cases (best of %d), x%.2f the loop's speed\n", threads,
                1e6 * best, reps, r.speedup);
    runs.push_back(r);
  }
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one.empty() ? "null" : one;
}

void write_json(const Config& cfg, const std::vector<Run>& runs, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw liftoff::InvalidArgument("--json: cannot write '" + path + "'");
  out << "{\n  \"hardware_threads\": " << std::thread::hardware_concurrency() << ",\n";
  out << "  \"load_average_1min\": " << load_average() << ",\n";
  out << "  \"repeat\": " << cfg.repeat << ",\n  \"quick\": " << (cfg.quick ? "true" : "false") << ",\n";
  out << "  \"runs\": [\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const Run& r = runs[i];
    char line[720];
    std::snprintf(line, sizeof line,
                  "    {\"section\": \"%s\", \"method\": \"%s\", \"scheme\": \"%s\", \"threads\": %d, "
                  "\"cases\": %zu, \"best_s\": %.6g, \"mean_s\": %.6g, \"cases_per_s\": %.6g, "
                  "\"us_per_case\": %.6g, \"steps_per_case\": %.6g, \"motor_evals_per_case\": %.6g, \"speedup\": %.4f, \"efficiency\": %.4f, "
                  "\"bit_identical\": %s, \"simulations\": %zu}%s\n",
                  r.section.c_str(), r.method.c_str(), r.scheme.c_str(), r.threads, r.cases, r.best_s, r.mean_s,
                  double(r.cases) / r.best_s, 1e6 * r.best_s / double(r.cases), r.steps_per_case, r.motor_evals_per_case, r.speedup,
                  r.efficiency, r.identical ? "true" : "false", r.simulations, i + 1 < runs.size() ? "," : "");
    out << line;
  }
  out << "  ]\n}\n";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Config cfg = parse(argc, argv);
    const std::vector<liftoff::Method>& methods = cfg.methods;
    const liftoff::Grid grid = paper_grid(cfg.quick);
    std::printf("liftoff_bench: %u hardware threads, best of %d, load average %s\n",
                std::thread::hardware_concurrency(), cfg.repeat, load_average().c_str());
    std::vector<Run> runs;
    std::printf("\npaper grid: %zu frequencies x %zu phases = %zu cases, A = 4 mm, N = 1\n", grid.frequency.size(),
                grid.phase.size(), grid.size());
    for (auto m : methods) bench_threads(cfg, m, runs);
    if (cfg.schemes) {
      std::printf("\nCVODE schemes, 1 thread (speed-up relative to Adams):\n");
      bench_schemes(cfg, runs);
    }
    if (cfg.waveforms) {
      std::printf("\nwaveforms on the paper grid through run_batch, 1 thread (harmonics K = 4; ppoly: the sine's "
                  "16-piece clamped cubic spline), ratios to the sine within each method:\n");
      bench_waveforms(cfg, runs);
      std::printf("\nbatch overhead: 100 exact cases\n");
      bench_batch_overhead(cfg, runs);
    }
    if (cfg.motor) {
      std::printf("\nthe motor meter, 1 thread: SolverOptions::motor off and on (the default)\n");
      bench_motor(cfg, runs);
    }
    if (cfg.substrates) {
      std::printf("\nsubstrates on the paper grid, 1 thread (compliant: m_s = m, k_s = k, zeta_s = 0.05; granular: the "
                  "default bed; +adams: CVODE's Adams on the non-stiff phases instead of the default Dormand-Prince), times relative to rigid ground on CVODE:\n");
      bench_substrates(cfg, runs);
    }
    if (cfg.amin) {
      std::printf("\nmin_amplitude: phi = pi/2, N = 1, resolution 6.25 um, amplitude_max 6.4 mm\n");
      for (auto m : methods) bench_amin(cfg, m, runs);
    }
    bool all_identical = true;
    for (const Run& r : runs) all_identical = all_identical && r.identical;
    std::printf("\nresults across thread counts: %s\n", all_identical ? "bit-identical" : "DIFFER");
    if (!cfg.json.empty()) {
      write_json(cfg, runs, cfg.json);
      std::printf("wrote %s\n", cfg.json.c_str());
    }
    return all_identical ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "liftoff_bench: %s\n", e.what());
    return 2;
  }
}
