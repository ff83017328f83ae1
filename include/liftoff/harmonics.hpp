#pragma once
// The harmonics waveform family: a base frequency and up to 32 harmonics (MODEL.md, "Waveforms").

#include <limits>
#include <vector>

#include "liftoff/derivatives.hpp"

namespace liftoff {

/// x_a(t) = offset + sum_k A_k sin(2 pi k f t + phi_k), k = 1..K, for 0 <= t <= T = N / f.
struct Harmonics {
  static constexpr const char* family = "harmonics";   ///< the family's name in files and messages
  static constexpr std::size_t max_terms = 32;          ///< the most terms K

  double frequency = std::numeric_limits<double>::quiet_NaN();  ///< base f [Hz], > 0; must be set
  double cycles = 1.0;                                          ///< N [-], > 0 (of the base frequency)
  std::vector<double> amplitudes;                               ///< A_k [m], K = 1..32 of them
  std::vector<double> phases;                                   ///< phi_k [rad], as many as amplitudes
  double offset = 0.0;                                          ///< constant offset [m]

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
  /// T = N / f [s].
  double duration() const { return cycles / frequency; }
  /// x_a and its first three derivatives at t in [0, T] (`piece` is ignored: no breakpoints).
  Derivatives at(double t, int piece = 0) const;
  /// The period of the whole waveform, 1 / f [s] (every term repeats over it).
  double period() const { return 1.0 / frequency; }
  /// The shortest period among the terms, 1 / (K f) [s].
  double time_scale() const;
  /// The longest time the flight's guards (x and v) may go unchecked: 1/16 of the period of the
  /// velocity-weighted frequency f sum |A_k| k^2 / sum |A_k| k, as the sine's 1/16 of its period [s].
  double guard_interval(int piece = 0) const;
};

}  // namespace liftoff
