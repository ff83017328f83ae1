#include "model/check.hpp"

#include <cstdio>

#include "liftoff/error.hpp"

namespace liftoff::detail {

void fail_parameter(const char* name, double value, const char* requirement) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  throw InvalidArgument(std::string(name) + " = " + buffer + ": " + requirement);
}

}  // namespace liftoff::detail
