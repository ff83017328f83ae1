// _check_limits and _validate_limits: ActuatorLimits from keyword arguments (liftoff.limits wraps
// them in its dataclass), checked with the GIL released.
#include <pybind11/stl.h>

#include <optional>
#include <utility>

#include "bindings.hpp"
#include "liftoff/limits.hpp"

namespace liftoff::python {

namespace {

ActuatorLimits make_limits(std::optional<std::pair<double, double>> stroke, std::optional<double> max_speed,
                           std::optional<double> max_acceleration, std::optional<double> max_force,
                           std::optional<double> max_power) {
  ActuatorLimits l;
  l.stroke = stroke;
  l.max_speed = max_speed;
  l.max_acceleration = max_acceleration;
  l.max_force = max_force;
  l.max_power = max_power;
  l.validate();
  return l;
}

py::list report_list(const LimitReport& r) {
  py::list out;
  for (const LimitCheck& c : r.checks) {
    py::dict d;
    d["name"] = c.name;
    d["peak"] = c.peak;
    d["t_peak"] = c.t_peak;
    d["limit"] = c.limit ? py::object(py::float_(*c.limit)) : py::object(py::none());
    d["broken"] = c.broken;
    d["t_first"] = c.t_first;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_limits(py::module_& m) {
  m.def(
      "_validate_limits",
      [](std::optional<std::pair<double, double>> stroke, std::optional<double> max_speed, std::optional<double> max_acceleration,
         std::optional<double> max_force, std::optional<double> max_power) {
        make_limits(stroke, max_speed, max_acceleration, max_force, max_power);
      },
      py::arg("stroke"), py::arg("max_speed"), py::arg("max_acceleration"), py::arg("max_force"), py::arg("max_power"),
      "Raises InvalidArgument (a ValueError) naming the first bad limit. Use liftoff.ActuatorLimits.");
  m.def(
      "_check_limits",
      [](const Waveform& waveform, std::optional<RobotParams> robot, const std::string& method,
         std::optional<std::pair<double, double>> stroke, std::optional<double> max_speed, std::optional<double> max_acceleration,
         std::optional<double> max_force, std::optional<double> max_power) {
        const ActuatorLimits limits = make_limits(stroke, max_speed, max_acceleration, max_force, max_power);
        SolverOptions options;
        options.method = parse_method(method);
        LimitReport report;
        {
          py::gil_scoped_release release;
          report = robot ? check_limits(*robot, waveform, limits, options) : check_limits(waveform, limits);
        }
        return report_list(report);
      },
      py::arg("waveform"), py::arg("robot"), py::arg("method"), py::arg("stroke"), py::arg("max_speed"),
      py::arg("max_acceleration"), py::arg("max_force"), py::arg("max_power"),
      "A list of dicts (name, peak, t_peak, limit, broken, t_first). Use liftoff.check_limits.");
}

}  // namespace liftoff::python
