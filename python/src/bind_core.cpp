// Robot, simulate() and the result classes.
#include <pybind11/stl.h>

#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>
#include <utility>

#include "bindings.hpp"
#include "liftoff/error.hpp"

namespace liftoff::python {

namespace {

RobotParams make_robot(double m_a, double m_p, double k, std::optional<double> zeta, std::optional<double> c,
                       double g, std::optional<double> e, std::optional<SubstrateSpec> substrate) {
  RobotParams robot;
  robot.m_a = m_a;
  robot.m_p = m_p;
  robot.k = k;
  // Neither damping parameter given means the paper's zeta; both given is an error.
  robot.zeta = zeta || c ? zeta : std::optional<double>(0.01);
  robot.c = c;
  robot.g = g;
  // The restitution is given once: as e, or as the substrate's e; neither means the paper's 0.8.
  const std::optional<double> substrate_e = substrate ? substrate->e : std::nullopt;
  if (e && substrate_e && !(*e == *substrate_e))
    throw InvalidArgument("e = " + py::repr(py::float_(*e)).cast<std::string>() + " and substrate e = " +
                          py::repr(py::float_(*substrate_e)).cast<std::string>() +
                          ": give the contact's restitution once (e, or the substrate's e)");
  robot.e = e.value_or(substrate_e.value_or(0.8));
  if (substrate) robot.substrate = substrate->substrate;
  robot.validate();
  return robot;
}

/// A trajectory that knows its substrate's kind, which names the substrate's columns.
struct SubstrateTrajectory : Trajectory {
  const char* substrate = RigidGround::name;  ///< the kind of substrate it ran on
};

/// What simulate() returns to Python: the core's result, the substrate it ran on, and its
/// trajectory moved into a SubstrateTrajectory (JumpResult::trajectory is left empty).
struct CaseResult : JumpResult {
  SubstrateSpec substrate;          ///< the robot's substrate (e is the robot's, so unset)
  SubstrateTrajectory samples;      ///< the sampled trajectory, if recorded
};

CaseResult case_result(JumpResult&& result, const Substrate& substrate) {
  CaseResult out;
  static_cast<JumpResult&>(out) = std::move(result);
  static_cast<Trajectory&>(out.samples) = std::move(out.trajectory);
  out.trajectory.clear();
  out.samples.substrate = substrate.name();
  out.substrate = SubstrateSpec{substrate, std::nullopt};
  return out;
}

/// The trajectory columns of a substrate's state, named by kind: (position, rate), or none on rigid ground.
std::pair<const char*, const char*> substrate_columns(const char* kind) {
  const std::string k = kind;
  if (k == CompliantPlatform::name) return {"y_s", "y_s_dot"};
  if (k == GranularBed::name) return {"z", "z_dot"};
  return {nullptr, nullptr};
}

std::string robot_repr(const RobotParams& r) {
  // Python's float repr is the shortest string that round-trips.
  auto num = [](double x) { return py::repr(py::float_(x)).cast<std::string>(); };
  const std::string substrate =
      r.substrate.rigid() ? "" : ", substrate=" + substrate_repr(SubstrateSpec{r.substrate, std::nullopt});
  return "Robot(m_a=" + num(r.m_a) + ", m_p=" + num(r.m_p) + ", k=" + num(r.k) + (r.c ? ", c=" : ", zeta=") +
         num(r.c ? *r.c : r.zeta.value_or(0.0)) + ", g=" + num(r.g) + ", e=" + num(r.e) + substrate + ")";
}

/// A read-only numpy view of a column that keeps `owner` (the Python object holding it) alive.
py::array_t<double> column(const std::vector<double>& values, py::handle owner) {
  py::array_t<double> array({values.size()}, {sizeof(double)}, values.data(), owner);
  py::detail::array_proxy(array.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return array;
}

py::dict flight_dict(const Flight& f) {
  py::dict d;
  d["t_liftoff"] = f.t_liftoff;
  d["v_takeoff"] = f.v_takeoff;
  d["t_apex"] = f.t_apex;
  d["apex"] = f.apex;
  d["t_touchdown"] = f.t_touchdown;
  return d;
}

py::dict stats_dict(const SolverStats& s) {
  py::dict d;
  d["steps"] = s.steps;
  d["rhs_evals"] = s.rhs_evals;
  d["root_evals"] = s.root_evals;
  d["restarts"] = s.restarts;
  d["motor_evals"] = s.motor_evals;
  return d;
}

const char* kTrajectoryColumns[] = {"t", "x", "v", "x_a", "xa_dot", "xA_dot", "p_def", "p_def_lab", "p_ext", "f_motor", "p_motor"};
constexpr int kTrajectoryColumnCount = int(std::size(kTrajectoryColumns));

const std::vector<double>& trajectory_column(const Trajectory& tr, int i) {
  const std::vector<double>* columns[] = {&tr.t,      &tr.x,     &tr.v,         &tr.x_a,  &tr.xa_dot,
                                          &tr.xA_dot, &tr.p_def, &tr.p_def_lab, &tr.p_ext, &tr.f_motor, &tr.p_motor};
  static_assert(std::size(columns) == std::size(kTrajectoryColumns));
  return *columns[i];
}

}  // namespace

Method parse_method(const std::string& name) {
  if (name == "cvode") return Method::cvode;
  if (name == "exact") return Method::exact;
  if (name == "auto") return Method::automatic;
  throw InvalidArgument("method = '" + name + "': unknown method (use 'auto', 'cvode' or 'exact')");
}

SolverOptions solver_options(const std::string& method, std::optional<double> rtol, std::optional<double> atol) {
  SolverOptions options;
  options.method = parse_method(method);
  if (rtol) options.rtol = *rtol;
  if (atol) options.atol = *atol;
  return options;
}

void bind_core(py::module_& m) {
  py::class_<RobotParams>(m, "Robot", "Parameters of the mass-spring robot (SI units); defaults are the paper's.")
      .def(py::init(&make_robot), py::kw_only(), py::arg("m_a") = 1.003, py::arg("m_p") = 0.175,
           py::arg("k") = 5800.0, py::arg("zeta") = py::none(), py::arg("c") = py::none(),
           py::arg("g") = 0.276 * 9.81, py::arg("e") = py::none(), py::arg("substrate") = py::none(),
           "Give the damping as zeta (ratio) or c (N s/m), not both; neither means zeta = 0.01. e defaults to the "
           "substrate's e, else 0.8; substrate (a Substrate) defaults to rigid ground.")
      .def_property_readonly("m_a", [](const RobotParams& r) { return r.m_a; }, "actuator + bearing mass [kg]")
      .def_property_readonly("m_p", [](const RobotParams& r) { return r.m_p; }, "thrust-rod mass [kg]")
      .def_property_readonly("k", [](const RobotParams& r) { return r.k; }, "spring stiffness [N/m]")
      .def_property_readonly("zeta", &RobotParams::damping_ratio, "damping ratio [-]")
      .def_property_readonly("c", &RobotParams::damping, "damping coefficient [N s/m]")
      .def_property_readonly("g", [](const RobotParams& r) { return r.g; }, "effective gravity [m/s^2]")
      .def_property_readonly("e", [](const RobotParams& r) { return r.e; }, "coefficient of restitution [-]")
      .def_property_readonly("m", &RobotParams::mass, "total mass [kg]")
      .def_property_readonly("f0", &RobotParams::natural_frequency, "natural frequency [Hz]")
      .def_property_readonly("substrate", [](const RobotParams& r) { return SubstrateSpec{r.substrate, std::nullopt}; },
                             "what the robot stands on (a Substrate; its restitution is the robot's e)")
      .def("with_substrate", &with_substrate, py::arg("substrate"),
           "A copy of the robot standing on `substrate` (with the substrate's e, if it sets one).")
      .def("__repr__", &robot_repr)
      .def(py::pickle(
          [](const RobotParams& r) {
            return py::make_tuple(r.m_a, r.m_p, r.k, r.zeta ? py::cast(*r.zeta) : py::none(),
                                  r.c ? py::cast(*r.c) : py::none(), r.g, r.e, SubstrateSpec{r.substrate, std::nullopt});
          },
          [](const py::tuple& t) {
            // 7 fields: a robot pickled before substrates existed (rigid ground).
            if (t.size() != 7 && t.size() != 8) throw py::value_error("Robot: not a pickled Robot state");
            return make_robot(t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(),
                              t[3].cast<std::optional<double>>(), t[4].cast<std::optional<double>>(),
                              t[5].cast<double>(), t[6].cast<double>(),
                              t.size() == 8 ? t[7].cast<std::optional<SubstrateSpec>>() : std::nullopt);
          }));

  m.def("natural_frequency",
        [](std::optional<RobotParams> robot) { return robot.value_or(RobotParams{}).natural_frequency(); },
        py::arg("robot") = py::none(), "Undamped natural frequency f0 = sqrt(k/m)/(2 pi) [Hz].");

  py::class_<State>(m, "State", "Position x [m] and velocity v [m/s] of the rod's bottom.")
      .def_readonly("x", &State::x)
      .def_readonly("v", &State::v)
      .def("__repr__", [](const State& s) { return "State(x=" + std::to_string(s.x) + ", v=" + std::to_string(s.v) + ")"; });

  py::class_<Flight>(m, "Flight", "One flight, from lift-off to touchdown.")
      .def_readonly("t_liftoff", &Flight::t_liftoff, "lift-off time [s]")
      .def_readonly("v_takeoff", &Flight::v_takeoff, "rod velocity at lift-off [m/s]")
      .def_readonly("t_apex", &Flight::t_apex, "time of the highest point [s]")
      .def_readonly("apex", &Flight::apex, "highest x [m]")
      .def_readonly("t_touchdown", &Flight::t_touchdown, "touchdown time [s]")
      .def("to_dict", &flight_dict)
      .def("__repr__", [](const Flight& f) { return "Flight(" + py::str(flight_dict(f)).cast<std::string>() + ")"; });

  py::class_<Event>(m, "Event", "A hybrid event with the state just before and just after its jump.")
      .def_property_readonly("kind", [](const Event& e) { return to_string(e.kind); })
      .def_readonly("t", &Event::t, "time [s]")
      .def_readonly("before", &Event::before)
      .def_readonly("after", &Event::after)
      .def("__repr__", [](const Event& e) {
        return std::string("Event(") + to_string(e.kind) + ", t=" + std::to_string(e.t) + ")";
      });

  py::class_<SubstrateTrajectory> trajectory(m, "Trajectory",
                                             "Sampled trajectory; each event adds rows before and after.");
  for (int i = 0; i < kTrajectoryColumnCount; ++i)
    trajectory.def_property_readonly(kTrajectoryColumns[i], [i](py::object self) {
      return column(trajectory_column(self.cast<const SubstrateTrajectory&>(), i), self);
    });
  trajectory.def_property_readonly(
      "substrate_x", [](py::object self) { return column(self.cast<const SubstrateTrajectory&>().substrate_x, self); },
      "the substrate's state [m]: platform y_s (compliant) or foot depth z (granular); empty on rigid ground");
  trajectory.def_property_readonly(
      "substrate_v", [](py::object self) { return column(self.cast<const SubstrateTrajectory&>().substrate_v, self); },
      "its rate [m/s]: y_s' or z'; empty on rigid ground");
  trajectory.def_property_readonly(
      "substrate", [](const SubstrateTrajectory& tr) { return tr.substrate; },
      "the kind of substrate: 'rigid', 'compliant' or 'granular'");
  trajectory.def_property_readonly("on_ground", [](py::object self) {
    const auto& flags = self.cast<const SubstrateTrajectory&>().on_ground;
    py::array_t<bool> out(flags.size());
    auto* data = out.mutable_data();
    for (std::size_t i = 0; i < flags.size(); ++i) data[i] = flags[i] != 0;
    return out;
  });
  trajectory.def("__len__", [](const SubstrateTrajectory& tr) { return tr.size(); });
  trajectory.def(
      "to_pandas",
      [](py::object self) {
        const auto& tr = self.cast<const SubstrateTrajectory&>();
        py::dict columns;
        for (int i = 0; i < kTrajectoryColumnCount; ++i) columns[kTrajectoryColumns[i]] = self.attr(kTrajectoryColumns[i]);
        columns["on_ground"] = self.attr("on_ground");
        const auto [position, rate] = substrate_columns(tr.substrate);
        if (position && tr.substrate_x.size() == tr.size()) {
          columns[position] = self.attr("substrate_x");
          columns[rate] = self.attr("substrate_v");
        }
        return py::module_::import("pandas").attr("DataFrame")(columns);
      },
      "The trajectory as a pandas.DataFrame, one row per sample or event side; on a substrate also its state "
      "(y_s, y_s_dot for a platform; z, z_dot for a granular bed).");

  py::class_<CaseResult>(m, "Result", "Results of one case (MODEL.md's names and units).")
      .def_readonly("h_max", &JumpResult::h_max, "highest x reached [m]; 0 if no lift-off")
      .def_readonly("n_flights", &JumpResult::n_flights, "number of lift-offs")
      .def_property_readonly("mode", [](const CaseResult& r) { return to_string(r.mode); },
                             "'none', 'single', 'stutter' or 'multi'")
      .def_readonly("t_first_liftoff", &JumpResult::t_first_liftoff, "first lift-off time [s]")
      .def_readonly("t_liftoff", &JumpResult::t_liftoff, "lift-off time of the highest flight [s]")
      .def_readonly("v_takeoff", &JumpResult::v_takeoff, "rod velocity at that lift-off [m/s]")
      .def_readonly("flight_time", &JumpResult::flight_time, "air time of the highest flight [s]")
      .def_readonly("h_tof", &JumpResult::h_tof, "g flight_time^2 / 8 [m]")
      .def_readonly("peak_power", &JumpResult::peak_power,
                    "max of P_def = mu x_a' x_a'' (centre-of-mass frame) over 0 < t < T [W]")
      .def_readonly("peak_power_lab", &JumpResult::peak_power_lab,
                    "max of P_def with lab-frame velocities over 0 < t < T [W]")
      .def_readonly("work", &JumpResult::work, "work of external forces on the centre of mass over [0, T] [J]")
      .def_readonly("peak_force", &JumpResult::peak_force,
                    "sup of |F_m| over 0 < t < T, the motor's force on the actuator mass, impulses left out [N]")
      .def_readonly("peak_motor_power", &JumpResult::peak_motor_power, "sup of P_m = F_m x_a' over 0 < t < T [W]")
      .def_readonly("motor_work", &JumpResult::motor_work, "the motor's work over (0, T), impulses included [J]")
      .def_readonly("positive_work", &JumpResult::positive_work,
                    "the motor's positive work (no regeneration), impulses included [J]")
      .def_readonly("efficiency", &JumpResult::efficiency, "m g h_max / positive_work (0 without lift-off) [-]")
      .def_readonly("n_impulses", &JumpResult::n_impulses, "number of jumps of x_a' (start, stop, breakpoints)")
      .def_readonly("z_max", &JumpResult::z_max,
                    "deepest point of the substrate below the original surface (0 on rigid ground) [m]")
      .def_readonly("substrate_work", &JumpResult::substrate_work,
                    "work of the robot's spring on the substrate while the actuator runs [J]")
      .def_readonly("platform_peak", &JumpResult::platform_peak,
                    "a compliant platform's largest displacement from its rest under the robot [m]; NaN otherwise")
      .def_readonly("substrate", &CaseResult::substrate, "the Substrate the case ran on")
      .def_readonly("t_end", &JumpResult::t_end, "time the case ended [s]")
      .def_property_readonly("status", [](const CaseResult& r) { return to_string(r.status); })
      .def_readonly("message", &JumpResult::message, "why the case failed, when it did")
      .def_readonly("flights", &JumpResult::flights)
      .def_readonly("events", &JumpResult::events)
      .def_property_readonly("stats", [](const CaseResult& r) { return stats_dict(r.stats); })
      .def_property_readonly("method", [](const CaseResult& r) { return to_string(r.method); },
                             "the method that ran: 'cvode' or 'exact' (method='auto' resolved)")
      .def_property_readonly(
          "trajectory",
          [](py::object self) -> py::object {
            const auto& r = self.cast<const CaseResult&>();
            if (r.samples.size() == 0) return py::none();
            // reference_internal semantics: the trajectory keeps its result alive.
            return py::cast(&r.samples, py::return_value_policy::reference_internal, self);
          },
          "the sampled Trajectory, or None unless simulate(..., trajectory=True)")
      .def("to_dict",
           [](const CaseResult& r) {
             py::dict d;
             d["h_max"] = r.h_max;
             d["n_flights"] = r.n_flights;
             d["mode"] = to_string(r.mode);
             d["t_first_liftoff"] = r.t_first_liftoff;
             d["t_liftoff"] = r.t_liftoff;
             d["v_takeoff"] = r.v_takeoff;
             d["flight_time"] = r.flight_time;
             d["h_tof"] = r.h_tof;
             d["peak_power"] = r.peak_power;
             d["peak_power_lab"] = r.peak_power_lab;
             d["work"] = r.work;
             d["peak_force"] = r.peak_force;
             d["peak_motor_power"] = r.peak_motor_power;
             d["motor_work"] = r.motor_work;
             d["positive_work"] = r.positive_work;
             d["efficiency"] = r.efficiency;
             d["n_impulses"] = r.n_impulses;
             d["z_max"] = r.z_max;
             d["substrate_work"] = r.substrate_work;
             d["platform_peak"] = r.platform_peak;
             d["substrate"] = r.substrate.substrate.name();
             d["t_end"] = r.t_end;
             d["status"] = to_string(r.status);
             d["message"] = r.message;
             py::list flights;
             for (const auto& f : r.flights) flights.append(flight_dict(f));
             d["flights"] = flights;
             d["stats"] = stats_dict(r.stats);
             d["method"] = to_string(r.method);
             return d;
           },
           "The scalar results, flights and stats as a plain dict (JSON-ready apart from NaN).")
      .def("__repr__", [](const CaseResult& r) {
        char buffer[200];
        std::snprintf(buffer, sizeof buffer, "Result(h_max=%.6g m, mode='%s', n_flights=%d, status='%s')", r.h_max,
                      to_string(r.mode), r.n_flights, to_string(r.status));
        return std::string(buffer);
      });

  m.def(
      "simulate",
      [](std::optional<double> frequency, std::optional<double> phase, double amplitude, double cycles,
         std::optional<RobotParams> robot, const std::string& method, std::optional<double> rtol,
         std::optional<double> atol, bool trajectory, std::optional<double> sample_interval,
         std::optional<double> time_after_stop, const Waveform* waveform, std::optional<SubstrateSpec> substrate) {
        // 1. Convert everything while holding the GIL.
        if (waveform && (frequency || phase))
          throw py::type_error("simulate(): give either frequency and phase (a sine) or waveform, not both");
        if (!waveform && !(frequency && phase))
          throw py::type_error("simulate(): give frequency and phase (a sine), or waveform");
        SolverOptions options = solver_options(method, rtol, atol);
        options.trajectory = trajectory;
        if (sample_interval) options.sample_interval = *sample_interval;
        if (time_after_stop) options.time_after_stop = *time_after_stop;
        Actuation act;
        if (!waveform) {
          act.frequency = *frequency;
          act.phase = *phase;
          act.amplitude = amplitude;
          act.cycles = cycles;
        }
        const std::optional<Waveform> wave = waveform ? std::optional<Waveform>(*waveform) : std::nullopt;
        RobotParams r = robot.value_or(RobotParams{});
        if (substrate) r = with_substrate(r, *substrate);
        // 2. Run the core without the GIL; 3. build Python objects after.
        JumpResult result;
        {
          py::gil_scoped_release release;
          result = wave ? simulate(r, *wave, options) : simulate(r, act, options);
        }
        return case_result(std::move(result), r.substrate);
      },
      py::arg("frequency") = py::none(), py::arg("phase") = py::none(), py::arg("amplitude") = 0.004,
      py::arg("cycles") = 1.0, py::arg("robot") = py::none(), py::arg("method") = "auto",
      py::arg("rtol") = py::none(), py::arg("atol") = py::none(), py::arg("trajectory") = false,
      py::arg("sample_interval") = py::none(), py::arg("time_after_stop") = py::none(), py::kw_only(),
      py::arg("waveform") = py::none(), py::arg("substrate") = py::none(),
      "Simulates one case, driven by the sine of frequency [Hz], phase [rad], amplitude [m] and cycles N, "
      "or by any `waveform` (a Waveform), on the robot's substrate or `substrate`; returns a Result.");
}

}  // namespace liftoff::python
