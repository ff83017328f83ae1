#pragma once
// The actuator's commanded motion x_a(t) and its start/stop velocity jumps (MODEL.md, "Actuation").

#include <limits>

#include "liftoff/derivatives.hpp"

namespace liftoff {

/// One burst of sinusoidal actuation x_a(t) = A sin(2 pi f t + phi) for 0 <= t <= T = N / f: the
/// paper's drive, and the waveform family "sine".
struct Actuation {
  static constexpr const char* family = "sine";  ///< the family's name in files and messages

  double amplitude = 0.004;                                   ///< A [m], >= 0
  double frequency = std::numeric_limits<double>::quiet_NaN(); ///< f [Hz], > 0; must be set
  double phase = 0.0;                                         ///< phi [rad], finite
  double cycles = 1.0;                                        ///< N [-], > 0 (real, not only integer)

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
  /// Time the actuator stops, T = N / f [s].
  double duration() const { return cycles / frequency; }
  /// Angular frequency omega = 2 pi f [rad/s].
  double omega() const;
  /// Commanded position x_a(t) [m]; held at its end values outside [0, T].
  double position(double t) const;
  /// Commanded velocity x_a'(t) [m/s] inside [0, T], 0 outside.
  double velocity(double t) const;
  /// Commanded acceleration x_a''(t) [m/s^2] inside [0, T], 0 outside (the impulses are left out).
  double acceleration(double t) const;
  /// Third derivative x_a'''(t) [m/s^3] inside [0, T], 0 outside.
  double jerk(double t) const;
  /// x_a and its first three derivatives at t in [0, T] (`piece` is ignored: no breakpoints).
  Derivatives at(double t, int piece = 0) const;
  /// The period 1 / f [s].
  double time_scale() const { return 1.0 / frequency; }
  /// The period of the waveform, 1 / f [s].
  double period() const { return 1.0 / frequency; }
  /// The longest time the flight's guards (x and v, sinusoids of frequency f) may go unchecked:
  /// 1/16 of the period [s].
  double guard_interval(int = 0) const { return 1.0 / (16.0 * frequency); }
};

}  // namespace liftoff
