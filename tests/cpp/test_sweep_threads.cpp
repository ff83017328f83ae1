// Determinism across thread counts, progress, cancellation, and failed cases keeping their row.
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "liftoff/error.hpp"
#include "liftoff/sweep.hpp"

using Catch::Contains;
using liftoff::Grid;

namespace {

// A coarse version of the paper grid: f in [2, 30] Hz x phi in [0, 2 pi), A = 4 mm, N = 1.
Grid coarse_paper_grid(int n_frequency, int n_phase) {
  Grid grid;
  for (int i = 0; i < n_frequency; ++i) grid.frequency.push_back(2.0 + 28.0 * i / (n_frequency - 1));
  grid.phase.clear();
  for (int j = 0; j < n_phase; ++j) grid.phase.push_back(2.0 * M_PI * j / n_phase);
  return grid;
}

liftoff::SweepResult sweep_on(const Grid& grid, int threads, liftoff::Method method, std::size_t chunk = 0) {
  liftoff::SweepOptions options;
  options.threads = threads;
  options.method = method;
  options.chunk = chunk;
  return liftoff::run_sweep(grid, {}, {}, options);
}

}  // namespace

TEST_CASE("a sweep is bit-identical on 1, 2 and 4 threads, for each method", "[sweep][determinism]") {
  const Grid grid = coarse_paper_grid(15, 12);
  for (liftoff::Method method : {liftoff::Method::cvode, liftoff::Method::exact}) {
    INFO("method " << int(method));
    const liftoff::SweepResult one = sweep_on(grid, 1, method);
    REQUIRE(one.n_done == grid.size());
    // Chunk 1 and 7 interleave the workers' cases differently from the automatic chunk.
    for (auto [threads, chunk] : {std::pair{2, 0}, std::pair{2, 1}, std::pair{4, 7}, std::pair{4, 0}}) {
      INFO(threads << " threads, chunk " << chunk);
      const liftoff::SweepResult many = sweep_on(grid, threads, method, std::size_t(chunk));
      CHECK(liftoff::bitwise_equal(one, many));
    }
    // Something happened: the grid has both lift-offs and cases without.
    std::size_t lifted = 0;
    for (int n : one.n_flights) lifted += n > 0;
    CHECK(lifted > 0);
    CHECK(lifted < grid.size());
  }
}

TEST_CASE("a range of cases equals the same rows of the whole sweep", "[sweep][range]") {
  const Grid grid = coarse_paper_grid(8, 9);
  liftoff::SweepOptions options;
  options.threads = 2;
  const liftoff::SweepResult whole = liftoff::run_sweep(grid, {}, {}, options);
  liftoff::SweepResult part;
  for (std::size_t first : {std::size_t(0), std::size_t(13), std::size_t(50)}) {
    const std::size_t count = std::min<std::size_t>(22, grid.size() - first);
    liftoff::run_sweep_range(grid, first, count, part, {}, {}, options);  // reuses `part`
    REQUIRE(part.size() == count);
    CHECK(part.first == first);
    for (std::size_t row = 0; row < count; ++row) {
      CHECK(std::memcmp(&part.h_max[row], &whole.h_max[first + row], sizeof(double)) == 0);
      CHECK(std::memcmp(&part.work[row], &whole.work[first + row], sizeof(double)) == 0);
      CHECK(part.mode[row] == whole.mode[first + row]);
    }
  }
}

TEST_CASE("progress is reported from the calling thread, rising to the total", "[sweep][progress]") {
  const Grid grid = coarse_paper_grid(10, 10);
  liftoff::SweepOptions options;
  options.threads = 2;
  options.progress_interval = 0.001;
  std::vector<std::size_t> seen;
  const auto caller = std::this_thread::get_id();
  bool on_caller = true;
  options.progress = [&](std::size_t done, std::size_t total) {
    CHECK(total == grid.size());
    on_caller = on_caller && std::this_thread::get_id() == caller;
    seen.push_back(done);
  };
  const liftoff::SweepResult result = liftoff::run_sweep(grid, {}, {}, options);
  REQUIRE_FALSE(seen.empty());
  CHECK(on_caller);
  CHECK(seen.back() == grid.size());
  for (std::size_t i = 1; i < seen.size(); ++i) CHECK(seen[i] >= seen[i - 1]);
  CHECK(result.n_done == grid.size());
}

TEST_CASE("a cancel flag stops the sweep between cases and says which cases are done", "[sweep][cancel]") {
  // Ten cycles make each case take ~1 ms. The first progress call raises the flag; claims of one
  // case each, so that after it each of the two workers finishes at most the case it is in. No
  // clock is read: on a busy machine the first call only comes later, and the bound still holds.
  Grid grid = coarse_paper_grid(20, 20);
  grid.cycles = {10.0};
  std::atomic<bool> cancel{false};
  liftoff::SweepOptions options;
  options.threads = 2;
  options.chunk = 1;
  options.cancel = &cancel;
  options.progress_interval = 0.001;
  std::size_t done_at_flag = grid.size();
  options.progress = [&](std::size_t done, std::size_t) {
    if (!cancel) done_at_flag = done;
    cancel = true;
  };
  const liftoff::SweepResult partial = liftoff::run_sweep(grid, {}, {}, options);
  CHECK(partial.cancelled);
  CHECK(partial.n_done < grid.size());
  CHECK(partial.n_done <= done_at_flag + 2);
  std::size_t marked = 0;
  for (std::uint8_t d : partial.done) marked += d;
  CHECK(marked == partial.n_done);

  // The rows that are done are exactly those of an uncancelled sweep.
  liftoff::SweepOptions plain;
  plain.threads = 2;
  const liftoff::SweepResult whole = liftoff::run_sweep(grid, {}, {}, plain);
  for (std::size_t i = 0; i < grid.size(); ++i)
    if (partial.done[i]) CHECK(std::memcmp(&partial.h_max[i], &whole.h_max[i], sizeof(double)) == 0);

  // A flag already set runs nothing.
  cancel = true;
  options.progress = nullptr;
  const liftoff::SweepResult none = liftoff::run_sweep(grid, {}, {}, options);
  CHECK(none.cancelled);
  CHECK(none.n_done == 0);
}

TEST_CASE("an exception from the progress callback stops the sweep and reaches the caller", "[sweep][progress]") {
  Grid grid = coarse_paper_grid(20, 20);
  grid.cycles = {10.0};
  liftoff::SweepOptions options;
  options.threads = 2;
  options.progress_interval = 0.001;
  options.progress = [](std::size_t, std::size_t) { throw std::runtime_error("interrupted"); };
  CHECK_THROWS_WITH(liftoff::run_sweep(grid, {}, {}, options), "interrupted");
}

TEST_CASE("a failing case keeps its row with its status and the sweep goes on", "[sweep][failure]") {
  const Grid grid = coarse_paper_grid(12, 6);
  liftoff::SolverOptions solver;
  solver.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  solver.max_steps = 150;  // enough for short cases, too few for long ones
  liftoff::SweepOptions options;
  options.threads = 2;
  const liftoff::SweepResult result = liftoff::run_sweep(grid, {}, solver, options);
  REQUIRE(result.size() == grid.size());
  CHECK(result.n_done == grid.size());
  std::size_t failed = 0;
  std::size_t ok = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    failed += result.status[i] == liftoff::Status::step_limit;
    ok += result.status[i] == liftoff::Status::ok;
  }
  CHECK(failed > 0);
  CHECK(ok > 0);
  // Messages are kept only for failed cases.
  for (const auto& [index, text] : result.messages) CHECK(result.status.at(index) != liftoff::Status::ok);
}

TEST_CASE("the exact method runs in a sweep", "[sweep][exact]") {
  const Grid grid = coarse_paper_grid(8, 6);
  const liftoff::SweepResult cvode = sweep_on(grid, 2, liftoff::Method::cvode);
  const liftoff::SweepResult exact = sweep_on(grid, 2, liftoff::Method::exact);
  REQUIRE(exact.n_done == grid.size());
  // Loose: the methods' agreement is the solvers' own tests; this checks the sweep wiring.
  std::size_t agree = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) agree += exact.n_flights[i] == cvode.n_flights[i];
  CHECK(agree >= grid.size() * 9 / 10);
}
