#pragma once
// Exceptions thrown by liftoff's public API.

#include <stdexcept>
#include <string>

namespace liftoff {

/// A parameter was invalid; the message names the parameter and its value.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A SUNDIALS setup call failed; the message names the call and its flag.
class SolverError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace liftoff
