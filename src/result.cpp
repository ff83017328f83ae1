#include "liftoff/result.hpp"

namespace liftoff {

void Trajectory::clear() {
  for (auto* column : {&t, &x, &v, &x_a, &xa_dot, &xA_dot, &p_def, &p_ext}) column->clear();
  on_ground.clear();
}

void JumpResult::clear() {
  // Keep the vectors (and their capacity); reset every scalar to its default.
  std::vector<Flight> kept_flights = std::move(flights);
  std::vector<Event> kept_events = std::move(events);
  Trajectory kept_trajectory = std::move(trajectory);
  std::string kept_message = std::move(message);
  *this = JumpResult{};
  flights = std::move(kept_flights);
  events = std::move(kept_events);
  trajectory = std::move(kept_trajectory);
  message = std::move(kept_message);
  flights.clear();
  events.clear();
  trajectory.clear();
  message.clear();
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
