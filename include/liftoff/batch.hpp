#pragma once
// Lists of waveforms (an optimiser's population, a study's candidates) on the thread pool.

#include <vector>

#include "liftoff/simulate.hpp"
#include "liftoff/sweep.hpp"
#include "liftoff/waveform.hpp"

namespace liftoff {

/// Simulates every robot with every waveform on the thread pool (SweepOptions as for run_sweep):
/// row r * waveforms.size() + w is robots[r] driven by waveforms[w], robot slowest. Every robot and
/// waveform is validated before any case runs (InvalidArgument names the first bad one, as
/// "waveforms[3]: ..."); a case that fails numerically keeps its row and status. The rows are
/// bit-identical for any number of threads.
SweepResult run_batch(const std::vector<RobotParams>& robots, const std::vector<Waveform>& waveforms,
                      const SolverOptions& solver = {}, const SweepOptions& sweep = {});
/// The same for one robot: row w is waveforms[w].
SweepResult run_batch(const RobotParams& robot, const std::vector<Waveform>& waveforms,
                      const SolverOptions& solver = {}, const SweepOptions& sweep = {});

}  // namespace liftoff
