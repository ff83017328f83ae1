#include "liftoff/substrate.hpp"

#include <cmath>

#include "liftoff/error.hpp"
#include "model/check.hpp"

namespace liftoff {

void CompliantPlatform::validate() const {
  using namespace detail;
  require_positive("substrate.m_s", m_s);
  require_positive("substrate.k_s", k_s);
  if (zeta_s.has_value() == c_s.has_value())
    throw InvalidArgument(zeta_s ? "substrate: zeta_s and c_s are both given: give exactly one platform damping parameter"
                                 : "substrate: neither zeta_s nor c_s is given: give exactly one platform damping parameter");
  if (zeta_s) require_nonnegative("substrate.zeta_s", *zeta_s);
  if (c_s) require_nonnegative("substrate.c_s", *c_s);
  // Derived values can overflow even when every field is finite (k_s = m_s = 1e300).
  require_finite("substrate.c_s (derived from zeta_s)", damping());
  require_positive("substrate.omega (derived from k_s and m_s)", omega());
}

double CompliantPlatform::damping() const { return c_s ? *c_s : 2.0 * zeta_s.value_or(0.0) * std::sqrt(k_s * m_s); }

double CompliantPlatform::omega() const { return std::sqrt(k_s / m_s); }

void GranularBed::validate() const {
  using namespace detail;
  require_positive("substrate.k_g", k_g);
  require_positive("substrate.b_g", b_g);
  require_nonnegative("substrate.m_f", m_f);
  require_nonnegative("substrate.alpha", alpha);
  require_nonnegative("substrate.m_add_max", m_add_max);
}

const char* Substrate::name() const {
  return std::visit([](const auto& kind) { return kind.name; }, kind_);
}

void Substrate::validate() const {
  std::visit([](const auto& kind) { kind.validate(); }, kind_);
}

}  // namespace liftoff
