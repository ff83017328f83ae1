// Benchmark: simulate() over the paper's grid (112 frequencies in [2, 30] Hz x 60 phases in
// [0, 2 pi), A = 4 mm, N = 1), single-threaded, for each CVODE scheme side by side.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

#include "liftoff/simulate.hpp"

namespace {

struct Timing {
  double seconds = 0.0;
  double steps = 0.0;
  double h_sum = 0.0;
};

Timing time_grid(const liftoff::SolverOptions& options) {
  using clock = std::chrono::steady_clock;
  const liftoff::RobotParams robot;
  liftoff::Simulator sim(options);
  liftoff::JumpResult result;
  Timing timing;
  const auto t0 = clock::now();
  for (int i = 0; i < 112; ++i) {
    for (int j = 0; j < 60; ++j) {
      liftoff::Actuation act;
      act.frequency = 2.0 + 28.0 * i / 111.0;
      act.phase = 2.0 * M_PI * j / 60.0;
      sim.run(robot, act, result);
      timing.steps += double(result.stats.steps);
      timing.h_sum += result.h_max;
    }
  }
  timing.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  return timing;
}

}  // namespace

int main() {
  const double cases = 112.0 * 60.0;
  liftoff::SolverOptions adams;
  liftoff::SolverOptions bdf;
  bdf.scheme = liftoff::CvodeScheme::bdf_newton_dense;
  const Timing a = time_grid(adams);
  const Timing b = time_grid(bdf);
  std::printf("paper grid: %.0f cases, rtol %.0e, atol %.0e, 1 thread\n", cases, adams.rtol, adams.atol);
  for (const auto& [name, t] : {std::pair{"cvode adams+fixed-point", a}, std::pair{"cvode bdf+newton-dense", b}})
    std::printf("%-26s %8.1f us/case %9.0f cases/s %7.1f steps/case  (sum h %.9f m)\n", name,
                1e6 * t.seconds / cases, cases / t.seconds, t.steps / cases, t.h_sum);
  std::printf("ratio bdf/adams: %.2f\n", b.seconds / a.seconds);
  return 0;
}
