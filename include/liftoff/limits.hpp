#pragma once
// Actuator limits (MODEL.md, "Actuator limits"): checks and optimisation constraints, never
// clipping inside the dynamics.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "liftoff/robot.hpp"
#include "liftoff/simulate.hpp"
#include "liftoff/waveform.hpp"

namespace liftoff {

/// What an actuator can do; every limit is optional.
struct ActuatorLimits {
  std::optional<std::pair<double, double>> stroke;  ///< [x_min, x_max] for x_a [m]
  std::optional<double> max_speed;                  ///< largest |x_a'| [m/s], >= 0
  std::optional<double> max_acceleration;           ///< largest |x_a''| [m/s^2], >= 0
  std::optional<double> max_force;                  ///< largest |F_m| [N], >= 0
  std::optional<double> max_power;                  ///< largest |P_m| [W], >= 0

  /// Throws InvalidArgument naming the first bad limit and its value (lo > hi, a negative or
  /// non-finite maximum).
  void validate() const;
  /// Whether a limit needs the simulated motion (force or power), not the waveform alone.
  bool needs_simulation() const { return max_force.has_value() || max_power.has_value(); }
};

/// One quantity against its limit.
struct LimitCheck {
  std::string name;  ///< "stroke_min", "stroke_max", "speed", "acceleration", "force" or "power"
  double peak;       ///< its extreme over (0, T): min x_a, max x_a, or the sup of |x_a'|, |x_a''|, |F_m|, |P_m|
  double t_peak;     ///< when the extreme is reached [s]
  std::optional<double> limit;  ///< the limit, if one is set
  bool broken;       ///< whether the extreme is beyond the limit
  double t_first;    ///< the first time it is beyond the limit [s]; NaN if never
};

/// Every quantity checked: the waveform's four always, force and power with a simulation.
struct LimitReport {
  std::vector<LimitCheck> checks;  ///< in the order of LimitCheck::name's list
  /// True when no limit is broken.
  bool ok() const;
  /// The check of that name, or null.
  const LimitCheck* find(const std::string& name) const;
};

/// The waveform's own limits: stroke, speed and acceleration (impulses left out: their speed
/// jumps are in x_a', not in x_a'').
LimitReport check_limits(const Waveform& waveform, const ActuatorLimits& limits);
/// All limits: the waveform's, and the motor's force and power along the simulated case (each
/// impulse makes the force unbounded: a waveform with impulses breaks any force limit at its
/// first one). The first times of force and power are resolved to the trajectory's rows, T /
/// 20000 apart.
LimitReport check_limits(const RobotParams& robot, const Waveform& waveform, const ActuatorLimits& limits,
                         const SolverOptions& options = {});

}  // namespace liftoff
