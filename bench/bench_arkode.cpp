// Measurement tool (issue 15, item 5): ARKODE's explicit Runge-Kutta (ERKStep) against CVODE
// on the three substrates at equal accuracy. One compact event loop implements MODEL.md's hybrid
// model (rigid ground, the compliant platform, the granular bed with a massless foot) for the
// paper's sine, A = 4 mm, N = 1, and drives either integrator through the same small interface,
// so both see exactly the same events. The reference h_max is liftoff::simulate (CVODE) at
// rtol 1e-13. Prints markdown tables (docs/arkode.md is made of this output).
//
// The loop mirrors the production solvers' policies (src/cvode/cvode_solver.cpp on rigid ground,
// src/substrate/ on the others): their step caps per substrate and phase, the centre-of-mass
// frame in the air (ballistic, the substrate's states frozen at lift-off and moved in closed form
// by in_air()), Adams wherever the motion is not stiff and BDF + Newton only while a granular
// foot intrudes, the bed's held/intruding switch, and on rigid ground the v roots that catch a hop
// (or a dip) that started and ended inside one step. It keeps only what h_max needs: x, v and the
// substrate's states and the work integral (which production integrates, so it takes part in
// the error test), but no motor meter, P_def root, platform-extreme root or recorder, which do
// not change the steps and cost the same for either integrator.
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

// A substrate of the measurement: its kind and, for the bed, its depth stiffness.
struct Ground {
  Sub kind;
  double k_g;
  const char* name;
};

// Root slots: the contact's gap, v (apex in the air; on rigid ground also a hop inside a step),
// the lift margin (on the ground after T), the granular bed's held/intruding switch.
enum { kGap = 0, kVel = 1, kMargin = 2, kSwitch = 3, kRoots = 4 };
constexpr double kInactive = 1.0;
constexpr int kMaxEvents = 10000;  // production's default max_events
std::string g_last_error;  // the last failure's message (the integrators' handlers keep it quiet)

// MODEL.md's robot on one substrate, driven by the sine; the hybrid mode lives here too.
struct Model {
  Sub sub = Sub::rigid;
  double m_a = 1.003, m_p = 0.175, m = 1.178, k = 5800.0, c = 0.0, g = 0.276 * 9.81, e = 0.8, ma_m = 0.0;
  double A = 0.004, f = 10.0, w = 0.0, phi = 0.0, T = 0.0;
  double m_s = 0.0, k_s = 0.0, c_s = 0.0;  // compliant: m_s = m, k_s = k, zeta_s = 0.05
  double k_g = 2000.0, b_g = 200.0;        // granular: the default bed unless k_g is given
  bool ground = true, running = true, intruding = false;
  double t_air = 0.0;  // the last lift-off's time (in_air()'s origin)

  Model(Ground gr, double f_hz, double phase) : sub(gr.kind), f(f_hz), phi(phase) {
    m = m_a + m_p;
    c = 2.0 * 0.01 * std::sqrt(k * m);
    ma_m = m_a / m;
    w = 2.0 * M_PI * f;
    T = 1.0 / f;
    m_s = m;
    k_s = k;
    c_s = 2.0 * 0.05 * std::sqrt(k_s * m_s);
    if (gr.kind == Sub::granular) k_g = gr.k_g;
  }
  // x, v, the substrate's states and (as in production, where it takes part in the error test)
  // the work integral W of the robot's spring on the substrate; rigid ground: x, v.
  int n() const { return sub == Sub::rigid ? 2 : sub == Sub::compliant ? 5 : 4; }
  // The actuator: x_a = A sin(w t + phi) while it runs, held at its value at T after.
  double xa(double t) const { return A * std::sin((running ? w * t : w * T) + phi); }
  double xa1(double t) const { return running ? A * w * std::cos(w * t + phi) : 0.0; }
  double xa2(double t) const { return running ? -A * w * w * std::sin(w * t + phi) : 0.0; }
  double excess(const double* y) const { return -(k * (y[0] + y[2]) + c * y[1]) - k_g * y[2]; }
  double speed(const double* y) const {
    const double q = excess(y);
    return q > 0.0 ? 2.0 * q / (c + std::sqrt(c * c + 4.0 * b_g * q)) : 0.0;
  }
  // The production ground_rate() (granular: fastest_rate(), which its yields() probe reads).
  double ground_rate() const {
    if (sub == Sub::rigid) return std::sqrt(k / m);
    if (sub == Sub::compliant) return std::sqrt(k / m + (k + k_s) / m_s);
    return std::max(std::sqrt((k + k_g) / m), std::min((k + k_g) / c, 1e4));
  }
  // The stiff phase: an intruding foot (production: GroundDynamics::stiff_now).
  bool stiff_now() const { return sub == Sub::granular && ground && intruding; }

  // Airborne, the integrated state is the centre of mass's (x + (m_a/m) x_a, v + (m_a/m) x_a')
  // and the substrate's states at lift-off; the physical state follows from it, the platform's
  // by its free damped oscillation (compliant.cpp's in_air()), the foot's as it was.
  const double* physical(double t, const double* y, double* buf) const {
    if (ground) return y;
    buf[0] = y[0] - ma_m * xa(t);
    buf[1] = y[1] - ma_m * xa1(t);
    if (sub == Sub::compliant) {
      const double tau = t - t_air, sigma = 0.5 * c_s / m_s, d = k_s / m_s - sigma * sigma;  // d > 0 here
      const double wd = std::sqrt(d), ex = std::exp(-sigma * tau);
      const double ec = ex * std::cos(wd * tau), es = ex * std::sin(wd * tau) / wd;
      const double ys = y[2], u0 = y[3] + sigma * ys, yn = ec * ys + es * u0;
      buf[2] = yn;
      buf[3] = ec * u0 - d * es * ys - sigma * yn;
      buf[4] = y[4];
    } else if (sub == Sub::granular) {
      buf[2] = y[2];
      buf[3] = y[3];
    }
    return buf;
  }
  // At a lift-off (the state is physical there): into the centre-of-mass frame.
  void to_air(double t, double* y) {
    y[0] += ma_m * xa(t);
    y[1] += ma_m * xa1(t);
    t_air = t;
  }
  void rhs(double t, const double* y, double* yd) const {
    if (!ground) {  // ballistic centre of mass, frozen substrate: exact for Adams and ERK of order >= 3
      for (int i = 0; i < n(); ++i) yd[i] = 0.0;
      yd[0] = y[1];
      yd[1] = -g;
      return;
    }
    double fs = 0.0;
    yd[0] = y[1];
    if (sub == Sub::rigid) {
      fs = -k * y[0] - c * y[1];
    } else if (sub == Sub::compliant) {
      fs = -(k * (y[0] - y[2]) + c * (y[1] - y[3]));
      yd[2] = y[3];
      yd[3] = (-k_s * y[2] - c_s * y[3] - fs) / m_s;
      yd[4] = running ? -fs * y[3] : 0.0;  // the spring pushes the platform with -F_s at u
    } else {
      const double zd = intruding ? speed(y) : 0.0;
      fs = -(k * (y[0] + y[2]) + c * (y[1] + zd));
      yd[2] = zd;
      yd[3] = running ? fs * zd : 0.0;  // the foot pushes the grains down with F_s at z'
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
  void roots(double t, const double* yi, double* gv) const {
    double buf[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
    const double* y = physical(t, yi, buf);
    gv[kGap] = gap(y);
    // Rigid (cvode_solver.cpp): v on the ground too, falling through 0 past x = 0 where a hop
    // started and ended inside a step; the substrates (substrate_solver.cpp): in the air only.
    gv[kVel] = ground && sub != Sub::rigid ? kInactive : y[1];
    gv[kMargin] = ground && !running ? margin(y) : kInactive;
    gv[kSwitch] = kInactive;
    if (sub == Sub::granular && ground) gv[kSwitch] = intruding ? excess(y) + 1e-9 * k_g * y[2] : excess(y);
  }
  void directions(int* dir) const {
    dir[kGap] = ground ? +1 : -1;
    dir[kVel] = sub == Sub::rigid && !ground ? 0 : -1;  // rigid air: apexes and dips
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
  // The production step caps per substrate and phase.
  double max_step() const {
    double h;
    if (sub == Sub::rigid) {
      h = ground ? 2.0 * M_PI / std::sqrt(k / m) : HUGE_VAL;  // one spring period on the ground
    } else if (sub == Sub::compliant) {
      // A quarter of the coupled pair's fastest period (Gershgorin) on it, of the platform's own
      // period in the air.
      h = 0.5 * M_PI / (ground ? ground_rate() : std::sqrt(k_s / m_s));
    } else {
      // On the bed a quarter period of the robot on its spring in series with the bed's, in the
      // air one spring period.
      h = ground ? 0.5 * M_PI / std::sqrt((k + k_g) / m) : 2.0 * M_PI / std::sqrt(k / m);
    }
    if (running && !ground) h = std::min(h, 1.0 / (16.0 * f));  // the sine's guard interval
    return h;
  }
};

int rhs_cb(double t, N_Vector y, N_Vector yd, void* p) {
  static_cast<Model*>(p)->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd));
  return 0;
}
int roots_cb(double t, N_Vector y, double* gv, void* p) {
  static_cast<Model*>(p)->roots(t, N_VGetArrayPointer(y), gv);
  return 0;
}

void quiet_cvode(int, const char*, const char* fn, char* msg, void*) { g_last_error = std::string(fn) + ": " + msg; }
void quiet_arkode(int, const char*, const char* fn, char* msg, void*) { g_last_error = std::string(fn) + ": " + msg; }

// One SUNDIALS stepper on the loop's shared state vector: restart at an event, advance to a
// stop time or a root, which roots fired, the last step's interpolant, the work counters.
struct Stepper {
  virtual ~Stepper() = default;
  virtual void restart(double t, N_Vector y, double hmax, double tstop, int* dir) = 0;
  virtual int advance(double tout, N_Vector y, double* t) = 0;  // 1 root, 0 reached tout, < 0 failure
  virtual void root_info(int* info) = 0;
  virtual void dky(double t, N_Vector out) = 0;
  virtual double step_start() = 0;                  // the last step's start, t_n - h
  virtual void counters(long* steps, long* rhs) = 0;  // since the last restart
};

struct CvodeStepper final : Stepper {
  void* mem = nullptr;
  SUNMatrix J = nullptr;
  SUNLinearSolver ls = nullptr;
  SUNNonlinearSolver nls = nullptr;
  bool bdf;
  CvodeStepper(SUNContext ctx, N_Vector y, Model* M, bool use_bdf, double rtol, double atol) : bdf(use_bdf) {
    mem = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, ctx);
    CVodeInit(mem, rhs_cb, 0.0, y);
    CVodeSetUserData(mem, M);
    CVodeSetErrHandlerFn(mem, quiet_cvode, nullptr);
    CVodeSStolerances(mem, rtol, atol);
    CVodeRootInit(mem, kRoots, roots_cb);
    CVodeSetNoInactiveRootWarn(mem);
    CVodeSetMaxHnilWarns(mem, -1);
    CVodeSetMaxNumSteps(mem, 1000000);
    if (bdf) {
      J = SUNDenseMatrix(M->n(), M->n(), ctx);
      ls = SUNLinSol_Dense(y, J, ctx);
      CVodeSetLinearSolver(mem, ls, J);  // difference-quotient Jacobian, as the production solver
    } else {
      nls = SUNNonlinSol_FixedPoint(y, 0, ctx);
      CVodeSetNonlinearSolver(mem, nls);
    }
  }
  ~CvodeStepper() override {
    CVodeFree(&mem);
    if (nls) SUNNonlinSolFree(nls);
    if (ls) SUNLinSolFree(ls);
    if (J) SUNMatDestroy(J);
  }
  void restart(double t, N_Vector y, double hmax, double tstop, int* dir) override {
    CVodeReInit(mem, t, y);
    CVodeSetMaxStep(mem, hmax);
    CVodeSetStopTime(mem, tstop);
    CVodeSetRootDirection(mem, dir);
  }
  int advance(double tout, N_Vector y, double* t) override {
    const int flag = CVode(mem, tout, y, t, CV_NORMAL);
    return flag < 0 ? flag : flag == CV_ROOT_RETURN ? 1 : 0;
  }
  void root_info(int* info) override { CVodeGetRootInfo(mem, info); }
  void dky(double t, N_Vector out) override { CVodeGetDky(mem, t, 0, out); }
  double step_start() override {
    double tn = 0.0, h = 0.0;
    CVodeGetCurrentTime(mem, &tn);
    CVodeGetLastStep(mem, &h);
    return tn - h;
  }
  void counters(long* steps, long* rhs) override {
    long n = 0;
    CVodeGetNumSteps(mem, steps);
    CVodeGetNumRhsEvals(mem, rhs);
    if (bdf) {
      CVodeGetNumLinRhsEvals(mem, &n);  // the difference-quotient Jacobian's
      *rhs += n;
    }
  }
};

struct ErkStepper final : Stepper {
  void* mem = nullptr;
  ErkStepper(SUNContext ctx, N_Vector y, Model* M, int table, double rtol, double atol) {
    mem = ERKStepCreate(rhs_cb, 0.0, y, ctx);
    ERKStepSetUserData(mem, M);
    ERKStepSetErrHandlerFn(mem, quiet_arkode, nullptr);
    ERKStepSStolerances(mem, rtol, atol);
    if (table >= 0) ERKStepSetTableNum(mem, static_cast<ARKODE_ERKTableID>(table));
    ERKStepRootInit(mem, kRoots, roots_cb);
    ERKStepSetNoInactiveRootWarn(mem);
    ERKStepSetMaxHnilWarns(mem, -1);
    ERKStepSetMaxNumSteps(mem, 1000000);
  }
  ~ErkStepper() override { ERKStepFree(&mem); }
  void restart(double t, N_Vector y, double hmax, double tstop, int* dir) override {
    ERKStepReInit(mem, rhs_cb, t, y);
    ERKStepSetMaxStep(mem, hmax);
    ERKStepSetStopTime(mem, tstop);
    ERKStepSetRootDirection(mem, dir);
  }
  int advance(double tout, N_Vector y, double* t) override {
    const int flag = ERKStepEvolve(mem, tout, y, t, ARK_NORMAL);
    return flag < 0 ? flag : flag == ARK_ROOT_RETURN ? 1 : 0;
  }
  void root_info(int* info) override { ERKStepGetRootInfo(mem, info); }
  void dky(double t, N_Vector out) override { ERKStepGetDky(mem, t, 0, out); }
  double step_start() override {
    double tn = 0.0, h = 0.0;
    ERKStepGetCurrentTime(mem, &tn);
    ERKStepGetLastStep(mem, &h);
    return tn - h;
  }
  void counters(long* steps, long* rhs) override {
    ERKStepGetNumSteps(mem, steps);
    ERKStepGetNumRhsEvals(mem, rhs);
  }
};

// What the event loop drives: a non-stiff stepper, and optionally a stiff one (CVODE BDF) for the
// stiff phases (an intruding foot), chosen at each restart as the production solver does.
struct Integrator {
  N_Vector y_ = nullptr, tmp_ = nullptr;
  std::unique_ptr<Stepper> soft, stiff;
  Stepper* cur = nullptr;
  bool live = false;
  long steps = 0, rhs = 0, stiff_steps = 0;
  Integrator(SUNContext ctx, int n) {
    y_ = N_VNew_Serial(n, ctx);
    tmp_ = N_VNew_Serial(n, ctx);
    N_VConst(0.0, y_);
    N_VEnableFusedOps_Serial(y_, SUNTRUE);
  }
  ~Integrator() {
    soft.reset();
    stiff.reset();
    N_VDestroy(tmp_);
    N_VDestroy(y_);
  }
  double* y() { return N_VGetArrayPointer(y_); }
  void harvest() {  // adds the counters since the last restart
    if (!live) return;
    long s = 0, r = 0;
    cur->counters(&s, &r);
    steps += s;
    rhs += r;
    if (cur == stiff.get()) stiff_steps += s;
    live = false;
  }
  void restart(double t, double hmax, double tstop, int* dir, bool stiff_now) {
    harvest();
    cur = stiff && stiff_now ? stiff.get() : soft.get();
    cur->restart(t, y_, hmax, tstop, dir);
    live = true;
  }
  int advance(double tout, double* t) { return cur->advance(tout, y_, t); }
  void root_info(int* info) { cur->root_info(info); }
  const double* dky(double t) {
    cur->dky(t, tmp_);
    return N_VGetArrayPointer(tmp_);
  }
  double step_start() { return cur->step_start(); }
};

// One case through the hybrid event loop (MODEL.md "Events" and "When a case ends"); returns
// h_max (0 without a lift-off), NaN on a solver failure.
double run_case(Integrator& I, Model& M) {
  double* y = I.y();
  const int n = M.n();
  const double rest = -M.m * M.g / M.k;
  if (M.sub == Sub::rigid) {
    y[0] = rest, y[1] = 0.0;
  } else if (M.sub == Sub::compliant) {
    const double ys = -M.m * M.g / M.k_s;
    y[0] = rest + ys, y[1] = 0.0, y[2] = ys, y[3] = 0.0, y[4] = 0.0;
  } else {
    const double z0 = M.m * M.g / M.k_g;
    y[0] = rest - z0, y[1] = 0.0, y[2] = z0, y[3] = 0.0;
  }
  y[1] -= M.ma_m * M.A * M.w * std::cos(M.phi);  // the start impulse
  M.running = true;
  M.intruding = false;
  const double g0 = M.gap(y);
  M.ground = g0 < 0.0 || (g0 == 0.0 && y[1] <= 0.0);
  if (M.sub == Sub::granular && M.ground) M.intruding = M.yields(y, M.xa2(0.0));

  const double t_limit = M.T + 5.0;
  double t = 0.0, h_max = -HUGE_VAL, apex = 0.0, seg_start = 0.0;
  bool flown = false;
  int dir[kRoots];
  double buf[5];
  const auto restart = [&](double ts) {
    M.directions(dir);
    I.restart(ts, M.max_step(), M.running ? M.T : t_limit, dir, M.stiff_now());
    seg_start = ts;
  };
  const auto close_flight = [&] { h_max = flown ? std::max(h_max, apex) : h_max; };
  // Rigid ground, airborne with the actuator stopped: the rest of the flight is ballistic, its
  // apex in closed form (cvode_solver.cpp's finish_ballistic). The substrates integrate it (in
  // the centre-of-mass frame, to the touchdown that ends the case), as substrate_solver.cpp does.
  const auto ballistic = [&](double x, double v) {
    apex = std::max(apex, v > 0.0 ? x + 0.5 * v * v / M.g : x);
    close_flight();
    I.harvest();
    return h_max;  // a flight is open here, so h_max is its apex or higher
  };
  // Returns true where the case ends (rigid: a lift-off after T).
  const auto lift_off = [&](double tl) {
    M.ground = false;
    if (flown) close_flight();
    flown = true;
    apex = y[0];  // the physical state: on the ground
    if (!M.running && M.sub == Sub::rigid) return true;
    M.to_air(tl, y);
    restart(tl);
    return false;
  };
  // Returns true where the case ends (the first touchdown after T).
  const auto touch_down = [&](double tl) {
    const double* p = M.physical(tl, y, buf);
    std::copy(p, p + n, y);  // back to the physical state
    if (M.sub == Sub::compliant) {
      const double v = y[1], u = y[3], closing = M.e * (v - u);
      const double v_after = (M.m * v + M.m_s * u + M.m_s * closing) / (M.m + M.m_s);
      y[1] = v_after;
      y[3] = v_after - closing;
    } else {
      y[1] *= M.e;
    }
    M.ground = true;
    if (M.sub == Sub::granular) M.intruding = M.yields(y, M.xa2(tl));
    if (!M.running) return true;  // rule 1: the first touchdown after T
    restart(tl);
    return false;
  };
  restart(0.0);
  int events = 0;
  for (;;) {
    const double tstop = M.running ? M.T : t_limit;
    const int flag = I.advance(tstop, &t);
    if (flag < 0) {
      I.harvest();
      return NAN;
    }
    if (flag == 1) {
      int info[kRoots] = {0, 0, 0, 0};
      I.root_info(info);
      if (++events > kMaxEvents) {  // production's max_events: the case fails
        I.harvest();
        g_last_error = "more than " + std::to_string(kMaxEvents) + " events";
        return NAN;
      }
      bool restarted = false;
      if (info[kSwitch] != 0) {  // granular.cpp's on_root: the mode from the state
        M.intruding = M.yields(y, M.xa2(t));
        restarted = true;
      }
      if (info[kMargin] != 0) break;  // rule 2: can never lift off again
      const double* p = M.physical(t, y, buf);
      if (info[kGap] != 0) {
        if (M.ground ? lift_off(t) : touch_down(t)) {
          if (M.ground) break;
          return ballistic(y[0], y[1]);
        }
        continue;
      }
      if (info[kVel] != 0) {
        // Rigid: a v root past a crossing of x = 0 (a hop or a dip inside the last step, which
        // the gap's sign never showed) ends the phase at that crossing, bisected on the step's
        // interpolant (cvode_solver.cpp's locate_crossing).
        const bool up = M.ground;
        if (M.sub == Sub::rigid && (up ? p[0] > 0.0 : info[kVel] > 0 && p[0] < 0.0)) {
          double lo = std::max(I.step_start(), seg_start), hi = t;
          const double sign = up ? 1.0 : -1.0;
          for (int i = 0; i < 200 && hi - lo > 2.0 * 1e-16 * std::fabs(hi); ++i) {
            const double mid = 0.5 * (lo + hi);
            (sign * M.physical(mid, I.dky(mid), buf)[0] > 0.0 ? hi : lo) = mid;
          }
          const double* yc = I.dky(hi);
          std::copy(yc, yc + n, y);
          t = hi;
          if (up ? lift_off(t) : touch_down(t)) {
            if (M.ground) break;
            return ballistic(y[0], y[1]);
          }
          continue;
        }
        if (!M.ground && info[kVel] < 0) apex = std::max(apex, p[0]);
      }
      if (restarted) {
        restart(t);
        continue;
      }
      if (t < tstop) continue;
    }
    if (!M.running) break;  // the time limit
    // At T. In the air the physical x there is a candidate apex: the stop impulse can turn v from
    // rising to falling, a maximum of x that no v root sees; the centre of mass keeps its velocity.
    const double* p = M.physical(t, y, buf);
    if (!M.ground) apex = std::max(apex, p[0]);
    if (M.ground) y[1] += M.ma_m * M.A * M.w * std::cos(M.w * M.T + M.phi);  // the stop impulse
    if (!M.ground && M.sub == Sub::rigid) {
      const double x = p[0], v = y[1];  // v: the centre of mass's, the robot's once stopped
      M.running = false;
      return ballistic(x, v);
    }
    M.running = false;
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
  bool check = false;  // only the references, the own loop's agreement and its steps, no sweep
  int repeat = 3;
  std::string only;  // one substrate by name (empty: all)
};

// An integrator for the loop: the non-stiff phases' stepper and, optionally, CVODE BDF + Newton
// for the stiff ones (an intruding foot).
enum class Soft { adams, erk };
struct Scheme {
  std::string name;
  Soft soft;
  int table;  // ERK: a table id, -1 the default (order 4)
  bool bdf_stiff;
};

std::unique_ptr<Integrator> make_integrator(SUNContext ctx, Model* M, const Scheme& sc, double rtol) {
  const double atol = rtol * (1e-12 / 3e-10);  // liftoff's default ratio
  auto I = std::make_unique<Integrator>(ctx, M->n());
  if (sc.soft == Soft::adams) I->soft = std::make_unique<CvodeStepper>(ctx, I->y_, M, false, rtol, atol);
  else I->soft = std::make_unique<ErkStepper>(ctx, I->y_, M, sc.table, rtol, atol);
  if (sc.bdf_stiff) I->stiff = std::make_unique<CvodeStepper>(ctx, I->y_, M, true, rtol, atol);
  return I;
}

struct Row {
  std::string scheme;
  double rtol, med, max, us, steps, stiff_steps, rhs;
  int failed;
};

double atol_for(double rtol) { return rtol * (1e-12 / 3e-10); }

double rel_err(double h, double ref) {
  // Relative to h_ref, with a floor of 0.1 mm so that tiny hops do not dominate.
  return std::fabs(h - ref) / std::max(std::fabs(ref), 1e-4);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? NAN : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / double(v.size());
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

std::vector<Case> grid(int fstep, int pstep) {
  // A subsample of the paper's grid: linspace(2, 30, 112) x 2 pi j / 60.
  std::vector<Case> cases;
  for (int i = 0; i < 112; i += fstep)
    for (int j = 0; j < 60; j += pstep) cases.push_back({2.0 + 28.0 * i / 111.0, 2.0 * M_PI * j / 60.0});
  return cases;
}

liftoff::RobotParams robot_on(Ground gr) {
  liftoff::RobotParams r;
  if (gr.kind == Sub::compliant) {
    liftoff::CompliantPlatform p;
    p.m_s = r.mass();
    p.k_s = r.k;
    p.zeta_s = 0.05;
    r.substrate = p;
  } else if (gr.kind == Sub::granular) {
    liftoff::GranularBed b;
    b.k_g = gr.k_g;
    r.substrate = b;
  }
  return r;
}

std::vector<double> reference(Ground gr, const std::vector<Case>& cases, liftoff::Method method, double rtol, int repeat,
                              double* us, std::vector<double>* steps = nullptr) {
  liftoff::SolverOptions o;
  o.method = method;
  o.rtol = rtol;
  o.atol = atol_for(rtol);
  o.motor = false;
  liftoff::Simulator sim(o);
  const liftoff::RobotParams r = robot_on(gr);
  std::vector<double> h(cases.size());
  if (steps) steps->assign(cases.size(), 0.0);
  liftoff::JumpResult res;
  const double t = best_us_per_case(cases.size(), repeat, [&](std::size_t i) {
    liftoff::Actuation a;
    a.frequency = cases[i].f;
    a.phase = cases[i].phi;
    sim.run(r, a, res);
    h[i] = res.status == liftoff::Status::ok ? res.h_max : NAN;
    if (steps) (*steps)[i] = double(res.stats.steps);
  });
  if (us) *us = t;
  return h;
}

// One setting over the grid: h_max per case, best-of-repeat time per case, work per case.
Row measure(SUNContext ctx, Ground gr, const Scheme& sc, double rtol, const std::vector<Case>& cases,
            const std::vector<double>& ref, int repeat, std::vector<double>* h_out = nullptr,
            std::vector<double>* steps_out = nullptr) {
  Model M(gr, 10.0, 0.0);
  std::unique_ptr<Integrator> I = make_integrator(ctx, &M, sc, rtol);
  std::vector<double> h(cases.size()), st(cases.size());
  std::string first_error;
  const double us = best_us_per_case(cases.size(), repeat, [&](std::size_t i) {
    M = Model(gr, cases[i].f, cases[i].phi);
    const long s0 = I->steps;
    h[i] = run_case(*I, M);
    st[i] = double(I->steps - s0);
    if (std::isnan(h[i]) && first_error.empty()) {
      char where[96];
      std::snprintf(where, sizeof where, "f = %.4f Hz, phi = %.4f: ", cases[i].f, cases[i].phi);
      first_error = where + g_last_error;
    }
  });
  std::vector<double> err;
  int failed = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    if (std::isnan(ref[i])) continue;
    if (std::isnan(h[i])) ++failed;
    else err.push_back(rel_err(h[i], ref[i]));
  }
  if (!first_error.empty())
    std::fprintf(stdout, "  (%s, rtol %.0e: %d failed, first: %s)\n", sc.name.c_str(), rtol, failed, first_error.c_str());
  if (h_out) *h_out = h;
  if (steps_out) *steps_out = st;
  const double n = double(cases.size()) * repeat;  // the counters ran over every repeat
  return Row{sc.name, rtol, median(err), err.empty() ? NAN : *std::max_element(err.begin(), err.end()),
             us, I->steps / n, I->stiff_steps / n, I->rhs / n, failed};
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

// Time per case at a given median (or max) error: log-log interpolation along the tolerance sweep
// (rows in order of decreasing rtol), at the first bracketing pair of rows without failed cases.
// NaN outside the sweep's range.
double time_at(const std::vector<Row>& rows, const std::string& scheme, double target, bool use_max) {
  const Row* prev = nullptr;
  for (const Row& r : rows) {
    if (r.scheme != scheme) continue;
    if (r.failed > 0) {  // a row with failed cases is not at equal accuracy: it breaks the sweep
      prev = nullptr;
      continue;
    }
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
    else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) cfg.only = argv[++i];
    else {
      std::printf(
          "liftoff_bench_arkode [--quick] [--check] [--repeat N] [--only SUBSTRATE]: ARKODE ERKStep against CVODE on the three\n"
          "substrates and a stiff bed (paper sine, A = 4 mm, N = 1), a tolerance sweep each, errors of h_max\n"
          "against liftoff::simulate (CVODE, rtol 1e-13). --quick: a 7 x 5 grid (the stiff bed 4 x 3), fewer\n"
          "tolerances; --check: only the own loop's agreement and steps against liftoff::simulate, no sweep;\n"
          "--repeat: best of N (3); --only: rigid, compliant, granular or granular-stiff.\n");
      return std::strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  SUNContext ctx = nullptr;
  SUNContext_Create(nullptr, &ctx);
  const std::vector<double> rtols = cfg.quick ? std::vector<double>{1e-6, 1e-8, 3e-10, 1e-10, 1e-11}
                                              : std::vector<double>{1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 3e-9, 1e-9,
                                                                    3e-10, 1e-10, 3e-11, 1e-11};
  // The stiff bed (k_g = 1e8, MODEL.md's) runs on a 7 x 5 grid. At rtol 3e-7 and looser the
  // production scheme chatters at the held/intruding switch there (liftoff::simulate ends those
  // cases at max_steps, the loop at max_events), so those rows run once; so does Dormand-Prince
  // everywhere, explicit and stability-bound while the foot intrudes (hundreds of ms per case),
  // only from rtol 1e-8 down.
  const std::vector<double> rtols_dp_stiff = cfg.quick ? std::vector<double>{3e-10, 1e-11}
                                                       : std::vector<double>{1e-8, 1e-9, 3e-10, 1e-10, 1e-11};
  const Ground grounds[] = {{Sub::rigid, 0.0, "rigid"},
                            {Sub::compliant, 0.0, "compliant"},
                            {Sub::granular, 2000.0, "granular"},
                            {Sub::granular, 1e8, "granular-stiff"}};
  const std::vector<Case> cases = cfg.quick ? grid(16, 12) : grid(4, 4);
  const std::vector<Case> cases_stiff = cfg.quick ? grid(32, 20) : grid(16, 12);
  std::printf("cases: %zu (f in [2, 30] Hz x phi in [0, 2 pi)), the stiff bed %zu, best of %d (the stiff bed's rows noted there: 1), atol = rtol * %.3g m\n",
              cases.size(), cases_stiff.size(), cfg.repeat, atol_for(1.0));
  std::printf("error: |h - h_ref| / max(h_ref, 0.1 mm); h_ref: liftoff::simulate, CVODE, rtol 1e-13\n");
  std::printf("time: this thread's CPU time, each case's best of the repeats, mean over the cases\n");
  std::printf("ERK tables' observed order at fixed steps (x'' = -x, h = 0.1 and 0.05): default %.2f, "
              "DORMAND_PRINCE_7_4_5 %.2f, VERNER_8_5_6 %.2f, FEHLBERG_13_7_8 %.2f\n",
              observed_order(ctx, -1), observed_order(ctx, ARKODE_DORMAND_PRINCE_7_4_5),
              observed_order(ctx, ARKODE_VERNER_8_5_6), observed_order(ctx, ARKODE_FEHLBERG_13_7_8));

  const Scheme adams{"cvode-adams", Soft::adams, 0, false};
  const Scheme adams_bdf{"cvode-adams+bdf", Soft::adams, 0, true};
  const Scheme erk4{"erk-default(4)", Soft::erk, -1, false};
  const Scheme dp{"erk-dp-7-4-5", Soft::erk, ARKODE_DORMAND_PRINCE_7_4_5, false};
  const Scheme dp_bdf{"erk-dp+bdf", Soft::erk, ARKODE_DORMAND_PRINCE_7_4_5, true};
  const Scheme verner{"erk-verner-8-5-6", Soft::erk, ARKODE_VERNER_8_5_6, false};
  const Scheme fehlberg{"erk-fehlberg-13-7-8", Soft::erk, ARKODE_FEHLBERG_13_7_8, false};

  std::vector<std::string> summary;
  for (const Ground& gr : grounds) {
    if (!cfg.only.empty() && cfg.only != gr.name) continue;
    const bool stiff_bed = gr.kind == Sub::granular && gr.k_g > 1e6;
    const std::vector<Case>& cs = stiff_bed ? cases_stiff : cases;
    std::printf("\n## %s\n\n", gr.name);
    if (gr.kind == Sub::granular) std::printf("k_g = %g N/m, b_g = 200 kg/m, %zu cases\n", gr.k_g, cs.size());
    if (stiff_bed) std::printf("rows at rtol >= 3e-7 and all of erk-dp-7-4-5's ran once (best of 1)\n");
    // The first scheme is production's: CVODE Adams on rigid ground and the platform, Adams while
    // the foot is held or in the air and BDF while it intrudes on the bed.
    std::vector<Scheme> schemes;
    if (gr.kind != Sub::granular) schemes = {adams, erk4, dp, verner, fehlberg};
    else if (!stiff_bed) schemes = {adams_bdf, adams, erk4, dp, dp_bdf, verner, fehlberg};
    else schemes = {adams_bdf, dp_bdf, dp};
    const Scheme& base_scheme = schemes[0];

    double us_prod = 0.0;
    std::vector<double> prod_steps;
    const std::vector<double> ref = reference(gr, cs, liftoff::Method::cvode, 1e-13, 1, nullptr);
    const std::vector<double> prod = reference(gr, cs, liftoff::Method::cvode, 3e-10, cfg.repeat, &us_prod, &prod_steps);
    int ref_failed = 0;
    for (double h : ref) ref_failed += std::isnan(h);
    if (ref_failed) std::printf("reference: %d cases failed and are left out\n", ref_failed);
    if (gr.kind == Sub::rigid) {  // the reference against the closed forms
      const std::vector<double> ex = reference(gr, cs, liftoff::Method::exact, 3e-10, 1, nullptr);
      std::vector<double> e;
      for (std::size_t i = 0; i < cs.size(); ++i) e.push_back(rel_err(ref[i], ex[i]));
      std::printf("reference vs the exact method: median %.2e, max %.2e\n", median(e), *std::max_element(e.begin(), e.end()));
    }

    // Sanity: the own loop at tight tolerance against liftoff::simulate, with the production
    // scheme, Dormand-Prince and (on the bed) the hybrid.
    std::vector<Scheme> own = {base_scheme, dp};
    if (gr.kind == Sub::granular) own.push_back(dp_bdf);
    for (const Scheme& sc : own) {
      std::vector<double> h;
      measure(ctx, gr, sc, 1e-13, cs, ref, 1, &h);
      std::vector<double> e;
      int bad = 0;
      for (std::size_t i = 0; i < cs.size(); ++i) {
        if (std::isnan(ref[i])) continue;
        const double d = std::isnan(h[i]) ? HUGE_VAL : rel_err(h[i], ref[i]);
        e.push_back(d);
        if (d > 1e-8) {
          ++bad;
          std::printf("  disagrees: f = %.4f Hz, phi = %.4f: own %.12g, liftoff %.12g\n", cs[i].f, cs[i].phi, h[i], ref[i]);
        }
      }
      std::printf("own loop (%s, rtol 1e-13) vs liftoff::simulate: median %.2e, max %.2e, %d of %zu cases above 1e-8\n",
                  sc.name.c_str(), median(e), *std::max_element(e.begin(), e.end()), bad, e.size());
    }
    {
      std::vector<double> e;
      for (std::size_t i = 0; i < cs.size(); ++i)
        if (!std::isnan(ref[i]) && !std::isnan(prod[i])) e.push_back(rel_err(prod[i], ref[i]));
      std::printf("liftoff::simulate at its defaults (rtol 3e-10, motor off): %.1f us/case, median error %.2e, max %.2e\n",
                  us_prod, median(e), *std::max_element(e.begin(), e.end()));
    }
    {  // Steps: the own loop's production scheme against liftoff::simulate's stats.steps, rtol 3e-10.
      std::vector<double> h, st;
      measure(ctx, gr, base_scheme, 3e-10, cs, ref, 1, &h, &st);
      int same = 0, within = 0;
      double worst = 0.0;
      std::size_t iw = 0;
      for (std::size_t i = 0; i < cs.size(); ++i) {
        const double d = st[i] - prod_steps[i];
        same += d == 0.0;
        within += std::fabs(d) <= 0.02 * prod_steps[i] + 1.0;
        if (std::fabs(d) > std::fabs(worst)) worst = d, iw = i;
      }
      std::printf("steps per case at rtol 3e-10: own loop (%s) %.1f, liftoff::simulate %.1f; equal in %d of %zu cases, "
                  "within 2%% + 1 in %d; largest difference %+.0f (f = %.4f Hz, phi = %.4f: own %.0f, liftoff %.0f)\n\n",
                  base_scheme.name.c_str(), mean(st), mean(prod_steps), same, cs.size(), within, worst, cs[iw].f,
                  cs[iw].phi, st[iw], prod_steps[iw]);
    }
    if (cfg.check) continue;

    std::printf("| integrator | rtol | median err | max err | us/case | steps/case | BDF steps/case | RHS/case | failed |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    std::vector<Row> rows;
    for (const Scheme& sc : schemes)
      for (double rt : stiff_bed && sc.soft == Soft::erk && !sc.bdf_stiff ? rtols_dp_stiff : rtols) {
        const bool once = stiff_bed && (rt > 2e-7 || (sc.soft == Soft::erk && !sc.bdf_stiff));
        const Row r = measure(ctx, gr, sc, rt, cs, ref, once ? 1 : cfg.repeat);
        rows.push_back(r);
        std::printf("| %s | %.0e | %.2e | %.2e | %.1f | %.0f | %.0f | %.0f | %d |\n", r.scheme.c_str(), r.rtol, r.med, r.max,
                    r.us, r.steps, r.stiff_steps, r.rhs, r.failed);
        std::fflush(stdout);
      }

    // At equal accuracy: the production scheme's error at its default rtol 3e-10, median and max
    // over the grid.
    const std::string base = base_scheme.name;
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
                  "%s: fastest at median error %.2e is %s, %.1f us/case against %s's %.1f (%.2fx faster)", gr.name,
                  target[0], best.c_str(), best_t, base.c_str(), t_cv[0], t_cv[0] / best_t);
    summary.push_back(line);
  }
  if (!cfg.check) {
    std::printf("\n## summary\n\n");
    for (const std::string& l : summary) std::printf("- %s\n", l.c_str());
  }
  SUNContext_Free(&ctx);
  return 0;
}
