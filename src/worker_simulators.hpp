#pragma once
// One Simulator per worker thread, built on the calling thread before any worker starts.

#include <algorithm>
#include <cstddef>
#include <vector>

#include "liftoff/simulate.hpp"
#include "liftoff/sweep.hpp"

namespace liftoff::detail {

/// Validates the options and builds min(workers, items) simulators (at least one). Built here
/// rather than in the workers so that a setup error (e.g. "method not available") is thrown
/// to the caller before any thread starts.
inline std::vector<Simulator> worker_simulators(const SolverOptions& solver, const SweepOptions& sweep,
                                                std::size_t items) {
  sweep.validate();
  SolverOptions options = solver;
  if (sweep.method) options.method = *sweep.method;
  options.validate();
  const std::size_t workers = std::max<std::size_t>(1, std::min<std::size_t>(sweep.worker_count(), items));
  std::vector<Simulator> simulators;
  simulators.reserve(workers);
  for (std::size_t w = 0; w < workers; ++w) simulators.emplace_back(options);
  return simulators;
}

}  // namespace liftoff::detail
