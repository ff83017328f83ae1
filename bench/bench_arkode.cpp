// Measurement tool (issue 15, item 5): ARKODE's explicit Runge-Kutta (ERKStep) against CVODE
// on the three substrates at equal accuracy. One compact event loop implements MODEL.md's hybrid
// model (rigid ground, the compliant platform, the granular bed with a massless foot) for the
// paper's sine, A = 4 mm, N = 1, and drives either integrator through the same small interface,
// so both see exactly the same events. The reference h_max is liftoff::simulate (CVODE) at
// rtol 1e-13. Prints markdown tables (docs/arkode.md is made of this output).
//
// The loop keeps only what h_max needs: x, v and the substrate's states (no work integral, motor
// meter, P_def root or recorder, which cost the same for either integrator).
#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "liftoff/simulate.hpp"

namespace {

enum class Sub { rigid, compliant, granular };
const char* sub_name(Sub s) { return s == Sub::rigid ? "rigid" : s == Sub::compliant ? "compliant" : "granular"; }

// Root slots: the contact's gap, v (apex, in the air), the lift margin (on the ground after T),
// the granular bed's held/intruding switch.
enum { kGap = 0, kVel = 1, kMargin = 2, kSwitch = 3, kRoots = 4 };
constexpr double kInactive = 1.0;

// MODEL.md's robot on one substrate, driven by the sine; the hybrid mode lives here too.
struct Model {
  Sub sub = Sub::rigid;
  double m_a = 1.003, m_p = 0.175, m = 1.178, k = 5800.0, c = 0.0, g = 0.276 * 9.81, e = 0.8, ma_m = 0.0;
  double A = 0.004, f = 10.0, w = 0.0, phi = 0.0, T = 0.0;
  double m_s = 0.0, k_s = 0.0, c_s = 0.0;  // compliant: m_s = m, k_s = k, zeta_s = 0.05
  double k_g = 2000.0, b_g = 200.0;        // granular defaults
  bool ground = true, running = true, intruding = false;

  Model(Sub s, double f_hz, double phase) : sub(s), f(f_hz), phi(phase) {
    m = m_a + m_p;
    c = 2.0 * 0.01 * std::sqrt(k * m);
    ma_m = m_a / m;
    w = 2.0 * M_PI * f;
    T = 1.0 / f;
    m_s = m;
    k_s = k;
    c_s = 2.0 * 0.05 * std::sqrt(k_s * m_s);
  }
  int n() const { return sub == Sub::rigid ? 2 : sub == Sub::compliant ? 4 : 3; }
  double xa2(double t) const { return running ? -A * w * w * std::sin(w * t + phi) : 0.0; }
  double excess(const double* y) const { return -(k * (y[0] + y[2]) + c * y[1]) - k_g * y[2]; }
  double speed(const double* y) const {
    const double q = excess(y);
    return q > 0.0 ? 2.0 * q / (c + std::sqrt(c * c + 4.0 * b_g * q)) : 0.0;
  }
  double ground_rate() const {
    if (sub == Sub::rigid) return std::sqrt(k / m);
    if (sub == Sub::compliant) return std::sqrt(k / m + (k + k_s) / m_s);
    return std::max(std::sqrt((k + k_g) / m), std::min((k + k_g) / c, 1e4));
  }
  void rhs(double t, const double* y, double* yd) const {
    double fs = 0.0;
    yd[0] = y[1];
    if (sub == Sub::rigid) {
      if (ground) fs = -k * y[0] - c * y[1];
    } else if (sub == Sub::compliant) {
      if (ground) fs = -(k * (y[0] - y[2]) + c * (y[1] - y[3]));
      yd[2] = y[3];
      yd[3] = (-k_s * y[2] - c_s * y[3] - fs) / m_s;
    } else {
      const double zd = ground && intruding ? speed(y) : 0.0;
      if (ground) fs = -(k * (y[0] + y[2]) + c * (y[1] + zd));
      yd[2] = zd;
    }
    yd[1] = -ma_m * xa2(t) + fs / m - g;
  }
  double gap(const double* y) const { return sub == Sub::rigid ? y[0] : sub == Sub::compliant ? y[0] - y[2] : y[0] + y[2]; }
  // After T on the ground: below 0 the robot can never lift off again (MODEL.md rule 2 and
  // src/substrate/'s lift margins).
  double margin(const double* y) const {
    const double v = y[1];
    if (sub == Sub::rigid) return 0.5 * m * v * v + 0.5 * k * y[0] * y[0] + m * g * y[0];
    if (sub == Sub::compliant) {
      const double u = y[3], d = y[0] - y[2], ys = y[2], wt = m * g;
      return 0.5 * m * v * v + 0.5 * m_s * u * u + 0.5 * k * d * d + 0.5 * k_s * ys * ys + wt * y[0] + 0.5 * wt * wt / k_s;
    }
    const double s = y[0] + y[2];
    return 0.5 * m * v * v + 0.5 * k * s * s + m * g * s;
  }
  void roots(const double* y, double* gv) const {
    gv[kGap] = gap(y);
    gv[kVel] = ground ? kInactive : y[1];
    gv[kMargin] = ground && !running ? margin(y) : kInactive;
    gv[kSwitch] = kInactive;
    if (sub == Sub::granular && ground) gv[kSwitch] = intruding ? excess(y) + 1e-9 * k_g * y[2] : excess(y);
  }
  void directions(int* dir) const {
    dir[kGap] = ground ? +1 : -1;
    dir[kVel] = -1;
    dir[kMargin] = -1;
    dir[kSwitch] = intruding ? -1 : +1;
  }
  // Granular: whether the foot intrudes from this state (granular.cpp's rule, on the boundary
  // Q a moment later).
  bool yields(const double* y, double xa2_now) const {
    const double q = excess(y);
    const double fs = -(k * (y[0] + y[2]) + c * y[1]);
    if (std::fabs(q) > 1e-12 * (std::fabs(fs) + k_g * y[2])) return q > 0.0;
    const double a = -ma_m * xa2_now + fs / m - g;
    const double delta = 1e-6 * 2.0 * M_PI / ground_rate();
    return (-k * y[1] - c * a) * delta - 0.5 * k * a * delta * delta > 0.0;
  }
  double max_step() const {
    double h = 0.5 * M_PI / ground_rate();
    if (running && !ground) h = std::min(h, 1.0 / (16.0 * f));
    return h;
  }
};

int rhs_cb(double t, N_Vector y, N_Vector yd, void* p) {
  static_cast<Model*>(p)->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd));
  return 0;
}
int roots_cb(double, N_Vector y, double* gv, void* p) {
  static_cast<Model*>(p)->roots(N_VGetArrayPointer(y), gv);
  return 0;
}

// The small interface the event loop drives: restart at an event, advance to a stop time or a
// root, which roots fired, and the work counters.
struct Integrator {
  virtual ~Integrator() = default;
  virtual void restart(double t, double hmax, double tstop, int* dir) = 0;
  virtual int advance(double tout, double* t) = 0;  // 1 root, 0 reached tout, < 0 failure
  virtual void root_info(int* info) = 0;
  virtual void harvest() = 0;  // adds the counters since the last restart to steps/rhs
  double* y() { return N_VGetArrayPointer(y_); }
  long steps = 0, rhs = 0;
  N_Vector y_ = nullptr;
};

struct CvodeIntegrator final : Integrator {
  void* mem = nullptr;
  SUNMatrix J = nullptr;
  SUNLinearSolver ls = nullptr;
  SUNNonlinearSolver nls = nullptr;
  bool bdf;
  CvodeIntegrator(SUNContext ctx, Model* M, bool use_bdf, double rtol, double atol) : bdf(use_bdf) {
    y_ = N_VNew_Serial(M->n(), ctx);
    N_VConst(0.0, y_);
    N_VEnableFusedOps_Serial(y_, SUNTRUE);
    mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
    CVodeInit(mem, rhs_cb, 0.0, y_);
    CVodeSetUserData(mem, M);
    CVodeSStolerances(mem, rtol, atol);
    CVodeRootInit(mem, kRoots, roots_cb);
    CVodeSetNoInactiveRootWarn(mem);
    CVodeSetMaxHnilWarns(mem, -1);
    CVodeSetMaxNumSteps(mem, 1000000);
    if (bdf) {
      J = SUNDenseMatrix(M->n(), M->n(), ctx);
      ls = SUNLinSol_Dense(y_, J, ctx);
      CVodeSetLinearSolver(mem, ls, J);  // difference-quotient Jacobian, as the production solver
    } else {
      nls = SUNNonlinSol_FixedPoint(y_, 0, ctx);
      CVodeSetNonlinearSolver(mem, nls);
    }
  }
  ~CvodeIntegrator() override {
    CVodeFree(&mem);
    if (nls) SUNNonlinSolFree(nls);
    if (ls) SUNLinSolFree(ls);
    if (J) SUNMatDestroy(J);
    N_VDestroy(y_);
  }
  void restart(double t, double hmax, double tstop, int* dir) override {
    CVodeReInit(mem, t, y_);
    CVodeSetMaxStep(mem, hmax);
    CVodeSetStopTime(mem, tstop);
    CVodeSetRootDirection(mem, dir);
  }
  int advance(double tout, double* t) override {
    const int flag = CVode(mem, tout, y_, t, CV_NORMAL);
    return flag < 0 ? flag : flag == CV_ROOT_RETURN ? 1 : 0;
  }
  void root_info(int* info) override { CVodeGetRootInfo(mem, info); }
  void harvest() override {
    long n = 0;
    CVodeGetNumSteps(mem, &n);
    steps += n;
    CVodeGetNumRhsEvals(mem, &n);
    rhs += n;
    if (bdf) {
      CVodeGetNumLinRhsEvals(mem, &n);  // the difference-quotient Jacobian's
      rhs += n;
    }
  }
};

struct ErkIntegrator final : Integrator {
  void* mem = nullptr;
  ErkIntegrator(SUNContext ctx, Model* M, int table, double rtol, double atol) {
    y_ = N_VNew_Serial(M->n(), ctx);
    N_VConst(0.0, y_);
    N_VEnableFusedOps_Serial(y_, SUNTRUE);
    mem = ERKStepCreate(rhs_cb, 0.0, y_, ctx);
    ERKStepSetUserData(mem, M);
    ERKStepSStolerances(mem, rtol, atol);
    if (table >= 0) ERKStepSetTableNum(mem, static_cast<ARKODE_ERKTableID>(table));
    ERKStepRootInit(mem, kRoots, roots_cb);
    ERKStepSetNoInactiveRootWarn(mem);
    ERKStepSetMaxHnilWarns(mem, -1);
    ERKStepSetMaxNumSteps(mem, 1000000);
  }
  ~ErkIntegrator() override {
    ERKStepFree(&mem);
    N_VDestroy(y_);
  }
  void restart(double t, double hmax, double tstop, int* dir) override {
    ERKStepReInit(mem, rhs_cb, t, y_);
    ERKStepSetMaxStep(mem, hmax);
    ERKStepSetStopTime(mem, tstop);
    ERKStepSetRootDirection(mem, dir);
  }
  int advance(double tout, double* t) override {
    const int flag = ERKStepEvolve(mem, tout, y_, t, ARK_NORMAL);
    return flag < 0 ? flag : flag == ARK_ROOT_RETURN ? 1 : 0;
  }
  void root_info(int* info) override { ERKStepGetRootInfo(mem, info); }
  void harvest() override {
    long n = 0;
    ERKStepGetNumSteps(mem, &n);
    steps += n;
    ERKStepGetNumRhsEvals(mem, &n);
    rhs += n;
  }
};

// One case through the hybrid event loop (MODEL.md "Events" and "When a case ends"); returns
// h_max (0 without a lift-off), NaN on a solver failure.
double run_case(Integrator& I, Model& M) {
  double* y = I.y();
  const double rest = -M.m * M.g / M.k;
  if (M.sub == Sub::rigid) {
    y[0] = rest, y[1] = 0.0;
  } else if (M.sub == Sub::compliant) {
    const double ys = -M.m * M.g / M.k_s;
    y[0] = rest + ys, y[1] = 0.0, y[2] = ys, y[3] = 0.0;
  } else {
    const double z0 = M.m * M.g / M.k_g;
    y[0] = rest - z0, y[1] = 0.0, y[2] = z0;
  }
  y[1] -= M.ma_m * M.A * M.w * std::cos(M.phi);  // the start impulse
  M.running = true;
  M.intruding = false;
  const double g0 = M.gap(y);
  M.ground = g0 < 0.0 || (g0 == 0.0 && y[1] <= 0.0);
  if (M.sub == Sub::granular && M.ground) M.intruding = M.yields(y, M.xa2(0.0));

  const double t_limit = M.T + 5.0;
  double t = 0.0, h_max = -HUGE_VAL, apex = 0.0;
  bool flown = false;
  int dir[kRoots];
  const auto restart = [&](double ts) {
    I.harvest();
    M.directions(dir);
    I.restart(ts, M.max_step(), M.running ? M.T : t_limit, dir);
  };
  const auto close_flight = [&] { h_max = flown ? std::max(h_max, apex) : h_max; };
  // Airborne with the actuator stopped over a floor that cannot rise (rigid, granular): the rest
  // of the flight is ballistic, its apex in closed form (the production rigid solver does this).
  const auto ballistic = [&] {
    apex = std::max(apex, y[1] > 0.0 ? y[0] + 0.5 * y[1] * y[1] / M.g : y[0]);
    close_flight();
    I.harvest();
    return h_max;  // a flight is open here, so h_max is its apex or higher
  };
  restart(0.0);
  for (;;) {
    const int flag = I.advance(M.running ? M.T : t_limit, &t);
    if (flag < 0) {
      I.harvest();
      return NAN;
    }
    if (flag == 1) {
      int info[kRoots] = {0, 0, 0, 0};
      I.root_info(info);
      if (info[kMargin] != 0) break;  // rule 2: can never lift off again
      if (info[kGap] != 0) {
        if (M.ground) {  // lift-off
          M.ground = false;
          if (flown) close_flight();
          flown = true;
          apex = y[0];
          if (!M.running && M.sub != Sub::compliant) return ballistic();
        } else {  // touchdown
          if (M.sub == Sub::compliant) {
            const double v = y[1], u = y[3], closing = M.e * (v - u);
            const double v_after = (M.m * v + M.m_s * u + M.m_s * closing) / (M.m + M.m_s);
            y[1] = v_after;
            y[3] = v_after - closing;
          } else {
            y[1] *= M.e;
          }
          M.ground = true;
          if (M.sub == Sub::granular) M.intruding = M.yields(y, M.xa2(t));
          if (!M.running) break;  // rule 1: the first touchdown after T
        }
        restart(t);
      } else if (info[kSwitch] != 0) {
        M.intruding = M.yields(y, M.xa2(t));
        restart(t);
      } else if (info[kVel] != 0) {
        apex = std::max(apex, y[0]);
      }
      continue;
    }
    if (!M.running) break;  // the time limit
    // In the air, x at the stop is a candidate apex: the stop impulse can turn v from rising to
    // falling, a maximum of x that no v root sees.
    if (!M.ground) apex = std::max(apex, y[0]);
    y[1] += M.ma_m * M.A * M.w * std::cos(M.w * M.T + M.phi);  // the stop impulse
    M.running = false;
    if (!M.ground && M.sub != Sub::compliant) return ballistic();
    if (M.ground && M.margin(y) <= 0.0) break;
    restart(t);
  }
  close_flight();
  I.harvest();
  return flown ? h_max : 0.0;
}

// ---- the measurement -------------------------------------------------------------------------

struct Config {
  bool quick = false;
  bool check = false;  // only the references and the own loop's agreement, no sweep
  int repeat = 3;
};

struct Scheme {
  std::string name;
  bool erk;
  int table;  // ERK: a table id, -1 the default (order 4); CVODE: 1 BDF + Newton, 0 Adams + fixed point
};

struct Row {
  std::string scheme;
  double rtol, med, max, us, steps, rhs;
  int failed;
};

double atol_for(double rtol) { return rtol * (1e-12 / 3e-10); }  // liftoff's default ratio

double rel_err(double h, double ref) {
  // Relative to h_ref, with a floor of 0.1 mm so that tiny hops do not dominate.
  return std::fabs(h - ref) / std::max(std::fabs(ref), 1e-4);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? NAN : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Case {
  double f, phi;
};

// This thread's CPU time [s]: time while descheduled by other load does not count.
double cpu_now() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Runs fn(i) on every case `repeat` times; returns the mean over cases of each case's best
// (least disturbed) CPU time [us].
template <class Fn>
double best_us_per_case(std::size_t n, int repeat, Fn&& fn) {
  std::vector<double> best(n, HUGE_VAL);
  for (int r = 0; r < repeat; ++r)
    for (std::size_t i = 0; i < n; ++i) {
      const double t0 = cpu_now();
      fn(i);
      best[i] = std::min(best[i], cpu_now() - t0);
    }
  double sum = 0.0;
  for (double b : best) sum += b;
  return 1e6 * sum / double(n);
}

std::vector<Case> grid(bool quick) {
  // A subsample of the paper's grid: linspace(2, 30, 112) x 2 pi j / 60.
  const int fstep = quick ? 16 : 4, pstep = quick ? 12 : 4;
  std::vector<Case> cases;
  for (int i = 0; i < 112; i += fstep)
    for (int j = 0; j < 60; j += pstep) cases.push_back({2.0 + 28.0 * i / 111.0, 2.0 * M_PI * j / 60.0});
  return cases;
}

liftoff::RobotParams robot_on(Sub s) {
  liftoff::RobotParams r;
  if (s == Sub::compliant) {
    liftoff::CompliantPlatform p;
    p.m_s = r.mass();
    p.k_s = r.k;
    p.zeta_s = 0.05;
    r.substrate = p;
  } else if (s == Sub::granular) {
    r.substrate = liftoff::GranularBed{};
  }
  return r;
}

std::vector<double> reference(Sub s, const std::vector<Case>& cases, liftoff::Method method, double rtol, int repeat,
                              double* us) {
  liftoff::SolverOptions o;
  o.method = method;
  o.rtol = rtol;
  o.atol = atol_for(rtol);
  o.motor = false;
  liftoff::Simulator sim(o);
  const liftoff::RobotParams r = robot_on(s);
  std::vector<double> h(cases.size());
  liftoff::JumpResult res;
  const double t = best_us_per_case(cases.size(), repeat, [&](std::size_t i) {
    liftoff::Actuation a;
    a.frequency = cases[i].f;
    a.phase = cases[i].phi;
    sim.run(r, a, res);
    h[i] = res.status == liftoff::Status::ok ? res.h_max : NAN;
  });
  if (us) *us = t;
  return h;
}

// One setting over the grid: h_max per case, best-of-repeat time per case, work per case.
Row measure(SUNContext ctx, Sub s, const Scheme& sc, double rtol, const std::vector<Case>& cases,
            const std::vector<double>& ref, int repeat, std::vector<double>* h_out = nullptr) {
  Model M(s, 10.0, 0.0);
  std::unique_ptr<Integrator> I;
  if (sc.erk) I = std::make_unique<ErkIntegrator>(ctx, &M, sc.table, rtol, atol_for(rtol));
  else I = std::make_unique<CvodeIntegrator>(ctx, &M, sc.table == 1, rtol, atol_for(rtol));
  std::vector<double> h(cases.size());
  const double us = best_us_per_case(cases.size(), repeat, [&](std::size_t i) {
    M = Model(s, cases[i].f, cases[i].phi);
    h[i] = run_case(*I, M);
  });
  std::vector<double> err;
  int failed = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (std::isnan(ref[i])) continue;
    if (std::isnan(h[i])) ++failed;
    else err.push_back(rel_err(h[i], ref[i]));
  }
  if (h_out) *h_out = h;
  const double n = double(cases.size()) * repeat;  // the counters ran over every repeat
  return Row{sc.name, rtol, median(err), err.empty() ? NAN : *std::max_element(err.begin(), err.end()),
             us, I->steps / n, I->rhs / n, failed};
}

// ERK tables' observed order: fixed steps h and h/2 on x'' = -x over [0, 4].
int osc_rhs(double, N_Vector y, N_Vector yd, void*) {
  const double* a = N_VGetArrayPointer(y);
  double* d = N_VGetArrayPointer(yd);
  d[0] = a[1], d[1] = -a[0];
  return 0;
}
double observed_order(SUNContext ctx, int table) {
  double err[2];
  for (int i = 0; i < 2; ++i) {
    N_Vector y = N_VNew_Serial(2, ctx);
    N_VGetArrayPointer(y)[0] = 1.0, N_VGetArrayPointer(y)[1] = 0.0;
    void* mem = ERKStepCreate(osc_rhs, 0.0, y, ctx);
    if (table >= 0) ERKStepSetTableNum(mem, static_cast<ARKODE_ERKTableID>(table));
    ERKStepSetFixedStep(mem, i == 0 ? 0.1 : 0.05);
    ERKStepSetStopTime(mem, 4.0);
    double t = 0.0;
    ERKStepEvolve(mem, 4.0, y, &t, ARK_NORMAL);
    err[i] = std::fabs(N_VGetArrayPointer(y)[0] - std::cos(4.0));
    ERKStepFree(&mem);
    N_VDestroy(y);
  }
  return std::log2(err[0] / err[1]);
}

// Time per case at a given median (or max) error: log-log interpolation along the tolerance sweep (rows
// in order of decreasing rtol), at the first bracketing pair. NaN outside the sweep's range.
double time_at(const std::vector<Row>& rows, const std::string& scheme, double target, bool use_max) {
  const Row* prev = nullptr;
  for (const Row& r : rows) {
    if (r.scheme != scheme) continue;
    const double e0 = prev ? (use_max ? prev->max : prev->med) : NAN, e1 = use_max ? r.max : r.med;
    if (prev && !std::isnan(e0) && !std::isnan(e1) && e0 >= target && e1 <= target) {
      if (e0 == e1) return r.us;
      const double a = std::log(e0 / target) / std::log(e0 / e1);
      return std::exp(std::log(prev->us) + a * (std::log(r.us) - std::log(prev->us)));
    }
    prev = &r;
  }
  return NAN;
}

}  // namespace

int main(int argc, char** argv) {
  Config cfg;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) cfg.quick = true;
    else if (!std::strcmp(argv[i], "--check")) cfg.check = true;
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) cfg.repeat = std::max(1, std::atoi(argv[++i]));
    else {
      std::printf(
          "liftoff_bench_arkode [--quick] [--check] [--repeat N]: ARKODE ERKStep against CVODE on the three\n"
          "substrates (paper sine, A = 4 mm, N = 1), a tolerance sweep each, errors of h_max against\n"
          "liftoff::simulate (CVODE, rtol 1e-13). --quick: a 7 x 5 grid; --check: only the own loop's\n"
          "agreement with liftoff::simulate, no sweep; --repeat: best of N (3).\n");
      return std::strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  const std::vector<Case> cases = grid(cfg.quick);
  const std::vector<double> rtols = cfg.quick ? std::vector<double>{1e-6, 1e-8, 3e-10, 1e-10, 1e-11}
                                              : std::vector<double>{1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9,
                                                                    3e-10, 1e-10, 3e-11, 1e-11};
  std::printf("cases: %zu (f in [2, 30] Hz x phi in [0, 2 pi)), best of %d, atol = rtol * %.3g m\n", cases.size(),
              cfg.repeat, atol_for(1.0));
  std::printf("error: |h - h_ref| / max(h_ref, 0.1 mm); h_ref: liftoff::simulate, CVODE, rtol 1e-13\n");
  std::printf("time: this thread's CPU time, each case's best of the repeats, mean over the cases\n");
  std::printf("ERK tables' observed order at fixed steps (x'' = -x, h = 0.1 and 0.05): default %.2f, "
              "DORMAND_PRINCE_7_4_5 %.2f, VERNER_8_5_6 %.2f, FEHLBERG_13_7_8 %.2f\n",
              observed_order(ctx, -1), observed_order(ctx, ARKODE_DORMAND_PRINCE_7_4_5),
              observed_order(ctx, ARKODE_VERNER_8_5_6), observed_order(ctx, ARKODE_FEHLBERG_13_7_8));

  std::vector<std::string> summary;
  for (Sub s : {Sub::rigid, Sub::compliant, Sub::granular}) {
    std::printf("\n## %s\n\n", sub_name(s));
    double us_prod = 0.0;
    const std::vector<double> ref = reference(s, cases, liftoff::Method::cvode, 1e-13, 1, nullptr);
    const std::vector<double> prod = reference(s, cases, liftoff::Method::cvode, 3e-10, cfg.repeat, &us_prod);
    int ref_failed = 0;
    for (double h : ref) ref_failed += std::isnan(h);
    if (ref_failed) std::printf("reference: %d cases failed and are left out\n", ref_failed);
    if (s == Sub::rigid) {  // the reference against the closed forms
      const std::vector<double> ex = reference(s, cases, liftoff::Method::exact, 3e-10, 1, nullptr);
      std::vector<double> e;
      for (std::size_t i = 0; i < cases.size(); ++i) e.push_back(rel_err(ref[i], ex[i]));
      std::printf("reference vs the exact method: median %.2e, max %.2e\n", median(e), *std::max_element(e.begin(), e.end()));
    }

    std::vector<Scheme> schemes = {{"cvode-adams", false, 0}};
    if (s == Sub::granular) schemes.push_back({"cvode-bdf", false, 1});
    schemes.push_back({"erk-default(4)", true, -1});
    schemes.push_back({"erk-dp-7-4-5", true, ARKODE_DORMAND_PRINCE_7_4_5});
    schemes.push_back({"erk-verner-8-5-6", true, ARKODE_VERNER_8_5_6});
    schemes.push_back({"erk-fehlberg-13-7-8", true, ARKODE_FEHLBERG_13_7_8});

    // Sanity: the own loop at tight tolerance against liftoff::simulate, with CVODE and with the
    // ERK table measured fastest here (Dormand-Prince).
    for (const Scheme& own : {schemes[s == Sub::granular ? 1 : 0], schemes[s == Sub::granular ? 3 : 2]}) {
      std::vector<double> h;
      measure(ctx, s, own, 1e-13, cases, ref, 1, &h);
      std::vector<double> e;
      int bad = 0;
      for (std::size_t i = 0; i < cases.size(); ++i) {
        if (std::isnan(ref[i])) continue;
        const double d = std::isnan(h[i]) ? HUGE_VAL : rel_err(h[i], ref[i]);
        e.push_back(d);
        if (d > 1e-8) {
          ++bad;
          std::printf("  disagrees: f = %.4f Hz, phi = %.4f: own %.12g, liftoff %.12g\n", cases[i].f, cases[i].phi, h[i], ref[i]);
        }
      }
      std::printf("own loop (%s, rtol 1e-13) vs liftoff::simulate: median %.2e, max %.2e, %d of %zu cases above 1e-8\n",
                  own.name.c_str(), median(e), *std::max_element(e.begin(), e.end()), bad, e.size());
    }
    {
      std::vector<double> e;
      for (std::size_t i = 0; i < cases.size(); ++i)
        if (!std::isnan(ref[i]) && !std::isnan(prod[i])) e.push_back(rel_err(prod[i], ref[i]));
      std::printf("liftoff::simulate at its defaults (rtol 3e-10, motor off): %.1f us/case, median error %.2e, max %.2e\n\n",
                  us_prod, median(e), *std::max_element(e.begin(), e.end()));
    }
    if (cfg.check) continue;

    std::printf("| integrator | rtol | median err | max err | us/case | steps/case | RHS/case | failed |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    std::vector<Row> rows;
    for (const Scheme& sc : schemes)
      for (double rt : rtols) {
        const Row r = measure(ctx, s, sc, rt, cases, ref, cfg.repeat);
        rows.push_back(r);
        std::printf("| %s | %.0e | %.2e | %.2e | %.1f | %.0f | %.0f | %d |\n", r.scheme.c_str(), r.rtol, r.med, r.max, r.us,
                    r.steps, r.rhs, r.failed);
        std::fflush(stdout);
      }

    // At equal accuracy: the production CVODE scheme's error at its default rtol 3e-10, median
    // and max over the grid.
    const std::string base = schemes[s == Sub::granular ? 1 : 0].name;
    double target[2] = {NAN, NAN};
    for (const Row& r : rows)
      if (r.scheme == base && std::fabs(r.rtol / 3e-10 - 1.0) < 1e-9) target[0] = r.med, target[1] = r.max;
    const double t_cv[2] = {time_at(rows, base, target[0], false), time_at(rows, base, target[1], true)};
    std::printf("\nat equal accuracy (%s's errors at rtol 3e-10: median %.2e, max %.2e), interpolated:\n\n", base.c_str(),
                target[0], target[1]);
    std::printf("| integrator | us/case at the median error | vs %s | us/case at the max error | vs %s |\n", base.c_str(),
                base.c_str());
    std::printf("|---|---|---|---|---|\n");
    std::string best = base;
    double best_t = t_cv[0];
    for (const Scheme& sc : schemes) {
      const double tm = time_at(rows, sc.name, target[0], false), tx = time_at(rows, sc.name, target[1], true);
      std::printf("| %s | %.1f | %.2fx | %.1f | %.2fx |\n", sc.name.c_str(), tm, tm / t_cv[0], tx, tx / t_cv[1]);
      if (tm < best_t) best_t = tm, best = sc.name;
    }
    char line[320];
    std::snprintf(line, sizeof line,
                  "%s: fastest at median error %.2e is %s, %.1f us/case against %s's %.1f (%.2fx faster)", sub_name(s),
                  target[0], best.c_str(), best_t, base.c_str(), t_cv[0], t_cv[0] / best_t);
    summary.push_back(line);
  }
  std::printf("\n## summary\n\n");
  for (const std::string& l : summary) std::printf("- %s\n", l.c_str());
  SUNContext_Free(&ctx);
  return 0;
}
