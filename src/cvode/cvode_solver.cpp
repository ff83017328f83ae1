#include "cvode/cvode_solver.hpp"

#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>

#include "cvode/case_budget.hpp"
#include "simulate/recorder.hpp"

namespace liftoff::detail {

namespace {
constexpr double kInactive = 1.0;  // value of a root slot that cannot fire in this phase
}  // the root search's guard, kMaxRootSearch, is in case_budget.hpp

CvodeSolver::CvodeSolver(const SolverOptions& options) : options_(options) {
  using namespace sundials;
  ctx_ = make_context();
  y_.reset(check_created(N_VNew_Serial(2, ctx_.get()), "N_VNew_Serial"));
  dky_.reset(check_created(N_VNew_Serial(2, ctx_.get()), "N_VNew_Serial"));
  N_VConst(0.0, y_.get());
  // Fused vector operations: CVODE's Nordsieck updates become one call each instead of a
  // chain of N_VLinearSum calls on 2-element vectors (measured: 4.6% fewer instructions).
  check(N_VEnableFusedOps_Serial(y_.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
  const bool adams = options.scheme == CvodeScheme::adams_fixed_point;
  mem_.reset(check_created(CVodeCreate(adams ? CV_ADAMS : CV_BDF, ctx_.get()), "CVodeCreate"));
  void* mem = mem_.get();
  check(CVodeInit(mem, rhs, 0.0, y_.get()), "CVodeInit");
  check(CVodeSetUserData(mem, this), "CVodeSetUserData");
#if SUNDIALS_VERSION_MAJOR < 7
  check(CVodeSetErrHandlerFn(mem, on_error, this), "CVodeSetErrHandlerFn");
#endif
  check(CVodeSStolerances(mem, options.rtol, options.atol), "CVodeSStolerances");
  check(CVodeRootInit(mem, kRoots, roots), "CVodeRootInit");
  check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
  check(CVodeSetMaxHnilWarns(mem, -1), "CVodeSetMaxHnilWarns");
  if (adams) {
    // Two non-stiff states: fixed-point iteration needs no Jacobian and no linear solve.
    nls_.reset(check_created(SUNNonlinSol_FixedPoint(y_.get(), 0, ctx_.get()), "SUNNonlinSol_FixedPoint"));
    check(CVodeSetNonlinearSolver(mem, nls_.get()), "CVodeSetNonlinearSolver");
  } else {
    jac_.reset(check_created(SUNDenseMatrix(2, 2, ctx_.get()), "SUNDenseMatrix"));
    ls_.reset(check_created(SUNLinSol_Dense(y_.get(), jac_.get(), ctx_.get()), "SUNLinSol_Dense"));
    check(CVodeSetLinearSolver(mem, ls_.get(), jac_.get()), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(mem, jacobian), "CVodeSetJacFn");
  }
}

int CvodeSolver::rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) noexcept {
  auto& s = *static_cast<CvodeSolver*>(self);
  const sunrealtype* yv = N_VGetArrayPointer(y);
  sunrealtype* dv = N_VGetArrayPointer(ydot);
  dv[0] = yv[1];
  // In the air with the actuator running the integrated state is the centre of mass, whose
  // motion is ballistic: Adams integrates it exactly, so the flight costs only root checks.
  if (s.cm_frame_) {
    dv[1] = -s.model_->g;
  } else {
    if (s.phase_.running) s.angle_.at(*s.model_, t);
    dv[1] = s.model_->accel(yv[0], yv[1], s.phase_, s.angle_);
  }
  // A non-finite derivative is recoverable: CVODE retries with a smaller step.
  return std::isfinite(dv[0]) && std::isfinite(dv[1]) ? 0 : 1;
}

int CvodeSolver::roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self) noexcept {
  auto& s = *static_cast<CvodeSolver*>(self);
  const State st = s.to_physical(t, N_VGetArrayPointer(y));
  const double x = st.x, v = st.v;
  const Phase p = s.phase_;
  g[kContact] = x;
  g[kVelocity] = v;
  g[kPower] = p.running ? s.model_->p_def_rate(x, v, p, s.angle_) : kInactive;  // to_physical set it
  g[kEnergy] = p.ground && !p.running ? s.model_->energy(x, v) : kInactive;
  if (!guard_roots(g, kRoots)) return -1;  // a NaN guard: fail the step instead
  if (++s.root_calls_ > kMaxRootSearch) {
    s.root_search_cut_ = true;
    return -1;
  }
  return 0;
}

int CvodeSolver::jacobian(sunrealtype, N_Vector, N_Vector, SUNMatrix J, void* self, N_Vector, N_Vector,
                          N_Vector) noexcept {
  const auto& s = *static_cast<CvodeSolver*>(self);
  const double ground = s.phase_.ground ? 1.0 : 0.0;
  SM_ELEMENT_D(J, 0, 0) = 0.0;
  SM_ELEMENT_D(J, 0, 1) = 1.0;
  SM_ELEMENT_D(J, 1, 0) = -ground * s.model_->k_m;
  SM_ELEMENT_D(J, 1, 1) = -ground * s.model_->c_m;
  return 0;
}

void CvodeSolver::on_error(int, const char*, const char* function, char* msg, void* self) noexcept {
  // Keep the message for the result's status instead of printing it from inside a sweep.
  try {
    auto& s = *static_cast<CvodeSolver*>(self);
    s.error_ = std::string(function) + ": " + msg;
  } catch (...) {
  }
}

State CvodeSolver::to_physical(double t, const sunrealtype* y) const {
  // Also leaves the forcing angle at t in angle_ while the actuator runs (roots reads it).
  if (phase_.running) angle_.at(*model_, t);
  if (!cm_frame_) return State{y[0], y[1]};
  const Model& M = *model_;
  return State{y[0] - M.ma_m * M.xa(angle_), y[1] - M.ma_m * M.xa_dot(angle_)};
}

State CvodeSolver::current(double t) const { return to_physical(t, N_VGetArrayPointer(y_.get())); }

State CvodeSolver::interpolate(double t) {
  sundials::check(CVodeGetDky(mem_.get(), t, 0, dky_.get()), "CVodeGetDky");
  return to_physical(t, N_VGetArrayPointer(dky_.get()));
}

double CvodeSolver::locate_crossing(double t_root, bool upward) {
  // A hop (or dip) started and ended inside the last step, so CVODE saw no sign change in x;
  // the v root that flagged it lies in that step, and so does the crossing: bisect x on the
  // step's interpolant, which is valid on [tn - h, tn].
  double tn = 0.0, h = 0.0;
  CVodeGetCurrentTime(mem_.get(), &tn);
  CVodeGetLastStep(mem_.get(), &h);
  double lo = std::max(tn - h, segment_start_), hi = t_root;
  const double sign = upward ? 1.0 : -1.0;  // sign * x is < 0 at lo and > 0 at hi
  for (int i = 0; i < 200 && hi - lo > 2.0 * 1e-16 * std::fabs(hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    (sign * interpolate(mid).x > 0.0 ? hi : lo) = mid;
  }
  return hi;
}

void CvodeSolver::harvest_stats(SolverStats& stats) {
  long n = 0;
  CVodeGetNumSteps(mem_.get(), &n);
  stats.steps += n;
  CVodeGetNumRhsEvals(mem_.get(), &n);
  stats.rhs_evals += n;
  CVodeGetNumGEvals(mem_.get(), &n);
  stats.root_evals += n;
}

void CvodeSolver::restart(double t, State s) {
  void* mem = mem_.get();
  const Model& M = *model_;
  cm_frame_ = !phase_.ground && phase_.running;
  sunrealtype* yv = N_VGetArrayPointer(y_.get());
  if (M.wave) {
    // This segment's piece of the waveform, also at its end (the breakpoint's left limit).
    angle_.piece = piece_;
    angle_.last = stops_[stop_].piece - 1;
    angle_.reset();
    angle_.at(M, t);
  }
  yv[0] = cm_frame_ ? s.x + M.ma_m * (M.wave ? M.xa(angle_) : M.xa(t, true)) : s.x;
  yv[1] = cm_frame_ ? s.v + M.ma_m * (M.wave ? M.xa_dot(angle_) : M.xa_dot(t, true)) : s.v;
  sundials::check(CVodeReInit(mem, t, y_.get()), "CVodeReInit");
  if (M.wave) CVodeSetInitStep(mem, 0.0);  // CVODE's own first step, unless a breakpoint sets one
  // Exact ballistic steps would grow without bound; the guards x and v are sinusoids of
  // frequency f there, so a step of at most 1/16 of a period sees each of their crossings (for
  // another waveform its guard_interval).
  // On the ground, one period of the spring bounds the step: it never binds at sane tolerances,
  // but CVODE's first step has a lower bound of 100 eps |tout|, which for a huge time limit
  // (time_after_stop = 1e20) would otherwise step far past the dynamics and fail to converge.
  const double ground_max_step = 2.0 * M_PI / std::sqrt(M.k_m);
  double air_max_step = 1.0 / (16.0 * M.w / (2.0 * M_PI));
  if (M.wave) {
    air_max_step = M.wave->guard_interval(piece_);
    for (int i = piece_ + 1; i < stops_[stop_].piece; ++i) air_max_step = std::min(air_max_step, M.wave->guard_interval(i));
  }
  sundials::check(CVodeSetMaxStep(mem, cm_frame_ ? air_max_step : ground_max_step), "CVodeSetMaxStep");
  // Only this phase's guards, each with the direction that a root just handled cannot repeat:
  // lift-off upward on the ground, touchdown downward in the air; v falls through 0 at maxima
  // of x (ground: a stepped-over hop if x > 0), and both ways in the air (apex, or a dip).
  int dir[kRoots];
  dir[kContact] = phase_.ground ? +1 : -1;
  dir[kVelocity] = phase_.ground ? -1 : 0;
  dir[kPower] = -1;
  dir[kEnergy] = -1;
  sundials::check(CVodeSetRootDirection(mem, dir), "CVodeSetRootDirection");
  // SUNDIALS 6.4.1 keeps a reached stop time set; every segment sets its own: while the actuator
  // runs, the waveform's next stop (a breakpoint where x_a'' or x_a' jumps, or T), else the time
  // limit.
  sundials::check(CVodeSetStopTime(mem, phase_.running ? piece_end() : t_limit_), "CVodeSetStopTime");
  segment_start_ = t;
}

void CvodeSolver::run(const Model& model, JumpResult& out) {
  model_ = &model;
  error_.clear();
  root_search_cut_ = false;
  angle_ = ForcingAngle{};  // another case: another angle
  piece_ = 0;
  stop_ = 0;
  if (model.wave) stops_ = model.wave->stops();
  // The motor's quadrature to CVODE's own tolerance (its interpolant is no better).
  Recorder rec(model, options_, out, options_.rtol);
  const Model& M = model;
  t_limit_ = M.T + options_.time_after_stop;

  const State rest = options_.initial_state.value_or(State{-M.m * M.g / M.k, 0.0});
  const State s0{rest.x, rest.v - M.ma_m * M.xa_dot_start()};  // the start impulse
  phase_ = Phase{Model::starts_on_ground(s0), true};
  rec.start(rest, s0, phase_);
  restart(0.0, s0);
  ++out.stats.restarts;

  bool done = false;
  auto finish = [&](Status status, double t_end, std::string message = {}) {
    harvest_stats(out.stats);
    rec.finish(status, t_end, std::move(message));
    done = true;
  };
  auto reinit = [&](double t, State s) {
    harvest_stats(out.stats);
    restart(t, s);
    ++out.stats.restarts;
  };
  // Airborne with the actuator stopped: the rest is a closed-form ballistic flight.
  auto finish_ballistic = [&](double t, State s) {
    harvest_stats(out.stats);
    rec.finish_ballistic(t, s);
    done = true;
  };
  auto lift_off = [&](double t, State s) {
    rec.liftoff(t, s);
    phase_.ground = false;
    if (phase_.running) reinit(t, s);
    else finish_ballistic(t, s);
  };
  auto touch_down = [&](double t, State before) {
    const State after{before.x, M.e * before.v};
    rec.touchdown(t, before, after, phase_.running);
    phase_.ground = true;
    // With e = 0 the robot lands at rest on an unloaded spring: if the actuator pulls it up
    // there, it leaves at once (a contact of zero duration), which no root could report.
    if (after.v >= 0.0 && M.accel(t, after.x, after.v, phase_) > 0.0) {
      lift_off(t, after);
      return;
    }
    reinit(t, after);
  };

  double t = 0.0;
  // Each call takes one step (CV_ONE_STEP), so that the motor's quadrature and the trajectory's
  // samples read that step's interpolant: every return covers [t_done, t] within one step. The
  // steps, roots and states are those of CV_NORMAL with tout = tstop: tout is used only by the
  // first call after a restart, for the initial step's estimate, and is tstop whether rows are
  // recorded or not (the next sample time there made a recorded jump differ from an unrecorded one).
  double t_done = 0.0;  // the motor and the samples are complete up to here
  const auto last_piece = [&] { return M.wave ? stops_[stop_].piece - 1 : 0; };
  const auto account = [&](double te) {
    // The meter reads the state on the ground only, where the integrated state is the rod's own.
    if (phase_.running && te > t_done)
      rec.motor_span(t_done, te, phase_.ground, piece_, last_piece(), [&](double ts) {
        sundials::check(CVodeGetDky(mem_.get(), ts, 0, dky_.get()), "CVodeGetDky");
        const sunrealtype* y = N_VGetArrayPointer(dky_.get());
        return State{y[0], y[1]};
      });
    // The rows due before te (one at te itself is an event's, or written below at a step's end).
    for (double ts = rec.next_sample_time(); rec.sampling() && ts < te; ts = rec.next_sample_time())
      rec.sample(ts, interpolate(ts), phase_);
    t_done = te;
  };
  while (!done) {
    if (const auto stop = check_budget(mem_.get(), options_, rec.events(), out.stats.steps)) {
      finish(stop->status, t, stop->message);
      break;
    }
    const double tstop = phase_.running ? piece_end() : t_limit_;
    root_calls_ = 0;  // one step and one root search per call: the root budget is per call
    const int flag = CVode(mem_.get(), tstop, y_.get(), &t, CV_ONE_STEP);
    if (flag < 0) {
      const CaseStop stop = failed_step(flag, root_search_cut_, error_, options_);
      finish(stop.status, t, stop.message);
      break;
    }
    if (flag == CV_ROOT_RETURN) {
      const long restarts = out.stats.restarts;
      int info[kRoots] = {0, 0, 0, 0};
      CVodeGetRootInfo(mem_.get(), info);
      const State s = current(t);
      // A v root past a crossing of x = 0 (a hop or a dip that started and ended inside the last
      // step, which CVODE saw no sign change of x for) ends this phase at that crossing.
      const bool inside = info[kContact] == 0 && info[kEnergy] == 0 && info[kVelocity] != 0 &&
                          (phase_.ground ? s.x > 0.0 : info[kVelocity] > 0 && s.x < 0.0);
      const double tc = inside ? locate_crossing(t, phase_.ground) : t;
      account(tc);
      if (info[kPower] != 0) rec.power_max(t, s, phase_);
      if (info[kEnergy] != 0) {
        rec.closing_event(EventKind::energy_exhausted, t, s, phase_);
        finish(Status::ok, t);
      } else if (info[kContact] != 0) {
        if (phase_.ground) lift_off(t, s);
        else touch_down(t, s);
      } else if (info[kVelocity] != 0) {
        if (inside && phase_.ground) {
          lift_off(tc, interpolate(tc));
        } else if (inside) {
          touch_down(tc, interpolate(tc));
        } else if (!phase_.ground && info[kVelocity] < 0) {
          rec.apex(t, s, phase_);
        }
      }
      // A root exactly at the stop time that needed no restart (a P_def maximum, an apex): the
      // stop follows at once.
      if (done || out.stats.restarts != restarts || t < tstop) continue;
    } else {
      account(t);
    }
    const State s = current(t);
    if (t < tstop) {  // a step's end (with its sample row, if one falls due exactly there)
      if (rec.sampling() && rec.next_sample_time() <= t) rec.sample(t, s, phase_);
      continue;
    }
    // The stop time (SUNDIALS 6.4.1 reports CV_SUCCESS rather than CV_TSTOP_RETURN when tout == tstop).
    if (phase_.running && t < M.T) {
      // A stop of the waveform: the next piece, after the impulse of the jump of x_a' (none in the
      // centre-of-mass frame, where the robot's momentum is unchanged).
      const Waveform::Stop& next = stops_[stop_++];
      piece_ = next.piece;
      const double jump = next.velocity_jump;
      const State after{s.x, s.v - M.ma_m * jump};
      if (jump != 0.0) rec.impulse(t, s, after, phase_, piece_);
      // The motion goes on across the breakpoint: the next piece starts from the last step size
      // instead of CVODE's cautious first step (a rejected step shrinks it where an impulse or a
      // jump of x_a'' needs that), about 7 steps fewer per breakpoint.
      double h_last = 0.0;
      CVodeGetLastStep(mem_.get(), &h_last);
      reinit(t, after);
      CVodeSetInitStep(mem_.get(), h_last);
    } else if (phase_.running) {
      const State after{s.x, s.v + M.ma_m * M.xa_dot_stop()};
      rec.actuator_stop(s, after, phase_.ground);
      phase_.running = false;
      if (!phase_.ground) {
        finish_ballistic(M.T, after);
      } else if (M.energy(after.x, after.v) <= 0.0) {
        rec.closing_event(EventKind::energy_exhausted, M.T, after, phase_);
        finish(Status::ok, M.T);
      } else {
        reinit(M.T, after);
      }
    } else {
      rec.closing_event(EventKind::time_limit, t, s, phase_);
      finish(Status::time_limit, t, "still on the ground at the time limit");
    }
  }
  model_ = nullptr;
}

}  // namespace liftoff::detail
