#include "substrate/substrate_solver.hpp"

#include <cvode/cvode.h>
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
constexpr double kInactive = 1.0;     // value of a root slot that cannot fire in this phase
constexpr int kMaxExtraRoots = 4;
}  // namespace

SubstrateSolver::SubstrateSolver(const SolverOptions& options) : options_(options) {
  ctx_ = sundials::make_context();
}

SubstrateSolver::~SubstrateSolver() = default;

SubstrateSolver::Integrator& SubstrateSolver::integrator_for(const Substrate& substrate) {
  using namespace sundials;
  Integrator& it = integrators_[std::size_t(dynamics_index(substrate))];
  if (it.adams) return it;  // made at the kind's first case
  it.dynamics = make_ground_dynamics(substrate);
  it.n = it.dynamics->size();
  it.roots = kOwnRoots + it.dynamics->extra_roots();
  SUNContext ctx = ctx_.get();
  it.y.reset(check_created(N_VNew_Serial(it.n, ctx), "N_VNew_Serial"));
  it.dky.reset(check_created(N_VNew_Serial(it.n, ctx), "N_VNew_Serial"));
  it.scratch.reset(check_created(N_VNew_Serial(it.n, ctx), "N_VNew_Serial"));
  N_VConst(0.0, it.y.get());
  // Fused vector operations, as on rigid ground (cvode_solver.cpp): CVODE's Nordsieck updates
  // and every CVodeGetDky (the meter's nodes, the samples) become one call each instead of a
  // chain of N_VLinearSum calls on 4- or 5-element vectors. CVODE's own vectors are clones of y;
  // dky receives the interpolant. Results bit-identical; 4.4% fewer instructions on the bed.
  check(N_VEnableFusedOps_Serial(it.y.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
  check(N_VEnableFusedOps_Serial(it.dky.get(), SUNTRUE), "N_VEnableFusedOps_Serial");
  const auto make = [&](int lmm) {
    CvodeMemory memory(check_created(CVodeCreate(lmm, ctx), "CVodeCreate"));
    void* mem = memory.get();
    check(CVodeInit(mem, rhs, 0.0, it.y.get()), "CVodeInit");
    check(CVodeSetUserData(mem, this), "CVodeSetUserData");
#if SUNDIALS_VERSION_MAJOR < 7
    check(CVodeSetErrHandlerFn(mem, on_error, this), "CVodeSetErrHandlerFn");
#endif
    check(CVodeSStolerances(mem, options_.rtol, options_.atol), "CVodeSStolerances");
    check(CVodeRootInit(mem, it.roots, roots), "CVodeRootInit");
    check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
    check(CVodeSetMaxHnilWarns(mem, -1), "CVodeSetMaxHnilWarns");
    return memory;
  };
  // Adams with fixed-point iterations wherever the motion is not stiff (the air, a held foot, a
  // platform): high orders and no Jacobian.
  it.adams = make(CV_ADAMS);
  it.nls.reset(check_created(SUNNonlinSol_FixedPoint(it.y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
  check(CVodeSetNonlinearSolver(it.adams.get(), it.nls.get()), "CVodeSetNonlinearSolver");
  const NonstiffScheme scheme = options_.nonstiff;
  if (scheme == NonstiffScheme::erk_dormand_prince ||
      (scheme == NonstiffScheme::automatic && it.dynamics->explicit_rk_faster())) {
    // Dormand-Prince 5(4) on the non-stiff phases: at equal accuracy the faster on the platform
    // and the massless foot's bed (docs/arkode.md). Its tolerances are the options' times
    // kErkTolerance: at one tolerance it is several times more accurate than Adams.
    it.erk.reset(check_created(ERKStepCreate(rhs, 0.0, it.y.get(), ctx), "ERKStepCreate"));
    void* mem = it.erk.get();
    check(ERKStepSetUserData(mem, this), "ERKStepSetUserData");
#if SUNDIALS_VERSION_MAJOR < 7
    check(ERKStepSetErrHandlerFn(mem, on_error, this), "ERKStepSetErrHandlerFn");
#endif
    check(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
    check(ERKStepSStolerances(mem, kErkTolerance * options_.rtol, kErkTolerance * options_.atol), "ERKStepSStolerances");
    check(ERKStepRootInit(mem, it.roots, roots), "ERKStepRootInit");
    check(ERKStepSetNoInactiveRootWarn(mem), "ERKStepSetNoInactiveRootWarn");
    check(ERKStepSetMaxHnilWarns(mem, -1), "ERKStepSetMaxHnilWarns");
  }
  if (it.dynamics->stiff()) {
    // An intruding foot relaxes at (k + k_g) / c, far faster than the drive: BDF with Newton
    // iterations on a dense Jacobian, which CVODE forms by differences (a handful of states).
    it.bdf = make(CV_BDF);
    it.jac.reset(check_created(SUNDenseMatrix(it.n, it.n, ctx), "SUNDenseMatrix"));
    it.ls.reset(check_created(SUNLinSol_Dense(it.y.get(), it.jac.get(), ctx), "SUNLinSol_Dense"));
    check(CVodeSetLinearSolver(it.bdf.get(), it.ls.get(), it.jac.get()), "CVodeSetLinearSolver");
    // The step follows the error estimate up as soon as it allows growth: CVODE's default keeps h
    // until it could grow 1.5 times, to spare Newton matrices, but the intrusion's solution is
    // graded towards the ends of the phase, where z' behaves like a square root of the time
    // (b_g z'^2 >> c z'), and on such a mesh a held h costs steps: 298 BDF steps a case on the
    // paper grid against 261, for 8 more Newton matrices (4 x 4) a case. (SUNDIALS 6.2 and later;
    // older ones keep their default.)
#if SUNDIALS_VERSION_MAJOR > 6 || (SUNDIALS_VERSION_MAJOR == 6 && SUNDIALS_VERSION_MINOR >= 2)
    check(CVodeSetEtaFixedStepBounds(it.bdf.get(), 0.0, 1.0001), "CVodeSetEtaFixedStepBounds");
#endif
  }
  return it;
}

double SubstrateSolver::actuator_accel(double t) {
  if (!phase_.running) return 0.0;
  const Model& M = *model_;
  angle_.at(M, t);
  return M.wave ? angle_.d.a : -M.A * M.w * M.w * angle_.sin;
}

double SubstrateSolver::derivatives(double t, const double* y, double* ydot) {
  const Model& M = *model_;
  const double xa2 = actuator_accel(t);
  const double fs = it_->dynamics->rhs(M, y, phase_.ground, phase_.running, ydot);
  const double a = -M.ma_m * xa2 + fs / M.m - M.g;
  ydot[kV] = a;
  return a;
}

int SubstrateSolver::rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) noexcept {
  auto& s = *static_cast<SubstrateSolver*>(self);
  sunrealtype* dv = N_VGetArrayPointer(ydot);
  const sunrealtype* yv = N_VGetArrayPointer(y);
  if (s.phase_.ground || !s.free_flight_) {
    s.derivatives(t, yv, dv);
  } else {
    // In the air the integrated state is the robot's centre of mass, ballistic, and the
    // substrate's state at lift-off, constant (in_air() moves it in closed form): Adams
    // integrates all of it exactly, so a flight costs only the root checks.
    for (int i = 0; i < s.it_->n; ++i) dv[i] = 0.0;
    dv[kX] = yv[kV];
    dv[kV] = -s.model_->g;
  }
  for (int i = 0; i < s.it_->n; ++i)
    if (!std::isfinite(dv[i])) return 1;  // recoverable: CVODE retries with a smaller step
  return 0;
}

void SubstrateSolver::actuator(double t, double& xa, double& ua) {
  const Model& M = *model_;
  if (!phase_.running) {
    xa = M.xa(M.T, false);  // held at its end
    ua = 0.0;
    return;
  }
  angle_.at(M, t);
  xa = M.xa(angle_);
  ua = M.xa_dot(angle_);
}

const double* SubstrateSolver::physical(double t, const double* y) {
  if (phase_.ground || !free_flight_) return y;
  double xa, ua;
  actuator(t, xa, ua);
  const int n = it_->n;
  phys_[kX] = y[kX] - model_->ma_m * xa;
  phys_[kV] = y[kV] - model_->ma_m * ua;
  it_->dynamics->in_air(*model_, t - t_air_, y + kSub, phys_.data() + kSub);
  phys_[std::size_t(n) - 1] = y[n - 1];
  return phys_.data();
}

void SubstrateSolver::to_air_frame(double t, double* y) {
  double xa, ua;
  actuator(t, xa, ua);
  y[kX] += model_->ma_m * xa;
  y[kV] += model_->ma_m * ua;
  t_air_ = t;
}

State SubstrateSolver::place(double t, const double* y) { return place_physical(t, physical(t, y)); }

State SubstrateSolver::place_physical(double t, const double* p) {
  double a;
  if (!it_->dynamics->place_reads_accel()) {
    // Only the forcing angle at t is needed (the root functions read it): no right-hand side.
    actuator_accel(t);
    a = 0.0;
  } else if (phase_.ground || !free_flight_) {
    a = derivatives(t, p, N_VGetArrayPointer(it_->scratch.get()));
  } else {
    a = -model_->ma_m * actuator_accel(t) - model_->g;
  }
  it_->dynamics->place(*model_, p, phase_.ground, a);
  return State{p[kX], p[kV]};
}

int SubstrateSolver::roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self) noexcept {
  auto& s = *static_cast<SubstrateSolver*>(self);
  const double* yv = s.physical(t, N_VGetArrayPointer(y));  // once: in the air it has closed forms to evaluate
  const State st = s.place_physical(t, yv);
  const Model& M = *s.model_;
  const Phase p = s.phase_;
  GroundDynamics& dyn = *s.it_->dynamics;
  g[kContact] = dyn.gap(yv);
  g[kVelocity] = p.ground ? kInactive : st.v;
  g[kPower] = p.running ? M.p_def_rate(st.x, st.v, p, s.angle_) : kInactive;
  g[kEnergy] = p.ground && !p.running ? dyn.lift_margin(M, yv) : kInactive;
  g[kGapRate] = dyn.gap_rate(M, yv, p.ground);
  dyn.roots(M, yv, p.ground, g + kOwnRoots);
  if (!guard_roots(g, s.it_->roots)) return -1;
  if (++s.root_calls_ > kMaxRootSearch) {
    s.root_search_cut_ = true;
    return -1;
  }
  return 0;
}

void SubstrateSolver::on_error(int, const char*, const char* function, char* msg, void* self) noexcept {
  try {
    static_cast<SubstrateSolver*>(self)->error_ = std::string(function) + ": " + msg;
  } catch (...) {
  }
}

double SubstrateSolver::locate_crossing(double t_root) {
  const double tn = stepper_.current_time(), h = stepper_.last_step();
  double lo = std::max(tn - h, segment_start_), hi = t_root;
  const double sign = phase_.ground ? 1.0 : -1.0;  // sign * gap is < 0 at lo and > 0 at hi
  const GroundDynamics& dyn = *it_->dynamics;
  for (int i = 0; i < 200 && hi - lo > 2.0 * 1e-16 * std::fabs(hi); ++i) {
    const double mid = 0.5 * (lo + hi);
    stepper_.dky(mid, it_->dky.get());
    (sign * dyn.gap(physical(mid, N_VGetArrayPointer(it_->dky.get()))) > 0.0 ? hi : lo) = mid;
  }
  return hi;
}

State SubstrateSolver::interpolate(double t) {
  stepper_.dky(t, it_->dky.get());
  return place(t, N_VGetArrayPointer(it_->dky.get()));
}

void SubstrateSolver::harvest_stats(SolverStats& stats) {
  stats.steps += stepper_.steps();
  stats.rhs_evals += stepper_.rhs_evals();
  stats.root_evals += stepper_.root_evals();
}

void SubstrateSolver::restart(double t) {
  // The stiff phases (an intruding foot) on BDF, the others on Dormand-Prince or Adams.
  const bool erk = bool(it_->erk);
  if (it_->bdf && it_->dynamics->stiff_now(phase_.ground, erk)) {
    stepper_ = Stepper{it_->bdf.get(), false};
  } else {
    stepper_ = erk ? Stepper{it_->erk.get(), true} : Stepper{it_->adams.get(), false};
  }
  const Model& M = *model_;
  if (M.wave) {
    angle_.piece = piece_;
    angle_.last = stops_[stop_].piece - 1;
  }
  angle_.reset();
  stepper_.reinit(t, it_->y.get(), rhs);
  // The substrate's cap (a fraction of the motion's fastest period, so that no contact or switch
  // is stepped over); in the air while the actuator runs, the waveform's guard interval too.
  double max_step = it_->dynamics->max_step(M, phase_.ground);
  if (phase_.running && !phase_.ground) {
    double guard = 1.0 / (16.0 * M.w / (2.0 * M_PI));
    if (M.wave) {
      guard = M.wave->guard_interval(piece_);
      for (int i = piece_ + 1; i < stops_[stop_].piece; ++i) guard = std::min(guard, M.wave->guard_interval(i));
    }
    max_step = std::min(max_step, guard);
  }
  stepper_.set_max_step(max_step);
  int dir[kOwnRoots + kMaxExtraRoots];
  dir[kContact] = phase_.ground ? +1 : -1;
  dir[kVelocity] = -1;
  // The gap's local maxima on the ground, its minima in the air: one on the wrong side of 0 is a
  // contact that began and ended inside the last step (a grazing touch of a rising platform),
  // which no sign change of the gap at the step's ends showed.
  dir[kGapRate] = phase_.ground ? -1 : +1;
  dir[kPower] = -1;
  dir[kEnergy] = -1;
  it_->dynamics->directions(phase_.ground, dir + kOwnRoots);
  stepper_.set_root_direction(dir);
  stepper_.set_stop_time(phase_.running ? piece_end() : t_limit_);
  segment_start_ = t;
}

void SubstrateSolver::run(const Model& model, JumpResult& out) {
  it_ = &integrator_for(*model.substrate);
  GroundDynamics& dyn = *it_->dynamics;
  model_.emplace(model);
  Model& M = *model_;
  M.ground_rate = dyn.ground_rate(M);
  free_flight_ = dyn.free_flight();
  error_.clear();
  root_search_cut_ = false;
  angle_ = ForcingAngle{};
  piece_ = 0;
  stop_ = 0;
  if (M.wave) stops_ = M.wave->stops();
  Recorder rec(M, options_, out, options_.rtol);
  t_limit_ = M.T + options_.time_after_stop;
  sunrealtype* y = N_VGetArrayPointer(it_->y.get());

  // The rest under gravity at 0-, the robot's state relative to its spring's base.
  const State rest = options_.initial_state.value_or(State{-M.m * M.g / M.k, 0.0});
  dyn.start(M, rest, y);
  phase_ = Phase{true, false};
  const State before = place(0.0, y);
  y[kV] -= M.ma_m * M.xa_dot_start();  // the start impulse
  const double g0 = dyn.gap(y);
  phase_ = Phase{g0 < 0.0 || (g0 == 0.0 && y[kV] <= 0.0), true};
  if (phase_.ground) {
    dyn.enter_contact(M, y, actuator_accel(0.0));
  } else {
    dyn.lift_off(y);
  }
  const State after = place(0.0, y);
  rec.start(before, after, phase_);
  dyn.observe(y);
  restart(0.0);
  ++out.stats.restarts;

  bool done = false;
  double work_at_stop = JumpResult::nan;  // the substrate's work integral at T (NaN: not reached)
  const auto finish = [&](Status status, double t_end, std::string message = {}) {
    harvest_stats(out.stats);
    rec.finish(status, t_end, std::move(message));
    dyn.write(out);
    out.substrate_work = work_at_stop;
    done = true;
  };
  ReturnProgress progress;
  const auto reinit = [&](double t) {
    harvest_stats(out.stats);
    restart(t);
    progress.restart(t);
    ++out.stats.restarts;
  };
  double t = 0.0, t_done = 0.0;
  const auto last_piece = [&] { return M.wave ? stops_[stop_].piece - 1 : 0; };
  const auto account = [&](double te) {
    if (phase_.running && te > t_done)
      rec.motor_span(t_done, te, M.spring_loaded(phase_.ground), piece_, last_piece(), [&](double ts) { return interpolate(ts); });
    for (double ts = rec.next_sample_time(); rec.sampling() && ts < te; ts = rec.next_sample_time())
      rec.sample(ts, interpolate(ts), phase_);
    t_done = te;
  };
  while (!done) {
    long left = 0;
    if (const auto stop = check_budget(options_, rec.events(), out.stats.steps, stepper_.steps(), left)) {
      finish(stop->status, t, stop->message);
      break;
    }
    stepper_.set_max_num_steps(left);
    const double tstop = phase_.running ? piece_end() : t_limit_;
    // Each call takes at most one step and one root search: the root budget is per call (ERK's
    // dense output evaluates the right-hand side inside a search, so rhs() cannot reset it).
    // tout is tstop, as in the rigid loop: the samples are read off each step's interpolant.
    root_calls_ = 0;
    const int flag = stepper_.step(tstop, it_->y.get(), &t);
    if (flag < 0) {
      const CaseStop stop = failed_step(flag, stepper_.flag_name(flag), root_search_cut_, error_, options_);
      finish(stop.status, t, stop.message);
      break;
    }
    if (const auto stop = progress.after_return(t)) {
      finish(stop->status, t, stop->message);
      break;
    }
    int info[kOwnRoots + kMaxExtraRoots] = {};
    if (flag == CV_ROOT_RETURN) {
      stepper_.root_info(info);
      // A gap extreme past 0 (a contact inside the last step): this phase ends at its crossing,
      // where the integration restarts; the roots found later in the step are found again.
      const double gap = dyn.gap(physical(t, y));
      if (info[kContact] == 0 && info[kEnergy] == 0 && info[kGapRate] != 0 && (phase_.ground ? gap > 0.0 : gap < 0.0)) {
        t = locate_crossing(t);
        stepper_.dky(t, it_->y.get());
        for (int i = 0; i < it_->roots; ++i) info[i] = 0;
        info[kContact] = 1;
      }
    }
    account(t);
    dyn.observe(physical(t, y));
    if (flag == CV_ROOT_RETURN) {
      const State s = place(t, y);
      bool restart_needed = false;
      if (info[kPower] != 0) rec.power_max(t, s, phase_);
      for (int i = 0; i < it_->roots - kOwnRoots; ++i)
        if (info[kOwnRoots + i] != 0 && dyn.on_root(M, i, physical(t, y), phase_.ground, actuator_accel(t)))
          restart_needed = true;
      if (info[kEnergy] != 0) {
        rec.closing_event(EventKind::energy_exhausted, t, s, phase_);
        finish(Status::ok, t);
        continue;
      }
      if (info[kContact] != 0) {
        if (phase_.ground) {
          dyn.lift_off(y);
          rec.liftoff(t, s);
          phase_.ground = false;
          if (free_flight_) to_air_frame(t, y);
        } else {
          const double* p = physical(t, y);
          if (p != y) std::copy(p, p + it_->n, y);  // back to the physical state
          dyn.touch_down(M, y);
          phase_.ground = true;
          dyn.enter_contact(M, y, actuator_accel(t));
          const State landed = place(t, y);
          rec.touchdown(t, s, landed, phase_.running);
          if (!phase_.running) {  // MODEL.md rule 1: the first touchdown after T ends the case
            finish(Status::ok, t);
            continue;
          }
        }
        restart_needed = true;
      } else if (info[kVelocity] != 0 && !phase_.ground) {
        rec.apex(t, s, phase_);
      }
      if (restart_needed) {
        reinit(t);
        continue;
      }
      if (t < tstop) continue;
    } else if (t < tstop) {
      if (rec.sampling() && rec.next_sample_time() <= t) rec.sample(t, place(t, y), phase_);
      continue;
    }
    const State s = place(t, y);
    if (phase_.running && t < M.T) {
      // A stop of the waveform: the next piece, after the impulse of the jump of x_a'.
      const Waveform::Stop& next = stops_[stop_++];
      piece_ = next.piece;
      // In a free flight the centre of mass keeps its velocity.
      if (phase_.ground || !free_flight_) y[kV] -= M.ma_m * next.velocity_jump;
      if (M.wave) angle_.piece = angle_.last = piece_, angle_.reset();  // the new piece's right limits
      const State after_jump = place(t, y);
      if (next.velocity_jump != 0.0) rec.impulse(t, s, after_jump, phase_, piece_);
      const double h_last = stepper_.last_step();
      reinit(t);
      stepper_.set_init_step(h_last);
    } else if (phase_.running) {
      work_at_stop = y[it_->n - 1];
      // In a free flight the centre of mass keeps its velocity.
      if (phase_.ground || !free_flight_) y[kV] += M.ma_m * M.xa_dot_stop();
      phase_.running = false;
      const State stopped = place(t, y);
      rec.actuator_stop(s, stopped, phase_.ground);
      if (phase_.ground && dyn.lift_margin(M, y) <= 0.0) {
        rec.closing_event(EventKind::energy_exhausted, M.T, stopped, phase_);
        finish(Status::ok, M.T);
      } else {
        reinit(M.T);
      }
    } else {
      rec.closing_event(EventKind::time_limit, t, s, phase_);
      finish(Status::time_limit, t, phase_.ground ? "still on the ground at the time limit" : "still in the air at the time limit");
    }
  }
  model_.reset();
}

}  // namespace liftoff::detail
