#pragma once
// One integrator memory behind the calls the substrate event loop makes: CVODE (Adams or BDF) or
// ARKODE's explicit Runge-Kutta stepper (ERKStep, Dormand-Prince 5(4)), which share their
// callbacks' signatures, return flags and root finding (docs/arkode.md measures the two).

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "cvode/sundials.hpp"

namespace liftoff::detail {

struct ErkDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};
/// Owns ARKODE's ERKStep memory block.
using ErkMemory = std::unique_ptr<void, ErkDeleter>;

/// A CVODE or ERKStep memory, called through one interface (each call one branch on the kind).
struct Stepper {
  void* mem = nullptr;
  bool erk = false;  ///< ERKStep (else CVODE)

  /// Restarts at (t, y) with the step size estimated afresh.
  void reinit(double t, N_Vector y, CVRhsFn f) const {
    sundials::check(erk ? ERKStepReInit(mem, f, t, y) : CVodeReInit(mem, t, y), "ReInit");
    erk ? ERKStepSetInitStep(mem, 0.0) : CVodeSetInitStep(mem, 0.0);
  }
  /// The first step's size after a restart.
  void set_init_step(double h) const { erk ? ERKStepSetInitStep(mem, h) : CVodeSetInitStep(mem, h); }
  /// The largest step.
  void set_max_step(double h) const {
    sundials::check(erk ? ERKStepSetMaxStep(mem, h) : CVodeSetMaxStep(mem, h), "SetMaxStep");
  }
  /// The root functions' directions.
  void set_root_direction(int* dir) const {
    sundials::check(erk ? ERKStepSetRootDirection(mem, dir) : CVodeSetRootDirection(mem, dir), "SetRootDirection");
  }
  /// The time no step passes.
  void set_stop_time(double t) const {
    sundials::check(erk ? ERKStepSetStopTime(mem, t) : CVodeSetStopTime(mem, t), "SetStopTime");
  }
  /// The most steps from here on.
  void set_max_num_steps(long n) const { erk ? ERKStepSetMaxNumSteps(mem, n) : CVodeSetMaxNumSteps(mem, n); }
  /// One step towards tout (the flag is CVODE's and ARKODE's alike: < 0 failed, 2 a root, 1 tstop).
  int step(double tout, N_Vector y, double* t) const {
    return erk ? ERKStepEvolve(mem, tout, y, t, ARK_ONE_STEP) : CVode(mem, tout, y, t, CV_ONE_STEP);
  }
  /// Which roots fired at the last root return.
  void root_info(int* info) const { erk ? ERKStepGetRootInfo(mem, info) : CVodeGetRootInfo(mem, info); }
  /// The last step's interpolant at t.
  void dky(double t, N_Vector out) const {
    sundials::check(erk ? ERKStepGetDky(mem, t, 0, out) : CVodeGetDky(mem, t, 0, out), "GetDky");
  }
  /// The integrator's own time (the last step's end).
  double current_time() const { return read<double>(ERKStepGetCurrentTime, CVodeGetCurrentTime); }
  /// The last step's size.
  double last_step() const { return read<double>(ERKStepGetLastStep, CVodeGetLastStep); }
  /// Steps since the last restart.
  long steps() const { return read<long>(ERKStepGetNumSteps, CVodeGetNumSteps); }
  /// Right-hand side evaluations since the last restart.
  long rhs_evals() const { return read<long>(ERKStepGetNumRhsEvals, CVodeGetNumRhsEvals); }
  /// Root function evaluations since the last restart.
  long root_evals() const { return read<long>(ERKStepGetNumGEvals, CVodeGetNumGEvals); }
  /// The name of a return flag ("CV_TOO_MUCH_ACC", "ARK_TOO_MUCH_ACC").
  std::string flag_name(int flag) const {
    if (!erk) return sundials::flag_name(flag);
    const std::unique_ptr<char, void (*)(void*)> name(ERKStepGetReturnFlagName(flag), std::free);
    return name ? std::string(name.get()) : "ARK flag " + std::to_string(flag);
  }

 private:
  // One of the integrator's counters or times, through ERKStep's getter or CVODE's.
  template <class T>
  T read(int (*erk_get)(void*, T*), int (*cvode_get)(void*, T*)) const {
    T value{};
    erk ? erk_get(mem, &value) : cvode_get(mem, &value);
    return value;
  }
};

}  // namespace liftoff::detail
