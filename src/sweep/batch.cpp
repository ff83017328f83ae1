// run_batch: robots x waveforms on the thread pool, one Simulator per worker, results as columns.
#include "liftoff/batch.hpp"

#include <string>
#include <utility>

#include "liftoff/error.hpp"
#include "sweep/columns.hpp"
#include "sweep/parallel.hpp"
#include "sweep/worker_simulators.hpp"

namespace liftoff {

namespace {

// Validates an item of a list, naming it: "waveforms[3]: breakpoints[0] = ...".
template <class T>
void validate_each(const char* name, const std::vector<T>& items) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    try {
      items[i].validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string(name) + "[" + std::to_string(i) + "]: " + e.what());
    }
  }
}

}  // namespace

SweepResult run_batch(const std::vector<RobotParams>& robots, const std::vector<Waveform>& waveforms,
                      const SolverOptions& solver, const SweepOptions& sweep) {
  if (robots.empty()) throw InvalidArgument("robots: empty list; give at least one robot");
  validate_each("robots", robots);
  validate_each("waveforms", waveforms);
  sweep.validate();
  const std::size_t n = robots.size() * waveforms.size();
  detail::check_memory(n, sweep);
  detail::WorkerSimulators simulators(solver, sweep, n);
  SweepResult out;
  out.reset(0, n);
  if (n == 0) return out;
  struct alignas(64) Scratch {  // per worker, on its own cache lines (as run_sweep's)
    JumpResult result;
    std::vector<std::pair<std::size_t, std::string>> messages;
  };
  std::vector<Scratch> scratch(simulators.size());
  // Claims as run_sweep's: small ones where every case is a ~1.5 us closed form, else 256 a worker.
  bool all_sine = true;
  for (const Waveform& w : waveforms) all_sine = all_sine && w.sine() != nullptr;
  const std::size_t chunk = sweep.chunk != 0 ? sweep.chunk
                                             : detail::auto_chunk(n, simulators.size(),
                                                                  simulators.method() != Method::cvode && all_sine ? 32 : 256);
  const bool complete = detail::parallel_for(n, simulators.size(), chunk, sweep, 0, n, [&](std::size_t worker, std::size_t row) {
    JumpResult& result = scratch[worker].result;
    simulators[worker].run(robots[row / waveforms.size()], waveforms[row % waveforms.size()], result);
    detail::store_row(result, row, out);
    if (result.status != Status::ok && !result.message.empty()) scratch[worker].messages.emplace_back(row, result.message);
  });
  detail::finish_rows(scratch, complete, out);
  return out;
}

SweepResult run_batch(const RobotParams& robot, const std::vector<Waveform>& waveforms, const SolverOptions& solver,
                      const SweepOptions& sweep) {
  return run_batch(std::vector<RobotParams>{robot}, waveforms, solver, sweep);
}

}  // namespace liftoff
