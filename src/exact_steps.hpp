#pragma once
// Safe steps for the exact solver's root isolation: how far a tracked function provably keeps
// its sign, and the final Newton step across a root.

#include <cmath>

#include "exact_math.hpp"

// Root isolation, in brief. Every tracked function f (x for contact, v for apexes, dP_def/dt for
// power maxima) is advanced by steps h over which a bound b >= |f''| proves that f keeps its sign:
// |f(t+s)| >= |f| - |f'| s - b s^2 / 2 > 0 for 0 < s < h. Such steps converge quadratically onto a
// transversal root from its own side; once Newton's step from there is certain to within
// kNewtonTol, one Newton step with a small overshoot lands just past the root, and the sign change
// it produces is the event. The bounds come from the closed forms (derivatives from Eq. 1 itself
// and a Gronwall bound over the step), so no crossing can hide inside a step.
//
// Grazing rule. A crossing is reported when f is found on the other side of 0 (x >= 0 on the
// ground, x <= 0 in the air) at an evaluated point. Steps never go below kStepFloor = 1e-14 s, so
// an excursion across 0 that lasts less than that (at most b kStepFloor^2 / 8 ~ 1e-26 m deep) may
// be missed; a tangency that reaches exactly 0.0 counts as a crossing. Everything else is resolved.

namespace liftoff::detail::exact {

constexpr double kStepFloor = 1e-14;  // [s] smallest step, so that a tangency cannot stall the stepping
constexpr double kNewtonTol = 1e-17;  // [s] Newton's predicted error below which its step is taken

// Largest h over which f keeps its sign when |f''| <= b on the step: the first root of the
// worst-case parabola |f| + f' sign(f) h - b h^2 / 2, in the form without cancellation.
inline double safe_step(double F, double dF, double b) {
  // F >= 0 is the distance to the root, dF its rate of change (negative: approaching).
  const double S = std::sqrt(dF * dF + 2.0 * b * F);
  if (dF >= 0.0) return b > 0.0 ? (dF + S) / b : kInf;
  return 2.0 * F / (S - dF);
}

// First positive root of F + dF s + c2 s^2 (F > 0), infinite when there is none; no cancellation.
inline double quad_root(double F, double dF, double c2) {
  const double disc = dF * dF - 4.0 * c2 * F;
  if (c2 < 0.0) {
    const double S = std::sqrt(disc);
    return dF > 0.0 ? (dF + S) / (-2.0 * c2) : 2.0 * F / (S - dF);
  }
  if (dF < 0.0 && disc >= 0.0) return 2.0 * F / (std::sqrt(disc) - dF);
  return kInf;
}

// Largest h over which f keeps its sign when f'' at the start is known exactly (d2F) and
// |f'''| <= b3 on the step: f(s) >= g(s) = F + dF s + d2F s^2 / 2 - b3 s^3 / 6. One Newton step
// on g from s0 estimates its first root S, which need not be accurate: on [0, S],
// g(s) >= F + dF s + (d2F / 2 - b3 S / 6) s^2, and the first root of that quadratic, capped at
// S, is a proven safe step. 0 when nothing is proven (or for non-finite input).
inline double safe_step3(double F, double dF, double d2F, double b3, double s0) {
  if (!(F > 0.0) || !(b3 > 0.0)) return 0.0;
  double S = s0;
  const double g = F + S * (dF + S * (0.5 * d2F - S * (b3 / 6.0)));
  const double dg = dF + S * (d2F - 0.5 * b3 * S);
  if (dg < 0.0) {
    const double Sn = S - g / dg;
    if (Sn > 0.0) S = Sn;
  }
  if (!(S > 0.0 && S < kInf)) return 0.0;
  const double r = quad_root(F, dF, 0.5 * d2F - S * (b3 / 6.0));
  if (!(r >= 0.0)) return 0.0;
  return r < S ? r : S;
}

// A proposed step for one tracked function: how far, and whether it is the final Newton step.
struct Step {
  double h = kInf;
  bool newton = false;
};

// Step for a function whose "no event" side is F > 0 (F = sign * f): the safe step, or, once
// Newton's prediction is certain to kNewtonTol, Newton's step plus twice its error bound and an
// ulp, which lands on the far side of the root.
inline Step root_step(double t, double F, double dF, double b) {
  const double h = safe_step(fmax_(F, 0.0), dF, b);
  if (!(F > 0.0) || !(dF < 0.0)) return {h, false};
  const double n = F / -dF;  // >= h: the worst-case parabola lies below the tangent
  const double err = 0.5 * b * n * n / -dF;
  if (!(err <= kNewtonTol)) return {h, false};
  return {n + 2.0 * err + 4.5e-16 * fmax_(1.0, t + n), true};
}

// Step for a contact function at an event restart, where it starts at exactly 0 with zero slope
// (a landing with e = 0, or a lift-off at rest): curvature d2F > 0 towards the safe side and
// |F'''| <= b3 keep F >= d2F h^2 / 4 > 0 up to h = 1.5 d2F / b3, far beyond round-off.
inline Step contact_step(double t, double F, double dF, double b, double d2F, double b3) {
  if (F == 0.0 && dF == 0.0 && d2F > 0.0) return {b3 > 0.0 ? 1.5 * d2F / b3 : kInf, false};
  return root_step(t, F, dF, b);
}

}  // namespace liftoff::detail::exact
