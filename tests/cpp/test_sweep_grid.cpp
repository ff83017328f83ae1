// Grid order, input validation and the memory check of run_sweep.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "liftoff/error.hpp"
#include "liftoff/sweep.hpp"

using Catch::Contains;
using liftoff::Grid;
using liftoff::InvalidArgument;

TEST_CASE("grid cases run robot slowest, then cycles, amplitude, frequency, phase fastest", "[sweep]") {
  Grid grid;
  grid.frequency = {5.0, 6.0};
  grid.phase = {0.0, 1.0, 2.0};
  grid.amplitude = {0.001, 0.002};
  grid.cycles = {1.0, 2.0};
  liftoff::RobotParams soft;
  soft.k = 4000.0;
  grid.robots = {liftoff::RobotParams{}, soft};
  REQUIRE(grid.size() == 2 * 2 * 2 * 2 * 3);
  // Grid::at (random access) and a GridCursor read in order (its carries from list to list)
  // against the nested loops.
  liftoff::GridCursor cursor(grid);
  std::size_t index = 0;
  for (std::size_t r = 0; r < 2; ++r)
    for (double n : grid.cycles)
      for (double a : grid.amplitude)
        for (double f : grid.frequency)
          for (double p : grid.phase) {
            INFO("case " << index);
            const liftoff::GridCase& d = cursor.at(index);
            const liftoff::GridCase c = grid.at(index++);
            for (const liftoff::GridCase* x : {&c, &d}) {
              CHECK(x->robot == r);
              CHECK(x->actuation.cycles == n);
              CHECK(x->actuation.amplitude == a);
              CHECK(x->actuation.frequency == f);
              CHECK(x->actuation.phase == p);
            }
          }
}

TEST_CASE("a grid cursor read out of order (jumps, repeats, backwards) gives Grid::at's cases", "[sweep]") {
  Grid grid;
  grid.frequency = {5.0, 6.0, 7.0};
  grid.phase = {0.0, 1.0};
  grid.amplitude = {0.001, 0.002};
  liftoff::GridCursor cursor(grid);
  for (const std::size_t i : {std::size_t(5), std::size_t(6), std::size_t(6), std::size_t(0), std::size_t(11),
                              std::size_t(3), std::size_t(4), std::size_t(5), std::size_t(2)}) {
    INFO("case " << i);
    const liftoff::GridCase& c = cursor.at(i);
    const liftoff::GridCase e = grid.at(i);
    CHECK(c.robot == e.robot);
    CHECK(c.actuation.frequency == e.actuation.frequency);
    CHECK(c.actuation.phase == e.actuation.phase);
    CHECK(c.actuation.amplitude == e.actuation.amplitude);
    CHECK(c.actuation.cycles == e.actuation.cycles);
  }
}

TEST_CASE("sweep rows are the single cases in grid order, robots included", "[sweep]") {
  Grid grid;
  grid.frequency = {8.0, 14.0};
  grid.phase = {0.5, 4.0};
  grid.amplitude = {0.003, 0.004};
  liftoff::RobotParams stiff;
  stiff.k = 7000.0;
  grid.robots = {liftoff::RobotParams{}, stiff};
  liftoff::SweepOptions options;
  options.threads = 2;
  const liftoff::SweepResult result = liftoff::run_sweep(grid, {}, {}, options);
  REQUIRE(result.size() == grid.size());
  CHECK(result.n_done == grid.size());
  CHECK_FALSE(result.cancelled);
  liftoff::Simulator sim;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const liftoff::GridCase c = grid.at(i);
    const liftoff::JumpResult one = sim.run(grid.robots[c.robot], c.actuation);
    INFO("case " << i);
    CHECK(result.h_max[i] == one.h_max);
    CHECK(result.n_flights[i] == one.n_flights);
    CHECK(result.mode[i] == one.mode);
    CHECK(result.status[i] == one.status);
    CHECK(result.steps[i] == std::uint32_t(one.stats.steps));
    CHECK(result.done[i] == 1);
  }
  // The two robots really differ, so the robot index is honoured.
  CHECK(result.h_max[0] != result.h_max[8]);
}

TEST_CASE("a grid refuses empty lists and non-finite values, naming the list and index", "[sweep][validation]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  Grid grid;
  grid.frequency = {5.0, 6.0};
  REQUIRE_NOTHROW(grid.validate());

  Grid empty = grid;
  empty.frequency.clear();
  CHECK_THROWS_AS(liftoff::run_sweep(empty), InvalidArgument);
  CHECK_THROWS_WITH(liftoff::run_sweep(empty), Contains("frequency") && Contains("empty"));
  empty = grid;
  empty.phase.clear();
  CHECK_THROWS_WITH(empty.validate(), Contains("phase") && Contains("empty"));

  Grid bad = grid;
  bad.phase = {0.0, 1.0, nan, nan};
  CHECK_THROWS_WITH(bad.validate(), Contains("phase[2]") && Contains("nan"));
  bad = grid;
  bad.amplitude = {0.001, inf};
  CHECK_THROWS_WITH(bad.validate(), Contains("amplitude[1]") && Contains("inf"));
  bad = grid;
  bad.frequency = {5.0, 6.0, -inf};
  CHECK_THROWS_WITH(bad.validate(), Contains("frequency[2]"));
  bad = grid;
  bad.cycles = {1.0, 0.0};
  CHECK_THROWS_WITH(bad.validate(), Contains("cycles[1]") && Contains("positive"));
  bad = grid;
  bad.frequency = {5.0, -1.0};
  CHECK_THROWS_WITH(bad.validate(), Contains("frequency[1]") && Contains("positive"));
  bad = grid;
  bad.robots.resize(3);
  bad.robots[2].k = nan;
  CHECK_THROWS_WITH(bad.validate(), Contains("robots[2].k"));
}

TEST_CASE("sweep options refuse negative threads and bad ranges", "[sweep][validation]") {
  Grid grid;
  grid.frequency = {5.0, 6.0};
  liftoff::SweepOptions options;
  options.threads = -1;
  CHECK_THROWS_AS(liftoff::run_sweep(grid, {}, {}, options), InvalidArgument);
  CHECK_THROWS_WITH(liftoff::run_sweep(grid, {}, {}, options), Contains("threads = -1"));
  options.threads = 0;
  CHECK(options.worker_count() >= 1);
  liftoff::SweepResult out;
  CHECK_THROWS_WITH(liftoff::run_sweep_range(grid, 1, 2, out), Contains("exceeds"));
  liftoff::RobotParams robot;
  robot.m_a = -1.0;
  CHECK_THROWS_WITH(liftoff::run_sweep(grid, robot), Contains("m_a"));
}

TEST_CASE("a result table larger than the memory limit is refused unless run in ranges", "[sweep][memory]") {
  Grid grid;
  grid.frequency = {6.0, 9.0, 12.0, 15.0};
  grid.phase = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
  liftoff::SweepOptions options;
  options.threads = 2;
  options.max_result_bytes = 10 * liftoff::SweepResult::bytes_per_case;
  CHECK_THROWS_AS(liftoff::run_sweep(grid, {}, {}, options), InvalidArgument);
  CHECK_THROWS_WITH(liftoff::run_sweep(grid, {}, {}, options), Contains("cases = 24") && Contains("ranges"));

  // Ten cases at a time fit the limit; the chunks, concatenated, are the whole sweep.
  options.max_result_bytes = 0;
  const liftoff::SweepResult whole = liftoff::run_sweep(grid, {}, {}, options);
  options.max_result_bytes = 10 * liftoff::SweepResult::bytes_per_case;
  std::size_t next = 0;
  std::size_t largest = 0;
  const bool complete = liftoff::sweep_chunks(
      grid, 10,
      [&](const liftoff::SweepResult& chunk) {
        CHECK(chunk.first == next);
        largest = std::max(largest, chunk.size());
        for (std::size_t row = 0; row < chunk.size(); ++row) {
          const std::size_t i = chunk.first + row;
          CHECK(std::memcmp(&chunk.h_max[row], &whole.h_max[i], sizeof(double)) == 0);
          CHECK(std::memcmp(&chunk.t_liftoff[row], &whole.t_liftoff[i], sizeof(double)) == 0);
          CHECK(chunk.steps[row] == whole.steps[i]);
          CHECK(chunk.done[row] == 1);
        }
        next += chunk.size();
      },
      {}, {}, options);
  CHECK(complete);
  CHECK(next == grid.size());
  CHECK(largest == 10);
}

TEST_CASE("a grid far beyond memory is refused before anything is allocated", "[sweep][memory]") {
  Grid grid;
  grid.frequency.assign(100000, 10.0);
  grid.phase.assign(100000, 0.0);
  grid.amplitude = {0.001, 0.002, 0.003, 0.004};  // 4e10 cases, ~3 TB of results
  CHECK_THROWS_WITH(liftoff::run_sweep(grid), Contains("available memory"));
  // Its first cases still run as a range.
  liftoff::SweepResult out;
  liftoff::SweepOptions options;
  options.threads = 1;
  liftoff::run_sweep_range(grid, 5, 3, out, {}, {}, options);
  CHECK(out.first == 5);
  CHECK(out.n_done == 3);
}

TEST_CASE("results take under 160 bytes per case", "[sweep][memory]") {
  // 18 doubles (the paper's fields, the two peak powers, the motor's five and the substrate's
  // three), the flight and impulse counts, mode, status, steps and the done flag: 1e7 cases in
  // 1.59 GB, more through sweep_chunks.
  STATIC_REQUIRE(liftoff::SweepResult::bytes_per_case == 159);
}

TEST_CASE("a sweep records no trajectories: SolverOptions::trajectory changes nothing in it", "[sweep]") {
  // A sweep keeps summaries only; a trajectory asked for would be recorded and dropped (a fuzzer's
  // batch at a 1e-8 s interval took 70 s doing so).
  Grid grid;
  grid.frequency = {6.0, 11.0, 19.0};
  grid.phase = {0.0, 1.6, 4.7};
  liftoff::SolverOptions plain;
  plain.method = liftoff::Method::cvode;
  liftoff::SolverOptions rows = plain;
  rows.trajectory = true;
  rows.sample_interval = 1e-8;
  liftoff::SweepOptions one;
  one.threads = 1;
  CHECK(liftoff::bitwise_equal(liftoff::run_sweep(grid, {}, plain, one), liftoff::run_sweep(grid, {}, rows, one)));
}
