#pragma once
// The actuator's commanded motion and its first three derivatives at one time.

namespace liftoff {

/// x_a, x_a', x_a'' and x_a''' at one time [m, m/s, m/s^2, m/s^3].
struct Derivatives {
  double x = 0.0;  ///< position x_a [m]
  double v = 0.0;  ///< velocity x_a' [m/s]
  double a = 0.0;  ///< acceleration x_a'' [m/s^2]
  double j = 0.0;  ///< jerk x_a''' [m/s^3]
};

}  // namespace liftoff
