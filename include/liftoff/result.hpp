#pragma once
// What one simulated case returns: JumpResult, its flights, events and optional trajectory.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace liftoff {

/// How a case is integrated.
enum class Method : std::uint8_t {
  cvode,      ///< SUNDIALS CVODE with root finding for the events
  exact,      ///< closed-form segments with root isolation (the reference)
  automatic,  ///< "auto" (the default): exact where the model has closed forms (every waveform family on rigid ground), else CVODE
};

/// Which flight was the highest (MODEL.md, "Results of one case").
enum class Mode : std::uint8_t {
  none,     ///< no lift-off
  single,   ///< the highest flight is the first
  stutter,  ///< the highest flight is the second
  multi,    ///< the highest flight is the third or later
};

/// Why a case ended.
enum class Status : std::uint8_t {
  ok,              ///< ended by MODEL.md's rule 1 or 2
  time_limit,      ///< reached T + time_after_stop still on the ground
  step_limit,      ///< used SolverOptions::max_steps integrator steps
  event_limit,     ///< used SolverOptions::max_events hybrid events (chattering)
  solver_failure,  ///< the integrator failed; JumpResult::message says how
};

/// Kind of a hybrid event on the trajectory.
enum class EventKind : std::uint8_t {
  start,             ///< t = 0: the actuator starts, velocity jump -(m_a/m) x_a'(0+)
  liftoff,           ///< x crosses 0 upward on the ground
  apex,              ///< a local maximum of x in the air
  touchdown,         ///< x crosses 0 downward in the air; v <- e v
  actuator_stop,     ///< t = T: the actuator stops, velocity jump +(m_a/m) x_a'(T-)
  energy_exhausted,  ///< on the ground after T with E <= 0: the case ends
  time_limit,        ///< the time limit: the case ends
  impulse,           ///< a breakpoint of the waveform where x_a' jumps: v jumps by -(m_a/m) times that
};

/// Position and velocity of the bottom of the thrust rod.
struct State {
  double x = 0.0;  ///< position [m]; < 0 on the ground, >= 0 airborne
  double v = 0.0;  ///< velocity [m/s]
};

/// One event, located exactly, with the state just before and just after its jump.
struct Event {
  EventKind kind = EventKind::start;  ///< what happened
  double t = 0.0;                     ///< when [s]
  State before;                       ///< state just before the event
  State after;                        ///< state just after the event
};

/// One flight: from a lift-off to the following touchdown.
struct Flight {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double t_liftoff = nan;    ///< lift-off time [s]
  double v_takeoff = nan;    ///< rod velocity at lift-off [m/s]
  double t_apex = nan;       ///< time of the highest point [s]
  double apex = nan;         ///< highest x in this flight [m]
  double t_touchdown = nan;  ///< touchdown time [s]; NaN if the case ended in the air
};

/// Sampled trajectory; every event adds two rows (before and after) at its exact time.
struct Trajectory {
  std::vector<double> t;        ///< time [s]
  std::vector<double> x;        ///< rod position [m]
  std::vector<double> v;        ///< rod velocity [m/s]
  std::vector<double> x_a;      ///< actuator position relative to the rod, x_a [m]
  std::vector<double> xa_dot;   ///< x_a' [m/s]
  std::vector<double> xA_dot;   ///< absolute actuator velocity x_A' = v + x_a' [m/s]
  std::vector<double> p_def;    ///< deformation power P_def = mu x_a' x_a'' (centre-of-mass frame) [W]
  std::vector<double> p_def_lab;  ///< P_def with lab-frame velocities, m_p x'' x' + m_a x_A'' x_A' [W]
  std::vector<double> p_ext;    ///< power of the external forces F_ext v_cm [W]
  std::vector<double> f_motor;  ///< motor force on the actuator mass F_m = m_a (x'' + x_a'' + g) [N]
  std::vector<double> p_motor;  ///< motor power P_m = F_m x_a' [W]
  std::vector<std::uint8_t> on_ground;  ///< 1 on the ground, 0 airborne
  std::vector<double> substrate_x;  ///< the substrate's state: platform y_s (compliant) or foot depth z (granular) [m]; empty on rigid ground
  std::vector<double> substrate_v;  ///< its rate: y_s' or z' [m/s]; empty on rigid ground

  /// Number of rows.
  std::size_t size() const { return t.size(); }
  /// Removes all rows, keeping the capacity.
  void clear();
};

/// Integrator work counters, summed over all segments of a case.
struct SolverStats {
  long steps = 0;      ///< integrator steps (closed-form evaluations for the exact method)
  long rhs_evals = 0;  ///< right-hand-side evaluations
  long root_evals = 0; ///< root-function evaluations
  long restarts = 0;   ///< integrator (re)initialisations
  long motor_evals = 0; ///< the motor meter's evaluations of F_m and P_m (quadrature nodes and polishing)
};

/// Everything one case produces (MODEL.md, "Results of one case").
struct JumpResult {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double h_max = 0.0;            ///< highest x reached [m]; 0 if no lift-off
  int n_flights = 0;             ///< number of lift-offs before the case ended
  Mode mode = Mode::none;        ///< which flight was the highest
  double t_first_liftoff = nan;  ///< time of the first lift-off [s]
  double t_liftoff = nan;        ///< lift-off time of the highest flight [s]
  double v_takeoff = nan;        ///< rod velocity at that lift-off [m/s]
  double flight_time = nan;      ///< air time of the highest flight [s]
  double h_tof = nan;            ///< g flight_time^2 / 8, the height from time of flight [m]
  double peak_power = 0.0;       ///< max of P_def = mu x_a' x_a'' (centre-of-mass frame) over 0 < t < T, impulses left out, 0 if never positive [W]
  double peak_power_lab = 0.0;   ///< the same for P_def with lab-frame velocities, x_p = x, x_A = x + x_a [W]
  double work = 0.0;             ///< work of spring, damper and gravity on the centre of mass over [0, T] [J]
  double peak_force = 0.0;       ///< sup of |F_m| over (0, T), one-sided limits at events included, impulses left out [N]
  double peak_motor_power = 0.0; ///< sup of P_m = F_m x_a' over (0, T) [W]
  double motor_work = 0.0;       ///< integral of P_m over (0, T) plus every impulse's work mu (u+^2 - u-^2) / 2 [J]
  double positive_work = 0.0;    ///< integral of max(P_m, 0) plus every positive impulse work: what the motor supplies [J]
  double efficiency = 0.0;       ///< m g h_max / positive_work (0 without lift-off) [-]
  int n_impulses = 0;            ///< number of jumps of x_a' (start, stop, breakpoints)
  double z_max = 0.0;            ///< deepest point of the substrate below the original surface: the foot's depth (granular), the platform's -y_s (compliant), 0 on rigid ground [m]
  double substrate_work = 0.0;   ///< work of the robot's spring on the substrate while the actuator runs, impulses left out [J]
  double platform_peak = nan;    ///< compliant: the platform's largest displacement from its rest under the robot [m]; NaN otherwise
  double t_end = nan;            ///< time the case ended [s]
  Status status = Status::ok;    ///< ok, or why the case did not finish
  std::string message;           ///< solver message when status is solver_failure; else empty
  std::vector<Flight> flights;   ///< every flight in order
  std::vector<Event> events;     ///< every hybrid event in order
  Trajectory trajectory;         ///< filled only when SolverOptions::trajectory is set
  SolverStats stats;             ///< integrator work (zero for the exact method)
  Method method = Method::cvode; ///< the method that ran (cvode or exact: auto resolved)

  /// Resets every field, keeping the vectors' capacity for reuse.
  void clear();
};

/// Name of a method: "cvode", "exact", "auto".
const char* to_string(Method method);
/// Lower-case name of a mode: "none", "single", "stutter", "multi".
const char* to_string(Mode mode);
/// Lower-case name of a status: "ok", "time_limit", "step_limit", "event_limit", "solver_failure".
const char* to_string(Status status);
/// Lower-case name of an event kind.
const char* to_string(EventKind kind);
/// Mode of a case whose highest flight has 1-based index `highest` (0: no flight).
Mode mode_from_flight_index(int highest);

}  // namespace liftoff
