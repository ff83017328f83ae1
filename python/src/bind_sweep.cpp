// _sweep and _min_amplitude: the C++ sweeps with the GIL released, Ctrl-C checked from the
// progress path, and result columns moved into numpy arrays without copying.
#include <pybind11/stl.h>

#include <cstring>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bindings.hpp"
#include "liftoff/error.hpp"
#include "liftoff/sweep.hpp"

namespace liftoff::python {

namespace {

/// Copies a 1-d float array (any dtype numpy can cast) into a vector, in one block.
std::vector<double> to_vector(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
                              const char* name) {
  if (a.ndim() > 1) throw InvalidArgument(std::string(name) + ": must be a scalar or a 1-d array");
  std::vector<double> v(std::size_t(a.size()));
  if (!v.empty()) std::memcpy(v.data(), a.data(), v.size() * sizeof(double));
  return v;
}

/// Moves a vector of one-byte enums into a uint8 numpy array that owns it.
template <class Enum>
py::array_t<std::uint8_t> codes_to_numpy(std::vector<Enum>&& values) {
  static_assert(sizeof(Enum) == 1, "enum columns are one byte");
  auto* owned = new std::vector<Enum>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<Enum>*>(p); });
  return py::array_t<std::uint8_t>({owned->size()}, {std::size_t(1)},
                                   reinterpret_cast<const std::uint8_t*>(owned->data()), free_when_done);
}

}  // namespace

void add_result_columns(SweepResult&& result, py::dict& out) {
  out["h_max"] = to_numpy(std::move(result.h_max));
  out["n_flights"] = to_numpy(std::move(result.n_flights));
  out["mode"] = codes_to_numpy(std::move(result.mode));
  out["t_first_liftoff"] = to_numpy(std::move(result.t_first_liftoff));
  out["t_liftoff"] = to_numpy(std::move(result.t_liftoff));
  out["v_takeoff"] = to_numpy(std::move(result.v_takeoff));
  out["flight_time"] = to_numpy(std::move(result.flight_time));
  out["h_tof"] = to_numpy(std::move(result.h_tof));
  out["peak_power"] = to_numpy(std::move(result.peak_power));
  out["peak_power_lab"] = to_numpy(std::move(result.peak_power_lab));
  out["work"] = to_numpy(std::move(result.work));
  out["peak_force"] = to_numpy(std::move(result.peak_force));
  out["peak_motor_power"] = to_numpy(std::move(result.peak_motor_power));
  out["motor_work"] = to_numpy(std::move(result.motor_work));
  out["positive_work"] = to_numpy(std::move(result.positive_work));
  out["efficiency"] = to_numpy(std::move(result.efficiency));
  out["n_impulses"] = to_numpy(std::move(result.n_impulses));
  out["z_max"] = to_numpy(std::move(result.z_max));
  out["substrate_work"] = to_numpy(std::move(result.substrate_work));
  out["platform_peak"] = to_numpy(std::move(result.platform_peak));
  out["t_end"] = to_numpy(std::move(result.t_end));
  out["status"] = codes_to_numpy(std::move(result.status));
  out["steps"] = to_numpy(std::move(result.steps));
  out["done"] = to_numpy(std::move(result.done));
  py::dict messages;
  for (const auto& [index, text] : result.messages) messages[py::int_(index)] = text;
  out["messages"] = messages;
  out["cancelled"] = result.cancelled;
  out["first"] = result.first;
}

/// SweepOptions whose progress callback takes the GIL (at most every 0.1 s, on the calling
/// thread), lets a pending Ctrl-C raise there, and then calls Python's `progress(done, total)`.
/// A raised Python error travels as error_already_set through the sweep, which stops its
/// workers and rethrows it here; pybind11 turns it back into KeyboardInterrupt.
SweepOptions sweep_options(std::optional<int> threads, py::object progress) {
  SweepOptions options;
  options.threads = threads.value_or(0);
  options.progress_interval = 0.1;
  options.progress = [progress](std::size_t done, std::size_t total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!progress.is_none()) progress(done, total);
  };
  return options;
}

namespace {

std::vector<RobotParams> robot_list(const std::optional<std::vector<RobotParams>>& robots) {
  return robots.value_or(std::vector<RobotParams>{});
}

py::dict run_sweep_py(const py::array_t<double, py::array::c_style | py::array::forcecast>& frequency,
                      const py::array_t<double, py::array::c_style | py::array::forcecast>& phase,
                      const py::array_t<double, py::array::c_style | py::array::forcecast>& amplitude,
                      const py::array_t<double, py::array::c_style | py::array::forcecast>& cycles,
                      std::optional<std::vector<RobotParams>> robots, const std::string& method,
                      std::optional<int> threads, std::optional<double> rtol, std::optional<double> atol,
                      py::object progress, std::size_t first, std::optional<std::size_t> count) {
  // 1. Convert everything while holding the GIL.
  Grid grid;
  grid.frequency = to_vector(frequency, "frequency");
  grid.phase = to_vector(phase, "phase");
  grid.amplitude = to_vector(amplitude, "amplitude");
  grid.cycles = to_vector(cycles, "cycles");
  grid.robots = robot_list(robots);
  const SolverOptions solver = solver_options(method, rtol, atol);
  SweepOptions options = sweep_options(threads, progress);
  grid.validate();
  const std::size_t n = grid.size();
  const std::size_t rows = count.value_or(first <= n ? n - first : 0);
  SweepResult result;
  std::vector<double> in_f, in_phi, in_a, in_n;
  std::vector<std::int32_t> in_robot;
  // 2. Run the core without the GIL.
  {
    py::gil_scoped_release release;
    // First, so that its range and memory checks run before the input columns are allocated.
    run_sweep_range(grid, first, rows, result, {}, solver, options);
    // The input columns, from the same index arithmetic the sweep used.
    for (auto* column : {&in_f, &in_phi, &in_a, &in_n}) column->resize(rows);
    if (!grid.robots.empty()) in_robot.resize(rows);
    GridCursor cursor(grid);
    for (std::size_t row = 0; row < rows; ++row) {
      const GridCase& c = cursor.at(first + row);
      in_f[row] = c.actuation.frequency;
      in_phi[row] = c.actuation.phase;
      in_a[row] = c.actuation.amplitude;
      in_n[row] = c.actuation.cycles;
      if (!in_robot.empty()) in_robot[row] = std::int32_t(c.robot);
    }
  }
  // 3. Build Python objects: every column is moved into a numpy array, not copied.
  py::dict out;
  out["frequency"] = to_numpy(std::move(in_f));
  out["phase"] = to_numpy(std::move(in_phi));
  out["amplitude"] = to_numpy(std::move(in_a));
  out["cycles"] = to_numpy(std::move(in_n));
  if (!in_robot.empty()) out["robot"] = to_numpy(std::move(in_robot));
  add_result_columns(std::move(result), out);
  out["size"] = n;
  return out;
}

py::array_t<double> min_amplitude_py(const py::array_t<double, py::array::c_style | py::array::forcecast>& frequency,
                                     const py::array_t<double, py::array::c_style | py::array::forcecast>& phase,
                                     const py::array_t<double, py::array::c_style | py::array::forcecast>& cycles,
                                     std::optional<RobotParams> robot, double resolution, double amplitude_max,
                                     const std::string& method, std::optional<int> threads,
                                     std::optional<double> rtol, std::optional<double> atol, py::object progress) {
  const std::vector<double> f = to_vector(frequency, "frequency");
  const std::vector<double> phi = to_vector(phase, "phase");
  const std::vector<double> n = to_vector(cycles, "cycles");
  const RobotParams r = robot.value_or(RobotParams{});
  MinAmplitudeOptions bisection;
  bisection.resolution = resolution;
  bisection.amplitude_max = amplitude_max;
  const SolverOptions solver = solver_options(method, rtol, atol);
  const SweepOptions options = sweep_options(threads, progress);
  MinAmplitudeResult result;
  {
    py::gil_scoped_release release;
    result = min_amplitude_grid(f, phi, n, r, bisection, solver, options);
  }
  return to_numpy(std::move(result.amplitude_min));
}

}  // namespace

void bind_sweep(py::module_& m) {
  // The names come from the core's to_string, so the Python categories cannot drift from it.
  m.attr("MODES") = py::make_tuple(to_string(Mode::none), to_string(Mode::single), to_string(Mode::stutter),
                                   to_string(Mode::multi));
  m.attr("STATUSES") = py::make_tuple(to_string(Status::ok), to_string(Status::time_limit),
                                      to_string(Status::step_limit), to_string(Status::event_limit),
                                      to_string(Status::solver_failure));
  m.attr("RESULT_BYTES_PER_CASE") = SweepResult::bytes_per_case;
  m.def("hardware_threads", [] { return std::max(1u, std::thread::hardware_concurrency()); },
        "Number of hardware threads (what threads=None uses).");
  m.def("grid_size",
        [](std::size_t nf, std::size_t np, std::size_t na, std::size_t nc, std::size_t nr) {
          // Each list's values do not matter for the count; only its length.
          Grid g;
          g.frequency.assign(nf, 1.0);
          g.phase.assign(np, 0.0);
          g.amplitude.assign(na, 0.0);
          g.cycles.assign(nc, 1.0);
          g.robots.assign(nr, RobotParams{});
          return g.size();
        },
        py::arg("n_frequency"), py::arg("n_phase"), py::arg("n_amplitude"), py::arg("n_cycles"),
        py::arg("n_robots") = 0, "Number of cases of a grid with lists of these lengths.");
  m.def("_sweep", &run_sweep_py, py::arg("frequency"), py::arg("phase"), py::arg("amplitude"), py::arg("cycles"),
        py::arg("robots") = py::none(), py::arg("method") = "auto", py::arg("threads") = py::none(),
        py::arg("rtol") = py::none(), py::arg("atol") = py::none(), py::arg("progress") = py::none(),
        py::arg("first") = 0, py::arg("count") = py::none(),
        "Runs cases [first, first + count) of the grid frequency x phase x amplitude x cycles (x robots); "
        "order robot slowest ... phase fastest. Returns a dict of numpy columns. Use liftoff.sweep.");
  m.def("_min_amplitude", &min_amplitude_py, py::arg("frequency"), py::arg("phase"), py::arg("cycles"),
        py::arg("robot") = py::none(), py::arg("resolution") = 6.25e-6, py::arg("amplitude_max") = 0.0064,
        py::arg("method") = "auto", py::arg("threads") = py::none(), py::arg("rtol") = py::none(),
        py::arg("atol") = py::none(), py::arg("progress") = py::none(),
        "A_min [m] for cycles x phase x frequency (frequency fastest); NaN where amplitude_max does not "
        "lift off. Use liftoff.min_amplitude.");
}

}  // namespace liftoff::python
