#pragma once
// What both CVODE event loops (rigid ground's and the substrates') check before and after each
// step: the case's event and step budgets, and a failed step, each as the status that ends it.

#include <cvode/cvode.h>

#include <optional>
#include <string>

#include "cvode/sundials.hpp"
#include "liftoff/result.hpp"
#include "liftoff/simulate.hpp"

namespace liftoff::detail {

// CVODE's root search tells signs apart by products (g_lo * g_mid < 0), which can underflow to
// 0: the search then never ends (SUNDIALS 6.4.1, met with a subnormal amplitude, where v at an
// apex came out as 7e-315). Subnormal root values are raised to the smallest normal number,
// with their sign, which every ordinary partner keeps apart from 0; a search that still does not
// end within this many root evaluations without a step fails the step instead.
inline constexpr long kMaxRootSearch = 10000;

/// Why a case ends early: its status and message.
struct CaseStop {
  Status status;
  std::string message;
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
