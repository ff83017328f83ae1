#pragma once
// What both CVODE event loops (rigid ground's and the substrates') check before and after each
// step: the case's event and step budgets, and a failed step, each as the status that ends it.

#include <cvode/cvode.h>

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "cvode/sundials.hpp"
#include "liftoff/result.hpp"
#include "liftoff/simulate.hpp"

namespace liftoff::detail {

// SUNDIALS 6.4.1's root searches (CVODE's and ARKODE's) tell signs apart by products
// (g_lo * g_hi < 0), which underflow to 0 when both factors are small: the search then never
// ends, or returns the same root again and again. Met with v = 7e-315 at an apex, and with a
// platform's y_s' near 1e-162 at its extremes in the air. guard_roots raises every nonzero value
// below sqrt(DBL_MIN) to it, with its sign, so that a product of two is a normal number; a search
// that still does not end within this many root evaluations in one call of the integrator fails
// the step instead.
inline constexpr long kMaxRootSearch = 10000;

/// The smallest magnitude guard_roots leaves a nonzero root value: sqrt(DBL_MIN).
inline constexpr double kRootFloor = 1.4916681462400413e-154;

/// Readies n root values for SUNDIALS (see kMaxRootSearch): false if one is not finite, which
/// could make the search loop forever; 0 stays a root.
inline bool guard_roots(double* g, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(g[i])) return false;
    if (g[i] != 0.0 && std::fabs(g[i]) < kRootFloor) g[i] = std::copysign(kRootFloor, g[i]);
  }
  return true;
}

/// Why a case ends early: its status and message.
struct CaseStop {
  Status status;
  std::string message;
};

// ARKODE's root search can return roots again and again without stepping: met in the air over a
// platform whose extremes (y_s' = 0) had decayed to 1e-156 m, where it alternated between two
// times 1e-14 s apart with no root flagged, and never took the next step (SUNDIALS 6.4.1). A
// return that is not later than the one before it is a stall; this many in a row fail the case.
inline constexpr int kMaxRootStalls = 100;

/// Counts an integrator's returns (step ends and roots) that do not move time forward.
class ReturnProgress {
 public:
  /// After a restart at t: the next return must pass t.
  void restart(double t) { t_last_ = t, stalls_ = 0; }
  /// After a return at t: the stop if kMaxRootStalls returns in a row did not pass t_last.
  std::optional<CaseStop> after_return(double t) {
    if (t > t_last_) {
      t_last_ = t, stalls_ = 0;
      return std::nullopt;
    }
    if (++stalls_ < kMaxRootStalls) return std::nullopt;
    char when[32];
    std::snprintf(when, sizeof when, "%.17g", t_last_);
    return CaseStop{Status::solver_failure, "the integrator returned " + std::to_string(kMaxRootStalls) +
                                                " times in a row without passing t = " + when + " s"};
  }

 private:
  double t_last_ = 0.0;
  int stalls_ = 0;
};

/// Before a step: the stop if the case used up max_events or max_steps (`steps_done` counted
/// before the integrator's current run, which has taken `used`), else nothing, with the steps
/// left in `left`.
inline std::optional<CaseStop> check_budget(const SolverOptions& o, int events, long steps_done, long used, long& left) {
  if (events > o.max_events)
    return CaseStop{Status::event_limit, "more than max_events = " + std::to_string(o.max_events) + " events"};
  left = o.max_steps - (steps_done + used);
  if (left <= 0) return CaseStop{Status::step_limit, "more than max_steps = " + std::to_string(o.max_steps) + " steps"};
  return std::nullopt;
}

/// check_budget for a CVODE memory `mem`, whose step limit it sets to the steps left.
inline std::optional<CaseStop> check_budget(void* mem, const SolverOptions& o, int events, long steps_done) {
  long used = 0, left = 0;
  CVodeGetNumSteps(mem, &used);
  auto stop = check_budget(o, events, steps_done, used, left);
  if (!stop) CVodeSetMaxNumSteps(mem, left);
  return stop;
}

/// A failed step (flag < 0, CVODE's and ARKODE's flags alike) as the stop that ends the case,
/// with the integrator's flag name and message.
inline CaseStop failed_step(int flag, const std::string& flag_name, bool root_search_cut, const std::string& error,
                            const SolverOptions& o) {
  if (flag == CV_TOO_MUCH_WORK)
    return CaseStop{Status::step_limit, "more than max_steps = " + std::to_string(o.max_steps) + " steps"};
  const std::string cut =
      root_search_cut ? "the root search did not end within " + std::to_string(kMaxRootSearch) + " evaluations; " : "";
  return CaseStop{Status::solver_failure, flag_name + ": " + cut + error};
}

/// A failed CVode call (flag < 0) as the stop that ends the case, with CVODE's own message.
inline CaseStop failed_step(int flag, bool root_search_cut, const std::string& error, const SolverOptions& o) {
  return failed_step(flag, sundials::flag_name(flag), root_search_cut, error, o);
}

}  // namespace liftoff::detail
