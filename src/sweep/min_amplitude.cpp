// min_amplitude: the experiment's bisection on A for lift-off, in parallel over frequencies.
#include <cmath>
#include <limits>

#include "model/check.hpp"
#include "liftoff/sweep.hpp"
#include "sweep/parallel.hpp"
#include "sweep/worker_simulators.hpp"

namespace liftoff {

MinAmplitudeResult min_amplitude_grid(const std::vector<double>& frequencies, const std::vector<double>& phases,
                                      const std::vector<double>& cycles, const RobotParams& robot,
                                      const MinAmplitudeOptions& bisection, const SolverOptions& solver,
                                      const SweepOptions& sweep) {
  detail::require_positive("resolution", bisection.resolution);
  detail::require_positive("amplitude_max", bisection.amplitude_max);
  // A Grid validates the lists with the same messages as a sweep ("frequency[3] = nan: ...").
  Grid grid;
  grid.frequency = frequencies;
  grid.phase = phases;
  grid.amplitude = {bisection.amplitude_max};
  grid.cycles = cycles;
  grid.validate();
  robot.validate();
  const std::size_t n = grid.size();
  detail::WorkerSimulators simulators(solver, sweep, n);

  MinAmplitudeResult out;
  out.amplitude_min.assign(n, std::numeric_limits<double>::quiet_NaN());
  out.done.assign(n, 0);
  // Per-worker scratch, cache-line aligned so that workers' per-case writes never share a line.
  struct alignas(64) Scratch {
    JumpResult result;
    std::size_t runs = 0;
  };
  std::vector<Scratch> scratch(simulators.size());
  const auto user_cancelled = [&] { return sweep.cancel != nullptr && sweep.cancel->load(std::memory_order_relaxed); };

  // One item is one whole bisection: its ~10 cases depend on each other, so they stay on one
  // worker, and the items (frequencies) are what runs in parallel.
  const bool complete = detail::parallel_for(
      n, simulators.size(), sweep.chunk == 0 ? 1 : sweep.chunk, sweep, 0, n, [&](std::size_t worker, std::size_t i) {
        // Frequency fastest here (unlike a Grid's phase-fastest order): one A_min(f) curve per
        // (cycles, phase) is then a contiguous slice.
        Actuation act;
        act.frequency = frequencies[i % frequencies.size()];
        act.phase = phases[(i / frequencies.size()) % phases.size()];
        act.cycles = cycles[i / (frequencies.size() * phases.size())];
        const auto lifts = [&](double amplitude) {
          act.amplitude = amplitude;
          simulators[worker].run(robot, act, scratch[worker].result);
          ++scratch[worker].runs;
          return scratch[worker].result.n_flights >= 1;
        };
        if (!lifts(bisection.amplitude_max)) {
          out.done[i] = 1;  // NaN: even the largest amplitude does not lift off
          return;
        }
        // A = 0 never lifts off, so [0, amplitude_max] brackets the threshold. Stopping at a
        // width <= resolution (not <) keeps A on the encoder's grid with the default values:
        // 0.0064 m = 1024 x 6.25e-6 m, ten halvings.
        double lo = 0.0;
        double hi = bisection.amplitude_max;
        // The slack absorbs rounding: 0.0064 / 2^10 is not exactly 6.25e-6 in binary.
        const double width = bisection.resolution * (1.0 + 1e-9);
        while (hi - lo > width) {
          if (user_cancelled()) return;  // between cases; this item stays not done
          const double mid = 0.5 * (lo + hi);
          (lifts(mid) ? hi : lo) = mid;
        }
        out.amplitude_min[i] = hi;
        out.done[i] = 1;
      });
  for (const Scratch& w : scratch) out.simulations += w.runs;
  std::size_t finished = 0;
  for (std::uint8_t d : out.done) finished += d;
  out.cancelled = !complete || finished != n;
  return out;
}

std::vector<double> min_amplitude(const std::vector<double>& frequencies, double phase, double cycles,
                                  const RobotParams& robot, const MinAmplitudeOptions& bisection,
                                  const SolverOptions& solver, const SweepOptions& sweep) {
  return min_amplitude_grid(frequencies, {phase}, {cycles}, robot, bisection, solver, sweep).amplitude_min;
}

}  // namespace liftoff
