#pragma once
// One Simulator per worker thread, each built by the worker that uses it.

#include <algorithm>
#include <cstddef>
#include <optional>
#include <vector>

#include "liftoff/simulate.hpp"
#include "liftoff/sweep.hpp"

namespace liftoff::detail {

/// min(workers, items) simulators (at least one), built lazily on first use. Building each on
/// its worker thread puts its integrator in that thread's malloc arena, so two workers' CVODE
/// vectors (written every step) never sit side by side on one cache line.
class WorkerSimulators {
 public:
  /// Validates the options (on the calling thread, so bad options throw before any thread starts).
  WorkerSimulators(const SolverOptions& solver, const SweepOptions& sweep, std::size_t items) {
    sweep.validate();
    options_ = solver;
    if (sweep.method) options_.method = *sweep.method;
    options_.validate();
    // A sweep keeps each case's summary only: a trajectory would be recorded and dropped (up to
    // 1e8 rows a case), so none is.
    options_.trajectory = false;
    simulators_.resize(std::max<std::size_t>(1, std::min<std::size_t>(sweep.worker_count(), items)));
  }
  /// Number of workers.
  std::size_t size() const { return simulators_.size(); }
  /// The method every worker runs (SweepOptions::method, else SolverOptions::method).
  Method method() const { return options_.method; }
  /// Worker `w`'s simulator, built on the first call (only worker w may call this).
  Simulator& operator[](std::size_t w) {
    if (!simulators_[w]) simulators_[w].emplace(options_);
    return *simulators_[w];
  }

 private:
  SolverOptions options_;
  std::vector<std::optional<Simulator>> simulators_;
};

}  // namespace liftoff::detail
