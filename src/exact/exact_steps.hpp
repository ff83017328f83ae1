#pragma once
// Safe steps for the exact solver's root isolation: how far a tracked function provably keeps
// its sign, and the final step across a root.

#include <cmath>

#include "exact/exact_math.hpp"

// Root isolation, in brief. The tracked function f (-x on a running ground segment; the air
// has closed-form critical points instead, exact_solver.cpp) is known at a point to order 5
// from the closed forms (Eq. 1 differentiated), with a bound on its sixth derivative over the
// coming horizon (the segment's modal bound, or Gronwall's for the horizon). So f lies between
// L = p - R s^6 and U = p + R s^6, p its Taylor polynomial, and f keeps its sign wherever L
// does. How far L stays positive is decided on the polynomial alone (Bernstein coefficients,
// Descartes' rule of signs), which costs no evaluation of f: a step ends there. Such steps land
// within the width of [L, U] of a transversal root, and the next one brackets it between the
// roots of L and U to round-off; once that bracket is narrower than kNewtonTol, the step goes
// just past the root of U, where f has changed sign, and that is the event. No crossing can
// hide inside a step.
//
// Grazing rule. A crossing is reported when f is found strictly on the other side of 0 (x > 0
// on the ground; x < 0 in the air) at an evaluated point, as in the CVODE path: a tangency that
// touches 0.0 and turns back is not a crossing, while a step that lands exactly on 0.0 with f
// heading across is followed by one of a few ulps (taylor_step). Steps never go below
// kStepFloor = 1e-14 s, so an excursion across 0 that lasts less than that (at most
// |x''| kStepFloor^2 / 8 ~ 1e-26 m deep) may be missed. Everything else is resolved, to the
// round-off of the closed forms themselves (about 1e-19 m in x).

namespace liftoff::detail::exact {

constexpr double kStepFloor = 1e-14;  // [s] smallest step, so that a tangency cannot stall the stepping
constexpr double kNewtonTol = 1e-17;  // [s] width of the root's bracket below which the step crosses it

// A proposed step for one tracked function: how far, and whether it is the final step across
// the root.
struct Step {
  double h = kInf;
  bool newton = false;
};

// Taylor models. A tracked function f is known at a point to order 5 (its Taylor coefficients
// c[0..5], c[0] = f >= 0 on the safe side) with |f^(6)| <= 720 R over the coming horizon H, so
// that L(s) = p(s) - R s^6 <= f(s) <= U(s) = p(s) + R s^6 there, p the Taylor polynomial.
constexpr int kTaylor = 6;
constexpr double kInvFactorial[8] = {1.0, 1.0, 1.0 / 2, 1.0 / 6, 1.0 / 24, 1.0 / 120, 1.0 / 720, 1.0 / 5040};

// How far the polynomial q = a[0] + ... + a[n] s^n (a[0] > 0) provably stays positive on
// [0, H], found without evaluating f: q's Bernstein coefficients on an interval bound the
// number of its roots there (Descartes' rule of signs in the Bernstein basis). None: q > 0 on
// all of it. Exactly one sign change: exactly one root, polished by Halley's method kept inside
// its bracket. More: halve the interval (de Casteljau) and look left first.
template <int n>
struct PositiveExtent {
  const double* a;  // q in the power basis, for the polishing

  // t^k by squaring: a chain of about log2(k) products.
  template <int k>
  static double ipow(double t) {
    if constexpr (k == 0) {
      return 1.0;
    } else if constexpr (k % 2 == 1) {
      return t * ipow<k - 1>(t);
    } else {
      const double h = ipow<k / 2>(t);
      return h * h;
    }
  }

  // c[0] + c[1] s + ... + c[7] s^7 by Estrin's scheme: three dependent products deep, not seven.
  static double estrin7(const double c[8], double s, double s2, double s4) {
    return (c[0] + c[1] * s) + s2 * (c[2] + c[3] * s) + s4 * ((c[4] + c[5] * s) + s2 * (c[6] + c[7] * s));
  }

  // q, q' and q''/2 from their coefficients (polish's c0, c1, c2), Estrin for all three.
  static void eval(const double c0[8], const double c1[8], const double c2[8], double s, double& q, double& dq,
                   double& hq) {
    const double s2 = s * s, s4 = s2 * s2;
    q = estrin7(c0, s, s2, s4);
    dq = estrin7(c1, s, s2, s4);
    hq = estrin7(c2, s, s2, s4);
  }

  // The root in (lo, hi) of q, given q(lo) > 0 >= q(hi) and that it is the only one, from the
  // guess t: a point below it where q > 0. It need not be closer than a tenth of the distance by
  // which f's root may lie beyond it (2 R s^6 / |L'|, L = q s^j, the remainder's width), nor
  // closer than a relative 1e-10: a step that ends there leaves a distance to the root so short
  // that the next Taylor model brackets it to round-off. Halley's method, bisection whenever it
  // leaves the bracket.
  double polish(double lo, double hi, double t) const {
    static_assert(n <= 7, "estrin7 evaluates up to degree 7");
    const double width = -2.0 * a[n];  // q's share of U - L is width s^n
    double c0[8] = {}, c1[8] = {}, c2[8] = {};  // q, q' and q''/2, padded to degree 7
    for (int i = 0; i <= n; ++i) c0[i] = a[i];
    for (int i = 0; i < n; ++i) c1[i] = (i + 1) * a[i + 1];
    for (int i = 0; i + 1 < n; ++i) c2[i] = 0.5 * (i + 2) * (i + 1) * a[i + 2];
    const double lo0 = lo;
    for (int it = 0; it < 100; ++it) {
      double q, dq, hq;
      eval(c0, c1, c2, t, q, dq, hq);
      (q > 0.0 ? lo : hi) = t;
      double tn = ipow<n>(t);
      // tol = max(1e-10 t, a tenth of the width), kept multiplied by |q'| to save a division.
      const double adq = std::fabs(dq), tol_dq = fmax_(1e-10 * t * adq, 0.1 * width * tn);
      if (lo > lo0 && (hi - lo) * adq <= tol_dq) break;
      // Halley's step q / (q' (1 - q q'' / (2 q'^2))), one division; Newton's when the
      // correction is large. Cubic convergence at Newton's latency: the chains run side by side.
      const double d2 = dq * dq, D = d2 - q * hq;
      const double step = D > 0.5 * d2 && D < 2.0 * d2 ? q * dq / D : q / dq;
      tn = t - step;
      if (std::fabs(step) * adq <= tol_dq) {
        // Converged, perhaps from above (Newton stays on the convex side): look just below.
        const double x = t - 4.0 * std::fabs(step) - 4e-16 * t;
        if (x > lo && x < hi) {
          double qx, dx, hx;
          eval(c0, c1, c2, x, qx, dx, hx);
          if (qx > 0.0) {
            lo = x;
            break;
          }
          hi = x;
        } else if (lo > lo0) {
          break;
        }
      }
      if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);  // outside the bracket: bisection
      t = tn;
    }
    return lo;
  }

  // The extent from lo given q's Bernstein coefficients b on [lo, hi] (b[0] = q(lo) > 0).
  double operator()(const double* b, double lo, double hi, int depth) const {
    if (!(b[0] > 0.0)) return lo;
    // Sign changes with a zero counted as negative: never fewer than Descartes' count (which
    // skips zeros), so "none" and "one" stay proofs; counted without branches.
    int changes = 0;
    bool nan = false;
    for (int k = 1; k <= n; ++k) {
      changes += (b[k] > 0.0) != (b[k - 1] > 0.0);
      nan |= b[k] != b[k];
    }
    if (nan) return lo;  // nothing is proven
    if (changes == 0) return hi;
    if (changes == 1) {  // b[n] <= 0 here
      // Start where the control polygon crosses zero: close to the root for a smooth q.
      int k = 1;
      while (k < n && b[k] > 0.0) ++k;
      const double u = ((k - 1) + b[k - 1] / (b[k - 1] - b[k])) / n;
      return polish(lo, hi, lo + u * (hi - lo));
    }
    if (depth >= 52) return lo;
    double left[n + 1], right[n + 1], w[n + 1];
    for (int k = 0; k <= n; ++k) w[k] = b[k];
    for (int r = 0; r <= n; ++r) {
      left[r] = w[0];
      right[n - r] = w[n - r];
      for (int k = 0; k < n - r; ++k) w[k] = 0.5 * (w[k] + w[k + 1]);
    }
    const double mid = 0.5 * (lo + hi);
    const double x = (*this)(left, lo, mid, depth + 1);
    if (x < mid) return x;
    return (*this)(right, mid, hi, depth + 1);
  }
};

// The weights C(k, i) / C(n, i) that turn power coefficients on [0, 1] into Bernstein ones.
template <int n>
struct BernsteinWeights {
  double w[n + 1][n + 1] = {};
  constexpr BernsteinWeights() {
    double binom[n + 1][n + 1] = {};
    for (int k = 0; k <= n; ++k) {
      binom[k][0] = 1.0;
      for (int i = 1; i <= k; ++i) binom[k][i] = binom[k - 1][i - 1] + (i < k ? binom[k - 1][i] : 0.0);
    }
    for (int k = 0; k <= n; ++k)
      for (int i = 0; i <= k; ++i) w[k][i] = binom[k][i] / binom[n][i];
  }
};

template <int n>
double positive_extent(const double* a, double H) {
  static constexpr BernsteinWeights<n> W{};
  // Bernstein coefficients on [0, H]: b_k = sum_{i <= k} C(k, i) / C(n, i) a_i H^i.
  double al[n + 1], b[n + 1], hp = 1.0;
#pragma GCC unroll 8
  for (int i = 0; i <= n; ++i) {
    al[i] = a[i] * hp;
    hp *= H;
  }
  // Fully unrolled: the weights are then constants folded into the products.
#pragma GCC unroll 8
  for (int k = 0; k <= n; ++k) {
    b[k] = 0.0;
#pragma GCC unroll 8
    for (int i = 0; i <= k; ++i) b[k] += W.w[k][i] * al[i];
  }
  return PositiveExtent<n>{a}(b, 0.0, H, 0);
}

// positive_extent of L / s^j (L = c[0] + ... + c[kTaylor-1] s^(kTaylor-1) - R s^kTaylor), whose
// first j coefficients are 0.
template <int j>
double deflated_extent(const double c[kTaylor], double R, double H) {
  constexpr int n = kTaylor - j;
  double a[n + 1];
  for (int i = 0; i < n; ++i) a[i] = c[i + j];
  a[n] = -R;
  return positive_extent<n>(a, H);
}

// The step for a root close ahead, found without root isolation: when f is provably decreasing
// on [0, S], S twice p's linear root c[0] / -c[1], f has one root there at most, within err =
// (|p(s)| + R s^6) / min |f'| of the root s of p (Newton's method). Gives the final step just past
// it once err <= kNewtonTol, else false (nothing proven beyond what taylor_step finds itself).
inline bool near_crossing(double t, const double c[kTaylor], double R, double H, Step& out) {
  if (!(c[1] < 0.0)) return false;
  const double s0 = c[0] / -c[1], S = 2.0 * s0;
  if (!(S < H)) return false;
  // max f' on [0, S] <= c1 + 2 |c2| S + ... + 5 |c5| S^4 + 6 R S^5.
  double m1 = 6.0 * R;
  for (int k = kTaylor - 1; k >= 2; --k) m1 = m1 * S + k * std::fabs(c[k]);
  m1 = c[1] + m1 * S;
  // The remainder alone must fit the tolerance: otherwise (a root still far) skip Newton.
  const double s03 = s0 * s0 * s0;
  if (!(m1 < 0.0) || !(R * s03 * s03 <= kNewtonTol * -m1)) return false;
  double s = s0, q = 0.0;
  for (int it = 0; it < 2; ++it) {
    double dq = 0.0;
    q = c[kTaylor - 1];
    for (int k = kTaylor - 2; k >= 0; --k) {
      dq = dq * s + q;
      q = q * s + c[k];
    }
    s -= q / dq;
  }
  double q_s = c[kTaylor - 1], s6 = s * s * s;
  for (int k = kTaylor - 2; k >= 0; --k) q_s = q_s * s + c[k];
  s6 *= s6;
  const double err = (std::fabs(q_s) + R * s6) / -m1;
  if (!(s > 0.0) || !(err <= kNewtonTol) || !(s + 2.0 * err < S)) return false;
  out = {s + 2.0 * err + 4.5e-16 * fmax_(1.0, t + s), true};
  return true;
}

// Step for a function with Taylor coefficients c[0..5] and remainder bound R over [0, H]: the
// extent over which L > 0 (so f > 0), or, once the root of f is bracketed to within kNewtonTol
// between the roots of L and U, a step just past the root of U, where f < 0. A restart exactly at
// a root (c[0] = 0, and c[1] = 0 too after a landing at rest) deflates the zero coefficients:
// f = s^j (c_j + ...) keeps its sign while the bracket does. Nothing is proven (h = 0) when the
// first non-zero coefficient is not positive, or for non-finite input.
// Inlined into the stepping loop: a call would take the coefficients, just written, back
// through memory in wider loads than they were stored with (a store-forwarding stall per step).
[[gnu::always_inline]] inline Step taylor_step(double t, const double c[kTaylor], double R, double H) {
  int j = 0;
  while (j < 2 && c[j] == 0.0) ++j;
  if (!(c[j] > 0.0) || !(R >= 0.0)) {
    // Exactly at the root and leaving the safe side (a step landed on f = 0.0): cross at once.
    if (j > 0 && c[j] < 0.0 && R >= 0.0) return {4.5e-16 * fmax_(1.0, t), true};
    return {0.0, false};
  }
  Step near;
  if (j == 0 && near_crossing(t, c, R, H, near)) return near;
  const double s = j == 0 ? deflated_extent<0>(c, R, H) : j == 1 ? deflated_extent<1>(c, R, H) : deflated_extent<2>(c, R, H);
  if (!(s > 0.0) || s >= H) return {s, false};
  // Certification at the end of the extent: U(s) and its slope there.
  double sn1 = 1.0;  // s^(kTaylor - 1)
  for (int i = 1; i < kTaylor; ++i) sn1 *= s;
  double L = -R, dL = 0.0;
  for (int i = kTaylor - 1; i >= 0; --i) {
    dL = dL * s + L;
    L = L * s + c[i];
  }
  const double U = fmax_(L, 0.0) + 2.0 * R * sn1 * s, dU = dL + 2.0 * kTaylor * R * sn1;
  if (dU < 0.0) {
    const double err = U / -dU;  // the root of f lies in [s, s + err] to first order
    if (err <= kNewtonTol) return {s + 2.0 * err + 4.5e-16 * fmax_(1.0, t + s), true};
  }
  return {s, false};
}

}  // namespace liftoff::detail::exact
