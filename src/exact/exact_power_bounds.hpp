#pragma once
// Upper bounds of P_def between two nodes of a power search, from P_def's Taylor jets at the
// nodes and a bound on its fifth derivative: shared by the sine's search (exact_power.cpp) and
// the other families' (exact_wave_case.hpp).

#include <cmath>

#include "exact/exact_case.hpp"

namespace liftoff::detail::exact {

// max over 0 <= s <= S of c0 + c1 s + c2 s^2 + c3 s^3: the ends and the critical points.
inline double cubic_max(double c0, double c1, double c2, double c3, double S) {
  const auto val = [&](double s) { return c0 + s * (c1 + s * (c2 + s * c3)); };
  double m = fmax_(c0, val(S));
  const double a = 3.0 * c3, b = 2.0 * c2, c = c1;  // derivative a s^2 + b s + c
  if (a != 0.0) {
    const double disc = b * b - 4.0 * a * c;
    if (disc >= 0.0) {
      const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
      const double r1 = q / a, r2 = q != 0.0 ? c / q : 0.0;
      if (r1 > 0.0 && r1 < S) m = fmax_(m, val(r1));
      if (r2 > 0.0 && r2 < S) m = fmax_(m, val(r2));
    }
  } else if (b != 0.0) {
    const double r = -c / b;
    if (r > 0.0 && r < S) m = fmax_(m, val(r));
  }
  return m;
}

// An upper bound of P_def over [0, S] from one end, given its derivatives there in the direction
// of travel (P1 and P3 with the sign of that direction) and rem = B S^2 / 5!, B >= |P_def^(5)|:
// the Taylor polynomial plus B s^5 / 5!, its terms above the cubic (quadratic) folded down with
// s <= S.
inline double side_upper(double P0, double P1, double P2, double P3, double P4, double rem, double S, double best) {
  const double c4 = fmax_(P4 * (1.0 / 24), 0.0) * S + rem;  // what s^4, s^5 add to c3
  const double c3 = P3 * (1.0 / 6) + c4;
  // The quadratic fold alone first: cheap, and often enough.
  const double c2 = 0.5 * P2 + fmax_(c3, 0.0) * S;
  double q = fmax_(P0, P0 + S * (P1 + S * c2));
  // An interior maximum at -P1 / (2 c2) in (0, S), tested without dividing.
  if (c2 < 0.0 && P1 > 0.0 && P1 < -2.0 * c2 * S) q = P0 - 0.25 * P1 * P1 / c2;
  if (q <= best) return q;
  return fmin_(q, cubic_max(P0, P1, 0.5 * P2, c3, S));
}

// An upper bound of P_def on [a, b] (the left half from a, the right half from b, looking left:
// P' and P''' change sign), or of its left half alone when that is already above best.
inline double power_upper(const PowerEnd& a, const PowerEnd& b, double B, double best) {
  const double S = 0.5 * (b.t - a.t), rem = B * (1.0 / 120) * S * S;
  const double left = side_upper(a.P[0], a.P[1], a.P[2], a.P[3], a.P[4], rem, S, best);
  if (left > best) return left;  // enough to go on: the right half need not be bounded
  return fmax_(left, side_upper(b.P[0], -b.P[1], b.P[2], -b.P[3], b.P[4], rem, S, best));
}

// Whether P_def'' < 0 on [a, b], from the expansions of P_def'' at both ends over each half.
inline bool concave(const PowerEnd& a, const PowerEnd& b, double B) {
  const double S = 0.5 * (b.t - a.t);
  const auto side = [&](double P2, double P3, double P4) {
    return P2 + S * (fmax_(P3, 0.0) + S * (0.5 * fmax_(P4, 0.0) + S * B / 6.0));
  };
  return side(a.P[2], a.P[3], a.P[4]) < 0.0 && side(b.P[2], -b.P[3], b.P[4]) < 0.0;
}

}  // namespace liftoff::detail::exact
