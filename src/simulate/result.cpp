#include "liftoff/result.hpp"

namespace liftoff {

void Trajectory::clear() {
  for (auto* column : {&t, &x, &v, &x_a, &xa_dot, &xA_dot, &p_def, &p_def_lab, &p_ext, &f_motor, &p_motor, &substrate_x, &substrate_v}) column->clear();
  on_ground.clear();
}

void JumpResult::clear() {
  // Field by field: assigning a fresh JumpResult would build and move thirteen containers, about
  // 1% of an exact case. The containers keep their capacity; test_core_paper checks that every
  // field is back to its default.
  static const JumpResult defaults_of_scalars{};  // the in-class initialisers, in one place
  h_max = defaults_of_scalars.h_max;
  n_flights = defaults_of_scalars.n_flights;
  mode = defaults_of_scalars.mode;
  t_first_liftoff = defaults_of_scalars.t_first_liftoff;
  t_liftoff = defaults_of_scalars.t_liftoff;
  v_takeoff = defaults_of_scalars.v_takeoff;
  flight_time = defaults_of_scalars.flight_time;
  h_tof = defaults_of_scalars.h_tof;
  peak_power = defaults_of_scalars.peak_power;
  peak_power_lab = defaults_of_scalars.peak_power_lab;
  work = defaults_of_scalars.work;
  peak_force = defaults_of_scalars.peak_force;
  peak_motor_power = defaults_of_scalars.peak_motor_power;
  motor_work = defaults_of_scalars.motor_work;
  positive_work = defaults_of_scalars.positive_work;
  efficiency = defaults_of_scalars.efficiency;
  n_impulses = defaults_of_scalars.n_impulses;
  z_max = defaults_of_scalars.z_max;
  substrate_work = defaults_of_scalars.substrate_work;
  platform_peak = defaults_of_scalars.platform_peak;
  t_end = defaults_of_scalars.t_end;
  status = defaults_of_scalars.status;
  stats = defaults_of_scalars.stats;
  method = defaults_of_scalars.method;
  message.clear();
  flights.clear();
  events.clear();
  trajectory.clear();
}

const char* to_string(Method method) {
  switch (method) {
    case Method::cvode: return "cvode";
    case Method::exact: return "exact";
    case Method::automatic: return "auto";
  }
  return "unknown";
}

const char* to_string(Mode mode) {
  switch (mode) {
    case Mode::none: return "none";
    case Mode::single: return "single";
    case Mode::stutter: return "stutter";
    case Mode::multi: return "multi";
  }
  return "unknown";
}

const char* to_string(Status status) {
  switch (status) {
    case Status::ok: return "ok";
    case Status::time_limit: return "time_limit";
    case Status::step_limit: return "step_limit";
    case Status::event_limit: return "event_limit";
    case Status::solver_failure: return "solver_failure";
  }
  return "unknown";
}

const char* to_string(EventKind kind) {
  switch (kind) {
    case EventKind::start: return "start";
    case EventKind::liftoff: return "liftoff";
    case EventKind::apex: return "apex";
    case EventKind::touchdown: return "touchdown";
    case EventKind::actuator_stop: return "actuator_stop";
    case EventKind::energy_exhausted: return "energy_exhausted";
    case EventKind::time_limit: return "time_limit";
    case EventKind::impulse: return "impulse";
  }
  return "unknown";
}

Mode mode_from_flight_index(int highest) {
  if (highest <= 0) return Mode::none;
  if (highest == 1) return Mode::single;
  if (highest == 2) return Mode::stutter;
  return Mode::multi;
}

}  // namespace liftoff
