// The exact method on the harmonics and ppoly families (exact_wave_*.cpp): against CVODE at rtol
// 1e-11 on random waveforms, against the exact sine it reduces to, a spline converging to the sine,
// the flight's closed form, the trajectory (no crossing of x = 0 unreported), and bad numbers.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "liftoff/error.hpp"
#include "test_exact_support.hpp"
#include "wave_random_support.hpp"
#include "waveform_support.hpp"

using namespace liftoff;
using namespace liftoff::test;

namespace {

// Fewer random cases under a sanitizer (the suite runs there twice more on 2 cores); the Release
// run keeps the 2000 a family that the issue asks for.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr int kRandomCases = 300;
#else
constexpr int kRandomCases = 2000;
#endif

// A flight counts as grazing below this apex [m], or below this take-off speed [m/s]: the lift-off
// was within micrometres of tangent, so n_flights and h_max depend on the states' last digits.
constexpr double kGrazingSpeed = 1e-3;

bool grazing(const JumpResult& r) {
  for (const Flight& f : r.flights)
    if (!(f.apex >= kGrazingApex) || !(std::fabs(f.v_takeoff) >= kGrazingSpeed)) return true;
  return false;
}

double relative(double a, double b) {
  const double scale = std::fmax(std::fabs(a), std::fabs(b));
  return scale > 0.0 ? std::fabs(a - b) / scale : 0.0;
}

bool agree(const JumpResult& a, const JumpResult& b) {
  return a.status == b.status && a.n_flights == b.n_flights && a.mode == b.mode && relative(a.h_max, b.h_max) <= 1e-8;
}

std::string summary(const Waveform& w, const RobotParams& r, const JumpResult& ex, const JumpResult& cv) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%s, %d pieces, T %.6g | zeta %.3g e %.2g k %.5g | exact h %.12g n %d %s %s | cvode h %.12g n %d %s %s",
                w.family(), w.pieces(), w.duration(), r.damping_ratio(), r.e, r.k, ex.h_max, ex.n_flights,
                to_string(ex.mode), to_string(ex.status), cv.h_max, cv.n_flights, to_string(cv.mode), to_string(cv.status));
  return buf;
}

// Whether CVODE's own trajectory, sampled every 10 us from its steps' interpolants, shows x more
// than 1e-9 m on the wrong side of 0 (below it in the air, above it on the ground): a crossing it
// stepped over, its root test seeing only the steps' ends.
bool cvode_crossed_unreported(const RobotParams& robot, const Waveform& w) {
  SolverOptions o = tight_cvode();
  o.trajectory = true;
  o.sample_interval = 1e-5;
  const JumpResult r = simulate(robot, w, o);
  const Trajectory& tr = r.trajectory;
  for (std::size_t k = 0; k < tr.size(); ++k)
    if (tr.on_ground[k] ? tr.x[k] > 1e-9 : tr.x[k] < -1e-9) return true;
  return false;
}

// Exact against CVODE on kRandomCases waveforms from `make`. Outside agreement (status, flights and
// mode identical, h_max to 1e-8) a case is explained, in this order, as:
// - CVODE-limited: CVODE at rtol 1e-13 agrees, or has the same flights and mode and is at least
//   5 x closer to the exact h_max than at rtol 1e-11 (converging to it), or within 2e-12 m of it
//   (a low hop, whose 1e-8 is below CVODE's absolute accuracy there);
// - a maximum CVODE stepped over: the flights match, the exact method's highest apex is higher
//   than CVODE's and is a point of CVODE's own flight, by the centre of mass's closed form from
//   CVODE's lift-off state (ballistic_x) to 1e-8: v turned negative and back inside one step;
// - a crossing CVODE stepped over: its own trajectory is on the wrong side of 0 somewhere
//   (cvode_crossed_unreported), a hop or a landing inside one step;
// - near-grazing: a flight in either result below kGrazingApex or with a take-off below
//   kGrazingSpeed, where the lift-off's sign hangs on round-off.
// Anything else fails. Each kind is counted, and the counts must stay small.
struct Tally {
  int cases = 0, lifted = 0, multi = 0, impulses = 0, cvode_limited = 0, converging = 0, missed = 0, crossed = 0, grazing = 0,
      failures = 0;
  double worst = 0.0;
};

template <class Make>
Tally compare_family(std::mt19937_64& rng, Make&& make) {
  Simulator ex(exact_options()), cv(tight_cvode()), ref(reference_options());
  Tally n;
  for (int i = 0; i < kRandomCases; ++i) {
    const RobotParams robot = random_wave_robot(rng);
    const Waveform w = make(rng, robot.natural_frequency());
    const JumpResult a = ex.run(robot, w), b = cv.run(robot, w);
    ++n.cases;
    n.lifted += a.n_flights > 0;
    n.multi += a.n_flights > 1;
    n.impulses += a.n_impulses > 2;
    REQUIRE(a.method == Method::exact);
    if (agree(a, b)) {
      n.worst = std::fmax(n.worst, relative(a.h_max, b.h_max));
      continue;
    }
    const JumpResult c = ref.run(robot, w);
    const bool same = a.status == c.status && a.n_flights == c.n_flights && a.mode == c.mode &&
                      b.status == c.status && b.n_flights == c.n_flights && b.mode == c.mode;
    const double d_ref = std::fabs(a.h_max - c.h_max), d_cv = std::fabs(a.h_max - b.h_max);
    if (agree(a, c)) {
      ++n.cvode_limited;
      continue;
    }
    if (same && (d_ref <= 0.2 * d_cv || d_ref <= 2e-12)) {
      ++n.converging;
      WARN("CVODE converging (rtol 1e-13: h " << c.h_max << "): " << summary(w, robot, a, b));
      continue;
    }
    if (a.status == b.status && a.n_flights == b.n_flights && a.h_max > b.h_max) {
      std::size_t k = 0;  // the exact method's highest flight
      for (std::size_t j = 1; j < a.flights.size(); ++j)
        if (a.flights[j].apex > a.flights[k].apex) k = j;
      const Flight &fa = a.flights[k], &fb = b.flights[k];
      const double x = ballistic_x(robot, w, fb.t_liftoff, fb.v_takeoff, fa.t_apex);
      if (relative(x, fa.apex) <= 1e-8 && !(fa.t_apex > fb.t_touchdown)) {
        ++n.missed;
        WARN("CVODE stepped over a maximum (closed form " << x << "): " << summary(w, robot, a, b));
        continue;
      }
    }
    if (cvode_crossed_unreported(robot, w)) {
      ++n.crossed;
      WARN("CVODE stepped over a crossing of x = 0: " << summary(w, robot, a, b));
      continue;
    }
    if (grazing(a) || grazing(b)) {
      ++n.grazing;
      WARN("near-grazing: " << summary(w, robot, a, b));
      continue;
    }
    ++n.failures;
    FAIL_CHECK("disagreement: " << summary(w, robot, a, b) << " | rtol 1e-13: h " << c.h_max << " n " << c.n_flights);
  }
  return n;
}

void check_tally(const Tally& n, const char* family) {
  const auto line = [&] {
    std::ostringstream o;
    o << family << " exact vs CVODE: " << n.cases << " cases, " << n.lifted << " lifted off, " << n.multi
      << " with several flights, " << n.impulses << " with interior impulses; CVODE-limited " << n.cvode_limited
      << " (agreeing at rtol 1e-13) and " << n.converging << " (converging), CVODE stepped over a maximum " << n.missed << ", over a crossing " << n.crossed << ", near-grazing "
      << n.grazing << "; worst relative h_max difference elsewhere " << n.worst;
    return o.str();
  };
  INFO(line());
  CHECK(n.failures == 0);
  CHECK(n.cvode_limited <= n.cases / 20);
  CHECK(n.converging <= n.cases / 200);
  CHECK(n.missed + n.crossed <= n.cases / 100);
  CHECK(n.grazing <= n.cases / 200);
  CHECK(n.lifted >= n.cases / 2);
  CHECK(n.multi >= n.cases / 10);
  WARN(line());
}

}  // namespace

TEST_CASE("exact vs CVODE (rtol 1e-11) on 2000 random harmonics: modes, flights, h_max to 1e-8", "[exact][waves][cvode]") {
  std::mt19937_64 rng(20261217);
  const Tally n = compare_family(rng, [](std::mt19937_64& g, double f0) { return Waveform(random_harmonics(g, f0)); });
  check_tally(n, "harmonics");
}

TEST_CASE("exact vs CVODE (rtol 1e-11) on 2000 random ppoly: modes, flights, h_max to 1e-8", "[exact][waves][cvode]") {
  std::mt19937_64 rng(20261218);
  int kinds[4] = {0, 0, 0, 0};
  const Tally n = compare_family(rng, [&](std::mt19937_64& g, double f0) {
    PolyKind kind;
    const PiecewisePolynomial p = random_ppoly(g, f0, &kind);
    ++kinds[int(kind)];
    return Waveform(p);
  });
  check_tally(n, "ppoly");
  for (const int k : kinds) CHECK(k >= n.cases / 8);  // every kind well represented
  CHECK(n.impulses >= n.cases / 5);
}

TEST_CASE("a one-term harmonics is the exact sine to round-off", "[exact][waves]") {
  // Other forms of the same closed forms: h_max, times and powers to 1e-12, events one for one.
  Simulator ex(exact_options());
  std::mt19937_64 rng(7);
  int lifted = 0;
  for (int i = 0; i < 300; ++i) {
    const RobotParams robot = random_wave_robot(rng);
    const double f0 = robot.natural_frequency();
    // A fifth within 10% of f0, where the light regime takes the divided differences.
    const double ratio = i % 5 == 0 ? 0.9 + 0.2 * uniform(rng) : 0.25 + 2.25 * uniform(rng);
    const Actuation sine = drive(ratio * f0, 2.0 * M_PI * uniform(rng), 0.0005 + 0.0075 * uniform(rng), 0.5 + 2.5 * uniform(rng));
    const JumpResult a = ex.run(robot, sine), b = ex.run(robot, Waveform(one_term(sine)));
    INFO(summary(Waveform(one_term(sine)), robot, b, a));
    REQUIRE(a.status == b.status);
    REQUIRE(a.n_flights == b.n_flights);
    REQUIRE(a.events.size() == b.events.size());
    CHECK(a.mode == b.mode);
    CHECK(relative(a.h_max, b.h_max) <= 1e-12);
    for (std::size_t e = 0; e < a.events.size(); ++e) {
      CHECK(a.events[e].kind == b.events[e].kind);
      CHECK(std::fabs(a.events[e].t - b.events[e].t) <= 1e-13 * std::fmax(1.0, a.events[e].t));
    }
    CHECK(relative(a.peak_power, b.peak_power) <= 1e-12);
    CHECK(relative(a.peak_power_lab, b.peak_power_lab) <= 1e-10);
    CHECK(relative(a.motor_work, b.motor_work) <= 1e-9);
    lifted += a.n_flights > 0;
  }
  CHECK(lifted >= 150);
}

TEST_CASE("exact: a fine spline of the sine approaches the sine", "[exact][waves]") {
  // Cubic Hermite interpolants on n pieces: h_max's error falls at least 3 x per halving (16 x, n^-4,
  // for most drives); peak_power_lab, whose peak moves from piece to piece as x_a'' (second-order
  // accurate) errs by turns on either side, stays below 4 / n^2.
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  Simulator ex(exact_options());
  for (const Actuation& sine : {drive(0.72 * f0, M_PI / 2), drive(1.55 * f0, 1.5 * M_PI), drive(0.9 * f0, 0.0), drive(2.2 * f0, 4.5)}) {
    const JumpResult ref = ex.run(robot, sine);
    REQUIRE(ref.n_flights > 0);
    double previous = INFINITY;
    for (const int n : {8, 16, 32, 64, 128, 256}) {
      const JumpResult r = ex.run(robot, Waveform(hermite_of(sine, n)));
      const double err = relative(r.h_max, ref.h_max), err_lab = relative(r.peak_power_lab, ref.peak_power_lab);
      INFO("f " << sine.frequency << ", phi " << sine.phase << ", " << n << " pieces: h_max error " << err
                << ", peak_power_lab error " << err_lab);
      CHECK(r.mode == ref.mode);
      CHECK(r.n_flights == ref.n_flights);
      CHECK(err < previous / 3.0);
      CHECK(err_lab < 4.0 / (n * n));
      previous = err;
    }
    CHECK(previous < 1e-7);
  }
}

TEST_CASE("exact: in a flight with no contact x is the centre of mass's parabola minus (m_a/m) x_a", "[exact][waves]") {
  // Far above the ground: x = x_cm0 - g t^2 / 2 - (m_a/m) x_a(t) at every sample, impulses included.
  const RobotParams robot;
  const double ma_m = robot.m_a / robot.mass();
  SolverOptions o = exact_options();
  o.initial_state = State{2.0, 0.0};
  o.trajectory = true;
  o.sample_interval = 1e-3;
  Harmonics h = one_term(drive(13.0, 0.3, 0.003, 2.0));
  h.amplitudes.push_back(0.002);
  h.phases.push_back(2.0);
  h.amplitudes.push_back(0.0005);
  h.phases.push_back(4.0);
  for (const Waveform& w : {Waveform(h), Waveform(triangle(0.002, 0.04, 4))}) {
    const JumpResult r = simulate(robot, w, o);
    INFO(w.family());
    const double xa0 = w.position(0.0);
    double worst = 0.0;
    const Trajectory& tr = r.trajectory;
    for (std::size_t i = 0; i < tr.size() && tr.t[i] <= w.duration(); ++i) {
      const double t = tr.t[i], xcm = 2.0 + ma_m * xa0 - 0.5 * robot.g * t * t;
      worst = std::fmax(worst, std::fabs(tr.x[i] - (xcm - ma_m * tr.x_a[i])));
    }
    CHECK(worst < 1e-14);
    int impulses = 0;
    for (const Event& e : r.events) {
      if (e.kind != EventKind::impulse) continue;
      ++impulses;
      CHECK(e.after.v - e.before.v == Approx(-ma_m * w.velocity_jump(w.piece_at(e.t))).epsilon(1e-12));
    }
    CHECK(impulses == (std::string(w.family()) == "ppoly" ? 7 : 0));
  }
}

TEST_CASE("exact: an apex at an impulse in the air counts (v jumps from + to -)", "[exact][waves]") {
  // A triangle wave whose first kink turns the rising robot back: x is highest at the kink itself,
  // where v has no zero. Both methods report that height.
  const RobotParams robot;
  PiecewisePolynomial p;
  p.breakpoints = {0.0, 0.02, 0.04};
  p.coefficients = {{-0.2, 0.2}, {0.0, -0.004}};  // x_a' = -0.2 then +0.2: v jumps by -0.4 m_a/m
  SolverOptions o = exact_options();
  o.initial_state = State{0.001, 0.05};  // in the air, rising
  const Waveform w(p);
  const JumpResult a = simulate(robot, w, o);
  o = tight_cvode();
  o.initial_state = State{0.001, 0.05};
  const JumpResult b = simulate(robot, w, o);
  const double ma_m = robot.m_a / robot.mass();
  // From the state at 0+ (x = 0.001, v = 0.05 + (m_a/m) 0.2 after the start impulse).
  const double x_kink = 0.001 + ballistic_x(robot, w, 0.0, 0.05 + ma_m * 0.2, 0.02);
  CHECK(a.flights.front().t_apex == Approx(0.02).margin(1e-15));
  CHECK(a.h_max == Approx(x_kink).epsilon(1e-12));
  CHECK(b.h_max == Approx(a.h_max).epsilon(1e-9));
}

TEST_CASE("exact: the trajectory never crosses x = 0 unreported, and peak_power_lab bounds it", "[exact][waves]") {
  // On random waveforms sampled every 0.2 ms: ground rows at x <= 0, air rows at x >= 0 (to the
  // closed forms' round-off); no sampled lab-frame P_def while the actuator runs above
  // peak_power_lab, which the samples approach to their spacing; P_def's own peak likewise.
  std::mt19937_64 rng(99);
  SolverOptions o = exact_options();
  o.trajectory = true;
  o.sample_interval = 2e-4;
  Simulator ex(o);
  int rows = 0, close = 0, wrong_side = 0, above = 0;
  for (int i = 0; i < 200; ++i) {
    const RobotParams robot = random_wave_robot(rng);
    const double f0 = robot.natural_frequency();
    const Waveform w = i % 2 ? Waveform(random_harmonics(rng, f0)) : Waveform(random_ppoly(rng, f0));
    const JumpResult r = ex.run(robot, w);
    const Trajectory& tr = r.trajectory;
    double lab = -INFINITY, com = 0.0;
    for (std::size_t k = 0; k < tr.size(); ++k) {
      ++rows;
      if (tr.on_ground[k] ? !(tr.x[k] <= 1e-15) : !(tr.x[k] >= -1e-15)) {
        ++wrong_side;
        WARN("x = " << tr.x[k] << " at t = " << tr.t[k] << (tr.on_ground[k] ? " on the ground: " : " in the air: ")
                    << summary(w, robot, r, r));
      }
      if (tr.t[k] < w.duration()) {
        lab = std::fmax(lab, tr.p_def_lab[k]);
        com = std::fmax(com, tr.p_def[k]);
      }
    }
    if (!(lab <= r.peak_power_lab * (1.0 + 1e-12) + 1e-15) || !(com <= r.peak_power * (1.0 + 1e-12) + 1e-15)) {
      ++above;
      WARN("a sample above the peak: lab " << lab << " > " << r.peak_power_lab << " or com " << com << " > "
                                            << r.peak_power << ": " << summary(w, robot, r, r));
    }
    close += lab >= 0.9 * r.peak_power_lab;
  }
  CHECK(wrong_side == 0);
  CHECK(above == 0);
  CHECK(rows > 100000);
  CHECK(close >= 150);
}

TEST_CASE("exact: peak_power_lab of a one-term harmonics matches the sine's search", "[exact][waves]") {
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  Simulator ex(exact_options());
  for (const double ratio : {0.5, 0.72, 1.0, 1.55, 2.2}) {
    for (const double phi : {0.0, 1.0, M_PI, 4.5}) {
      const Actuation sine = drive(ratio * f0, phi);
      const JumpResult s = ex.run(robot, sine), h = ex.run(robot, Waveform(one_term(sine)));
      CHECK(h.peak_power_lab == Approx(s.peak_power_lab).epsilon(1e-11));
      CHECK(h.peak_power == Approx(s.peak_power).epsilon(1e-12));
    }
  }
}

TEST_CASE("exact: undamped resonance of a harmonic, overflowing waveforms and long drives end with a status",
          "[exact][waves][hardening]") {
  // zeta = 0 and 2 f = f0 exactly: the second term's steady state is infinite, its divided
  // differences are not.
  RobotParams undamped;
  undamped.zeta = 0.0;
  Harmonics h;
  h.frequency = undamped.natural_frequency() / 2.0;
  h.amplitudes = {0.001, 0.001};
  h.phases = {0.3, 1.0};
  h.cycles = 3.0;
  SolverOptions cv = tight_cvode();
  const JumpResult a = simulate(undamped, Waveform(h), exact_options()), b = simulate(undamped, Waveform(h), cv);
  CHECK(a.status == Status::ok);
  CHECK(a.n_flights == b.n_flights);
  CHECK(a.h_max == Approx(b.h_max).epsilon(1e-7));

  // Values past a double's range end the case at the first non-finite value, or at max_steps.
  SolverOptions o = exact_options();
  o.max_steps = 20000;
  Harmonics big = h;
  big.amplitudes = {1e150, 1e149};
  PiecewisePolynomial huge;
  huge.breakpoints = {0.0, 0.05, 0.1};
  huge.coefficients = {{1e200, -1e200}, {0.0, 5e198}};
  Harmonics fast = h;
  fast.frequency = 1e7;
  fast.cycles = 1e6;
  for (const Waveform& w : {Waveform(big), Waveform(huge), Waveform(fast)}) {
    INFO(w.family() << " " << w.duration());
    const JumpResult r = simulate(RobotParams{}, w, o);
    CHECK((r.status == Status::solver_failure || r.status == Status::step_limit || r.status == Status::ok));
    if (r.status == Status::solver_failure) CHECK_THAT(r.message, Catch::Contains("non-finite"));
    CHECK(r.stats.steps <= o.max_steps + 100);
  }
}
