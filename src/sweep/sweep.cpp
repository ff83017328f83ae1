// run_sweep: a grid of cases on a thread pool, one Simulator per worker, results as columns.
#include "liftoff/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <utility>

#include <unistd.h>

#include "model/check.hpp"
#include "liftoff/error.hpp"
#include "sweep/columns.hpp"
#include "sweep/parallel.hpp"
#include "sweep/worker_simulators.hpp"

namespace liftoff {
namespace {

// Names the list and index: "frequency[3] = nan: must be finite".
void check_list(const char* name, const std::vector<double>& values, bool (*ok)(double), const char* requirement) {
  if (values.empty()) throw InvalidArgument(std::string(name) + ": empty list; give at least one value");
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i]) && ok(values[i])) continue;
    // The name is built only on failure: a grid's lists can be long.
    const std::string item = std::string(name) + "[" + std::to_string(i) + "]";
    detail::require_finite(item.c_str(), values[i]);
    detail::fail_parameter(item.c_str(), values[i], requirement);
  }
}

// Multiplies list sizes, refusing a product that wraps around.
std::size_t checked_product(std::initializer_list<std::size_t> sizes) {
  std::size_t product = 1;
  for (std::size_t n : sizes) {
    if (n != 0 && product > std::numeric_limits<std::size_t>::max() / n)
      throw InvalidArgument("grid: the number of cases overflows std::size_t");
    product *= n;
  }
  return product;
}

// MemAvailable from /proc/meminfo (what the kernel can give without swapping); the free
// physical pages where that file is missing.
std::size_t available_memory() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::size_t kib = 0;
  std::string unit;
  while (meminfo >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  const long pages = sysconf(_SC_AVPHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) return std::size_t(pages) * std::size_t(page);
  return std::numeric_limits<std::size_t>::max();
}

}  // namespace

namespace detail {

void check_memory(std::size_t count, const SweepOptions& options) {
  const double bytes = double(count) * double(SweepResult::bytes_per_case);
  // A table under 16 MiB is left to the allocator: reading /proc/meminfo costs about as much as
  // a dozen exact cases, which a small batch (an optimiser's population) pays every call.
  if (options.max_result_bytes == 0 && bytes <= double(std::size_t(16) << 20)) return;
  const std::size_t limit = options.max_result_bytes != 0 ? options.max_result_bytes : available_memory();
  if (bytes > double(limit)) {
    char buffer[320];
    std::snprintf(buffer, sizeof buffer,
                  "cases = %zu: the result table needs %.3g bytes, more than the %.3g bytes %s; "
                  "run the grid in ranges (run_sweep_range or sweep_chunks)",
                  count, bytes, double(limit),
                  options.max_result_bytes != 0 ? "of max_result_bytes" : "of available memory");
    throw InvalidArgument(buffer);
  }
}

void store_row(const JumpResult& r, std::size_t row, SweepResult& out) {
  out.h_max[row] = r.h_max;
  out.n_flights[row] = r.n_flights;
  out.mode[row] = r.mode;
  out.t_first_liftoff[row] = r.t_first_liftoff;
  out.t_liftoff[row] = r.t_liftoff;
  out.v_takeoff[row] = r.v_takeoff;
  out.flight_time[row] = r.flight_time;
  out.h_tof[row] = r.h_tof;
  out.peak_power[row] = r.peak_power;
  out.peak_power_lab[row] = r.peak_power_lab;
  out.work[row] = r.work;
  out.peak_force[row] = r.peak_force;
  out.peak_motor_power[row] = r.peak_motor_power;
  out.motor_work[row] = r.motor_work;
  out.positive_work[row] = r.positive_work;
  out.efficiency[row] = r.efficiency;
  out.n_impulses[row] = r.n_impulses;
  out.z_max[row] = r.z_max;
  out.substrate_work[row] = r.substrate_work;
  out.platform_peak[row] = r.platform_peak;
  out.t_end[row] = r.t_end;
  out.status[row] = r.status;
  out.steps[row] = std::uint32_t(std::min<long>(r.stats.steps, std::numeric_limits<std::uint32_t>::max()));
  out.done[row] = 1;
}

}  // namespace detail

namespace {

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

void Grid::validate() const {
  check_list("frequency", frequency, [](double f) { return f > 0.0; }, "must be positive");
  check_list("phase", phase, [](double) { return true; }, "must be finite");
  check_list("amplitude", amplitude, [](double a) { return a >= 0.0; }, "must be non-negative");
  check_list("cycles", cycles, [](double n) { return n > 0.0; }, "must be positive");
  // The derived limits of Actuation::validate, for the grid's worst combination (both are
  // monotone in each list), so that no case half-way through a long sweep throws.
  const double a_max = *std::max_element(amplitude.begin(), amplitude.end());
  const double f_max = *std::max_element(frequency.begin(), frequency.end());
  const double f_min = *std::min_element(frequency.begin(), frequency.end());
  const double n_max = *std::max_element(cycles.begin(), cycles.end());
  const double n_min = *std::min_element(cycles.begin(), cycles.end());
  if (!std::isfinite(n_max / f_min))
    detail::fail_parameter("cycles / frequency (largest cycles over smallest frequency)", n_max / f_min, "must be finite");
  if (!(n_min / f_max > 0.0))
    detail::fail_parameter("cycles / frequency (smallest cycles over largest frequency)", n_min / f_max,
                           "must not underflow to 0");
  const double w_max = 2.0 * M_PI * f_max;
  detail::require_finite("amplitude * (2 pi frequency)^3 (largest amplitude and frequency)", a_max * w_max * w_max * w_max);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    try {
      robots[i].validate();
    } catch (const InvalidArgument& e) {
      throw InvalidArgument("robots[" + std::to_string(i) + "]." + e.what());
    }
  }
  (void)size();
}

std::size_t Grid::size() const {
  return checked_product({robots.empty() ? 1 : robots.size(), cycles.size(), amplitude.size(), frequency.size(),
                          phase.size()});
}

GridCase Grid::at(std::size_t index) const { return GridCursor(*this).at(index); }

const GridCase& GridCursor::at(std::size_t index) {
  const Grid& g = *grid_;
  if (started_ && index == next_) {
    // The next case: the fastest list (phase) steps, and carries into the slower ones.
    if (++phase_ == g.phase.size()) {
      phase_ = 0;
      if (++frequency_ == g.frequency.size()) {
        frequency_ = 0;
        if (++amplitude_ == g.amplitude.size()) {
          amplitude_ = 0;
          if (++cycles_ == g.cycles.size()) {
            cycles_ = 0;
            ++case_.robot;
          }
        }
      }
    }
  } else {
    // Peel the indices off from the fastest (phase) to the slowest (robot).
    std::size_t rest = index;
    phase_ = rest % g.phase.size();
    rest /= g.phase.size();
    frequency_ = rest % g.frequency.size();
    rest /= g.frequency.size();
    amplitude_ = rest % g.amplitude.size();
    rest /= g.amplitude.size();
    cycles_ = rest % g.cycles.size();
    case_.robot = rest / g.cycles.size();
  }
  case_.actuation.phase = g.phase[phase_];
  case_.actuation.frequency = g.frequency[frequency_];
  case_.actuation.amplitude = g.amplitude[amplitude_];
  case_.actuation.cycles = g.cycles[cycles_];
  started_ = true;
  next_ = index + 1;
  return case_;
}

void SweepOptions::validate() const {
  if (threads < 0) detail::fail_parameter("threads", threads, "must be >= 0 (0: every hardware thread)");
  detail::require_positive("progress_interval", progress_interval);
}

int SweepOptions::worker_count() const {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? int(hw) : 1;
}

void SweepResult::reset(std::size_t first_index, std::size_t rows) {
  first = first_index;
  for (auto* c : {&h_max, &t_first_liftoff, &t_liftoff, &v_takeoff, &flight_time, &h_tof, &peak_power, &peak_power_lab, &work,
                  &peak_force, &peak_motor_power, &motor_work, &positive_work, &efficiency, &z_max,
                  &substrate_work, &platform_peak, &t_end})
    c->assign(rows, std::numeric_limits<double>::quiet_NaN());
  n_flights.assign(rows, 0);
  n_impulses.assign(rows, 0);
  mode.assign(rows, Mode::none);
  status.assign(rows, Status::ok);
  steps.assign(rows, 0);
  done.assign(rows, 0);
  messages.clear();
  n_done = 0;
  cancelled = false;
}

bool bitwise_equal(const SweepResult& a, const SweepResult& b) {
  return a.first == b.first && same_bytes(a.h_max, b.h_max) && same_bytes(a.n_flights, b.n_flights) &&
         same_bytes(a.mode, b.mode) && same_bytes(a.t_first_liftoff, b.t_first_liftoff) &&
         same_bytes(a.t_liftoff, b.t_liftoff) && same_bytes(a.v_takeoff, b.v_takeoff) &&
         same_bytes(a.flight_time, b.flight_time) && same_bytes(a.h_tof, b.h_tof) &&
         same_bytes(a.peak_power, b.peak_power) && same_bytes(a.peak_power_lab, b.peak_power_lab) &&
         same_bytes(a.work, b.work) && same_bytes(a.peak_force, b.peak_force) &&
         same_bytes(a.peak_motor_power, b.peak_motor_power) && same_bytes(a.motor_work, b.motor_work) &&
         same_bytes(a.positive_work, b.positive_work) && same_bytes(a.efficiency, b.efficiency) &&
         same_bytes(a.n_impulses, b.n_impulses) && same_bytes(a.z_max, b.z_max) &&
         same_bytes(a.substrate_work, b.substrate_work) && same_bytes(a.platform_peak, b.platform_peak) &&
         same_bytes(a.t_end, b.t_end) &&
         same_bytes(a.status, b.status) && same_bytes(a.steps, b.steps) && same_bytes(a.done, b.done) &&
         a.messages == b.messages;
}

namespace {

// The part shared by run_sweep_range and sweep_chunks: workers' simulators are built once by
// the caller and reused across ranges. Progress is reported as offset + done of total.
void sweep_range(const Grid& grid, std::size_t first, std::size_t count, SweepResult& out, const RobotParams& robot,
                 detail::WorkerSimulators& simulators, const SweepOptions& sweep, std::size_t progress_offset,
                 std::size_t progress_total) {
  out.reset(first, count);
  if (count == 0) return;
  // Per-worker scratch, allocated here and not per case: the JumpResult's vectors keep their
  // capacity, and failed cases' messages are collected privately and merged after the join.
  // Cache-line aligned so that two workers' per-case writes never share a line.
  struct alignas(64) Scratch {
    explicit Scratch(const Grid& grid) : cursor(grid) {}
    JumpResult result;
    std::vector<std::pair<std::size_t, std::string>> messages;
    GridCursor cursor;  // a worker's claims are runs of consecutive cases
  };
  std::vector<Scratch> scratch;
  scratch.reserve(simulators.size());
  for (std::size_t w = 0; w < simulators.size(); ++w) scratch.emplace_back(grid);
  // An exact case takes ~1.6 us: 32 claims per worker keep a claim's overhead (the shared
  // counter, and the result columns' cache lines that neighbouring claims of two workers share)
  // small beside its work, which 256 did not (paper grid, 2 threads: 5.83-5.89 ms at 13 cases a
  // claim, 5.63-5.75 ms at 105). A CVODE case takes ~140 us, and 256 claims balance them finely.
  const std::size_t chunk =
      sweep.chunk != 0 ? sweep.chunk
                       : detail::auto_chunk(count, simulators.size(), simulators.method() != Method::cvode ? 32 : 256);
  const bool complete = detail::parallel_for(
      count, simulators.size(), chunk, sweep, progress_offset, progress_total,
      [&](std::size_t worker, std::size_t row) {
        const std::size_t index = first + row;
        const GridCase& c = scratch[worker].cursor.at(index);
        const RobotParams& r = grid.robots.empty() ? robot : grid.robots[c.robot];
        JumpResult& result = scratch[worker].result;
        simulators[worker].run(r, c.actuation, result);
        detail::store_row(result, row, out);
        if (result.status != Status::ok && !result.message.empty())
          scratch[worker].messages.emplace_back(index, result.message);
      });
  detail::finish_rows(scratch, complete, out);
}

// Validates everything up front, so that no worker throws for bad input.
detail::WorkerSimulators prepare(const Grid& grid, const RobotParams& robot, const SolverOptions& solver,
                                 const SweepOptions& sweep, std::size_t cases) {
  grid.validate();
  if (grid.robots.empty()) robot.validate();
  return detail::WorkerSimulators(solver, sweep, cases);
}

}  // namespace

void run_sweep_range(const Grid& grid, std::size_t first, std::size_t count, SweepResult& out,
                     const RobotParams& robot, const SolverOptions& solver, const SweepOptions& sweep) {
  grid.validate();
  const std::size_t n = grid.size();
  if (first > n || count > n - first)
    throw InvalidArgument("range [" + std::to_string(first) + ", " + std::to_string(first) + " + " +
                          std::to_string(count) + ") exceeds the grid's " + std::to_string(n) + " cases");
  sweep.validate();
  detail::check_memory(count, sweep);
  detail::WorkerSimulators simulators = prepare(grid, robot, solver, sweep, count);
  sweep_range(grid, first, count, out, robot, simulators, sweep, 0, count);
}

SweepResult run_sweep(const Grid& grid, const RobotParams& robot, const SolverOptions& solver,
                      const SweepOptions& sweep) {
  grid.validate();
  SweepResult out;
  run_sweep_range(grid, 0, grid.size(), out, robot, solver, sweep);
  return out;
}

bool sweep_chunks(const Grid& grid, std::size_t cases_per_chunk, const ChunkConsumer& consume,
                  const RobotParams& robot, const SolverOptions& solver, const SweepOptions& sweep) {
  if (cases_per_chunk == 0) detail::fail_parameter("cases_per_chunk", 0.0, "must be positive");
  if (!consume) throw InvalidArgument("consume: no chunk consumer given");
  grid.validate();
  sweep.validate();
  const std::size_t n = grid.size();
  const std::size_t per_chunk = std::min(cases_per_chunk, n);
  detail::check_memory(per_chunk, sweep);
  detail::WorkerSimulators simulators = prepare(grid, robot, solver, sweep, per_chunk);
  SweepResult chunk;
  for (std::size_t first = 0; first < n; first += per_chunk) {
    const std::size_t count = std::min(per_chunk, n - first);
    sweep_range(grid, first, count, chunk, robot, simulators, sweep, first, n);
    consume(chunk);
    if (chunk.cancelled) return false;
  }
  return true;
}

}  // namespace liftoff
