#pragma once
// The piecewise-polynomial waveform family, in scipy.interpolate.PPoly's layout (MODEL.md, "Waveforms").

#include <limits>
#include <vector>

#include "liftoff/derivatives.hpp"

namespace liftoff {

/// x_a(t) = sum_j c[j][i] (t - t_i)^(degree - j) on [t_i, t_{i+1}], breakpoints 0 = t_0 < ... < t_n = T.
/// x_a must be continuous; x_a' may jump at a breakpoint (an impulse on the robot).
struct PiecewisePolynomial {
  static constexpr const char* family = "ppoly";  ///< the family's name in files and messages
  static constexpr int max_degree = 5;             ///< the highest polynomial degree

  std::vector<double> breakpoints;                ///< t_0 = 0 < t_1 < ... < t_n = T [s]
  std::vector<std::vector<double>> coefficients;  ///< c[j][i], (degree + 1) rows of n values [m/s^(degree-j)]

  /// Throws InvalidArgument naming what is wrong: the layout, a value, a piece, or a jump of x_a.
  void validate() const;
  /// T = t_n [s].
  double duration() const { return breakpoints.back(); }
  /// x_a and its first three derivatives at t on piece `piece` (its polynomial, also at the
  /// piece's ends and beyond them).
  Derivatives at(double t, int piece) const;
  /// The piece holding t: the last i with t_i <= t, within [0, n - 1].
  int piece_at(double t) const;
  /// The number of pieces n.
  int pieces() const { return int(breakpoints.size()) - 1; }
  /// The shortest piece [s].
  double time_scale() const;
  /// A piecewise polynomial does not repeat: infinite [s].
  double period() const { return std::numeric_limits<double>::infinity(); }
  /// The longest time the flight's guards (x and v) may go unchecked on piece `piece`: a quarter
  /// of the piece, or T / 16 if that is longer (a fine spline is checked once a piece) [s].
  double guard_interval(int piece) const;
};

}  // namespace liftoff
