#pragma once
// Validation helpers: each throws InvalidArgument naming the parameter and its value.

#include <cmath>
#include <string>

namespace liftoff::detail {

/// Throws InvalidArgument("name = value: requirement").
[[noreturn]] void fail_parameter(const char* name, double value, const char* requirement);

/// Requires a finite value.
inline void require_finite(const char* name, double value) {
  if (!std::isfinite(value)) fail_parameter(name, value, "must be finite");
}
/// Requires a finite value > 0.
inline void require_positive(const char* name, double value) {
  require_finite(name, value);
  if (!(value > 0.0)) fail_parameter(name, value, "must be positive");
}
/// Requires a finite value >= 0.
inline void require_nonnegative(const char* name, double value) {
  require_finite(name, value);
  if (!(value >= 0.0)) fail_parameter(name, value, "must be non-negative");
}

}  // namespace liftoff::detail
