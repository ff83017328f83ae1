#include "liftoff/robot.hpp"

#include <cmath>

#include "model/check.hpp"
#include "liftoff/error.hpp"

namespace liftoff {

void RobotParams::validate() const {
  using namespace detail;
  require_positive("m_a", m_a);
  require_positive("m_p", m_p);
  require_positive("k", k);
  if (zeta.has_value() == c.has_value())
    throw InvalidArgument(zeta ? "zeta and c are both given: give exactly one damping parameter"
                               : "neither zeta nor c is given: give exactly one damping parameter");
  if (zeta) require_nonnegative("zeta", *zeta);
  if (c) require_nonnegative("c", *c);
  require_positive("g", g);
  require_finite("e", e);
  if (!(e >= 0.0 && e <= 1.0)) fail_parameter("e", e, "must be in [0, 1]");
  // Derived values can overflow even when every field is finite (e.g. k = 1e300, m = 1e300).
  require_finite("c (derived from zeta)", damping());
  require_positive("f0 (derived from k and m)", natural_frequency());
  substrate.validate();
}

double RobotParams::damping() const {
  return c ? *c : 2.0 * zeta.value_or(0.0) * std::sqrt(k * mass());
}

double RobotParams::damping_ratio() const {
  return zeta ? *zeta : c.value_or(0.0) / (2.0 * std::sqrt(k * mass()));
}

double RobotParams::natural_frequency() const {
  return std::sqrt(k / mass()) / (2.0 * M_PI);
}

}  // namespace liftoff
