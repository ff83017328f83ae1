#pragma once
// The robot: masses, spring, damper, gravity and restitution (MODEL.md, "State and parameters").

#include <optional>

#include "liftoff/substrate.hpp"

namespace liftoff {

/// Physical parameters of the mass-spring robot, in SI units; defaults are the paper's robot.
struct RobotParams {
  double m_a = 1.003;                ///< actuator + air-bearing mass [kg]
  double m_p = 0.175;                ///< thrust-rod mass [kg]
  double k = 5800.0;                 ///< series-spring stiffness [N/m]
  std::optional<double> zeta = 0.01; ///< damping ratio [-]; exactly one of zeta and c is set
  std::optional<double> c;           ///< damping coefficient [N s/m]; exactly one of zeta and c is set
  double g = 0.276 * 9.81;           ///< effective gravity along the incline [m/s^2]
  double e = 0.8;                    ///< coefficient of restitution at touchdown [-], in [0, 1]
  Substrate substrate;               ///< what the spring stands on; rigid ground by default

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
  /// Total mass m = m_a + m_p [kg].
  double mass() const { return m_a + m_p; }
  /// Damping coefficient c [N s/m], from c or from zeta: c = 2 zeta sqrt(k m).
  double damping() const;
  /// Damping ratio zeta = c / (2 sqrt(k m)) [-].
  double damping_ratio() const;
  /// Undamped natural frequency f0 = sqrt(k/m) / (2 pi) [Hz].
  double natural_frequency() const;
  /// Static compression on the ground at rest, x = -m g / k [m].
  double rest_position() const { return -mass() * g / k; }
};

}  // namespace liftoff
