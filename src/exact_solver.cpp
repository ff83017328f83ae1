#include "exact_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "recorder.hpp"

#ifdef LIFTOFF_EXACT_COUNT
namespace liftoff::detail {
long g_exact_evals = 0;  // closed-form evaluations, for profiling builds only
}
#define LIFTOFF_COUNT_EVAL() (++g_exact_evals)
#else
#define LIFTOFF_COUNT_EVAL() ((void)0)
#endif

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

namespace liftoff::detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kStepFloor = 1e-14;  // [s] smallest step, so that a tangency cannot stall the stepping
constexpr double kNewtonTol = 1e-17;  // [s] Newton's predicted error below which its step is taken
constexpr double kTwoPi = 2.0 * M_PI;

// std::fmax and std::fmin with their NaN rule (a NaN argument loses), inlined: without
// -ffast-math the std versions are library calls.
inline double fmax_(double a, double b) { return (a > b || b != b) ? a : b; }
inline double fmin_(double a, double b) { return (a < b || b != b) ? a : b; }

// Minimal complex arithmetic: std::complex's operator* calls __muldc3 (inf/NaN recovery) unless
// -ffast-math, which costs more than the rest of an evaluation.
struct Cx {
  double re, im;
};
inline Cx operator+(Cx a, Cx b) { return {a.re + b.re, a.im + b.im}; }
inline Cx operator-(Cx a, Cx b) { return {a.re - b.re, a.im - b.im}; }
inline Cx operator*(Cx a, Cx b) { return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; }
inline Cx operator*(double s, Cx a) { return {s * a.re, s * a.im}; }
inline Cx conj(Cx a) { return {a.re, -a.im}; }
inline Cx inverse(Cx a) {
  const double d = a.re * a.re + a.im * a.im;
  return {a.re / d, -a.im / d};
}
// cos x + i sin x, inlined: Cody-Waite reduction by multiples of pi/2 (three parts, exact
// products for |n| < 2^20) and fdlibm's kernels on |r| <= pi/4, within about an ulp of the
// library's; libm beyond |x| = 1e5 (and for non-finite x).
inline Cx expi(double x) {
  if (!(std::fabs(x) <= 1e5)) return {std::cos(x), std::sin(x)};
  // Round to nearest by the 1.5 * 2^52 shift: |x| <= 1e5 keeps the product far below 2^51.
  const double n = (x * 0.63661977236758134308 + 6755399441055744.0) - 6755399441055744.0;
  const double r = ((x - n * 1.57079632673412561417e+00) - n * 6.07710050630396597660e-11) - n * 2.02226624871116645580e-21;
  const double z = r * r;
  const double sr = 8.33333333332248946124e-03 +
                    z * (-1.98412698298579493134e-04 +
                         z * (2.75573137070700676789e-06 + z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)));
  const double sn = r + z * r * (-1.66666666666666324348e-01 + z * sr);
  const double cr = z * (4.16666666666666019037e-02 +
                         z * (-1.38888888888741095749e-03 +
                              z * (2.48015872894767294178e-05 +
                                   z * (-2.75573143513906633035e-07 +
                                        z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
  const double hz = 0.5 * z, w = 1.0 - hz;
  const double cs = w + (((1.0 - w) - hz) + z * cr);
  switch (static_cast<long>(n) & 3) {
    case 0: return {cs, sn};
    case 1: return {-sn, cs};
    case 2: return {-cs, -sn};
    default: return {sn, -cs};
  }
}
// Imaginary part of a product, without forming the real part.
inline double im_mul(Cx a, Cx b) { return a.re * b.im + a.im * b.re; }

// phi1(z) = (e^z - 1) / z by its Taylor series; used for |z| < 1/2, where 18 terms reach 1e-17.
inline Cx phi1(Cx z) {
  Cx r{1.0, 0.0};
  for (int k = 18; k >= 2; --k) r = Cx{1.0, 0.0} + (1.0 / k) * (z * r);
  return r;
}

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

// Position, velocity and the forcing angle's sine and cosine at one time.
struct Point {
  double t, x, v, s, c;
  State state() const { return State{x, v}; }
};

// Damping regimes of the ground oscillator u'' + 2 sigma u' + w0^2 u = F sin(theta).
enum class Regime { light, under, critical, over };

// The ground closed form's constants for one case (x = x_eq + u; the forcing F sin(w t + phi)).
struct GroundConstants {
  double sigma, w0, w0sq, inv_w0, wd = 0.0, kappa = 0.0, F, w, phi, x_eq;
  Regime regime;
  // Light damping (zeta < 1/2): the forced response through the poles lambda, conj(lambda).
  Cx lam{0, 0}, d1{0, 0}, inv_d1{0, 0}, inv_d2{0, 0}, inv_2iwd{0, 0};
  // Heavier damping: the steady-state amplitude X = F / (w0^2 - w^2 + 2 i sigma w).
  Cx X{0, 0};

  explicit GroundConstants(const Model& M)
      : sigma(0.5 * M.c_m), w0(std::sqrt(M.k_m)), w0sq(M.k_m), inv_w0(1.0 / std::sqrt(M.k_m)), F(M.ma_m * M.A * M.w * M.w), w(M.w),
        phi(M.phi), x_eq(-M.g / M.k_m) {
    const double zeta = sigma / w0;
    if (zeta < 0.5) regime = Regime::light;
    else if (zeta < 1.0) regime = Regime::under;
    else if (zeta == 1.0) regime = Regime::critical;
    else regime = Regime::over;
    // (w0 - sigma)(w0 + sigma) rather than w0^2 - sigma^2: no cancellation near zeta = 1.
    if (regime == Regime::light || regime == Regime::under) wd = std::sqrt((w0 - sigma) * (w0 + sigma));
    if (regime == Regime::over) kappa = std::sqrt((sigma - w0) * (sigma + w0));
    // zeta = 1 given as such may round to either side with wd or kappa exactly 0: critical then.
    if ((regime == Regime::under && wd == 0.0) || (regime == Regime::over && kappa == 0.0)) regime = Regime::critical;
    if (regime == Regime::light) {
      lam = {-sigma, wd};
      d1 = {sigma, w - wd};  // i w - lambda: zero at exact resonance without damping
      if (d1.re != 0.0 || d1.im != 0.0) inv_d1 = inverse(d1);
      inv_d2 = inverse(Cx{sigma, w + wd});  // i w - conj(lambda): never small
      inv_2iwd = inverse(Cx{0.0, 2.0 * wd});
    } else {
      X = F * inverse(Cx{w0sq - w * w, 2.0 * sigma * w});
    }
  }

  // e^{-sigma tau} cos(wd tau) and e^{-sigma tau} sin(wd tau) / wd, continued to zeta >= 1.
  void homogeneous(double tau, Cx el, double& EC, double& ES) const {
    switch (regime) {
      case Regime::light:
      case Regime::under:
        EC = el.re;
        ES = el.im / wd;  // sin is relatively accurate, so ES stays accurate as wd -> 0
        return;
      case Regime::critical: {
        const double e = std::exp(-sigma * tau);
        EC = e;
        ES = tau * e;
        return;
      }
      case Regime::over: {
        const double kt = kappa * tau;
        if (kt < 1.0) {
          const double e = std::exp(-sigma * tau);
          EC = e * std::cosh(kt);
          ES = e * std::sinh(kt) / kappa;
        } else {
          // Split the growing and decaying modes so that cosh cannot overflow; sigma - kappa is
          // formed as w0^2 / (sigma + kappa) to avoid cancellation.
          const double p = std::exp(-w0sq / (sigma + kappa) * tau), q = std::exp(-(sigma + kappa) * tau);
          EC = 0.5 * (p + q);
          ES = 0.5 * (p - q) / kappa;
        }
        return;
      }
    }
  }
};

// One ground segment from (t0, x0, v0), driven (running) or free: x(t) in closed form.
class GroundSegment {
 public:
  GroundSegment(const GroundConstants& C, double t0, State s0, bool running)
      : C_(C), t0_(t0), u0_(s0.x - C.x_eq), v0_(s0.v), running_(running && C.F != 0.0) {
    if (running) eth0_ = expi(C.w * t0 + C.phi);
    if (running_ && C.regime != Regime::light) {
      const Cx Xe = C.X * eth0_;
      us0_ = Xe.im;
      vs0_ = C.w * Xe.re;
    }
  }

  /// The state at t >= t0, with the forcing angle's sine and cosine.
  Point at(double t) const {
    LIFTOFF_COUNT_EVAL();
    const GroundConstants& C = C_;
    const double tau = t - t0_;
    Cx el{0, 0};
    if (C.regime == Regime::light || C.regime == Regime::under) el = std::exp(-C.sigma * tau) * expi(C.wd * tau);
    double EC = 0.0, ES = 0.0;
    C.homogeneous(tau, el, EC, ES);
    Point p{t, 0, 0, eth0_.im, eth0_.re};
    double u0 = u0_, v0 = v0_, uf = 0.0, vf = 0.0;
    if (running_) {
      const Cx ew = expi(C.w * tau);
      const Cx eth = eth0_ * ew;
      p.s = eth.im;
      p.c = eth.re;
      if (C.regime == Regime::light) {
        forced_light(tau, el, ew, uf, vf);
      } else {
        // Steady state plus the transient that matches the initial state (no resonance here:
        // with zeta >= 1/2 the steady amplitude is at most about F / w0^2).
        const Cx Xe = C.X * eth;
        uf = Xe.im;
        vf = C.w * Xe.re;
        u0 -= us0_;
        v0 -= vs0_;
      }
    }
    p.x = C.x_eq + EC * u0 + ES * (v0 + C.sigma * u0) + uf;
    p.v = EC * v0 - ES * (C.sigma * v0 + C.w0sq * u0) + vf;
    return p;
  }

  /// The initial state as a Point (exact, no evaluation).
  Point start() const { return Point{t0_, u0_ + C_.x_eq, v0_, eth0_.im, eth0_.re}; }
  /// Position relative to equilibrium and velocity at the start.
  double u0() const { return u0_; }
  double v0() const { return v0_; }

 private:
  // Response from rest to F sin(theta0 + w tau): F Im[e^{i theta0} G], G the second divided
  // difference of e^{z tau} over {i w, lambda, conj(lambda)}. The part at (i w, lambda) is
  // (e^{i w tau} - e^{lambda tau}) / (i w - lambda), evaluated as e^{lambda tau} tau phi1((i w -
  // lambda) tau) when that difference is small, so resonance (zeta = 0, f = f0: tau e^{lambda tau},
  // the t sin t solution) and its neighbourhood lose no digits.
  void forced_light(double tau, Cx el, Cx ew, double& uf, double& vf) const {
    const GroundConstants& C = C_;
    const Cx z = tau * C.d1;
    const Cx D1 = (z.re * z.re + z.im * z.im < 0.25) ? el * (tau * phi1(z)) : (ew - el) * C.inv_d1;
    const Cx D2 = (ew - conj(el)) * C.inv_d2;
    const Cx G = (D1 - D2) * C.inv_2iwd;
    const Cx Gp = (C.lam * D1 - conj(C.lam) * D2) * C.inv_2iwd;
    uf = C.F * im_mul(eth0_, G);
    vf = C.F * im_mul(eth0_, Gp);
  }

  const GroundConstants& C_;
  double t0_, u0_, v0_;
  bool running_;
  Cx eth0_{1.0, 0.0};
  double us0_ = 0.0, vs0_ = 0.0;
};

// One airborne segment with the actuator running: ballistic plus the actuator's reaction.
class AirSegment {
 public:
  AirSegment(const Model& M, double t0, State s0)
      : M_(M), t0_(t0), x0_(s0.x), v0_(s0.v), s0_(expi(M.w * t0 + M.phi).im), c0_(expi(M.w * t0 + M.phi).re) {}

  /// The state at t >= t0: x = x0 + v0 tau - g tau^2 / 2 - (m_a/m)(x_a(t) - x_a(t0) - x_a'(t0) tau).
  Point at(double t) const {
    LIFTOFF_COUNT_EVAL();
    const Model& M = M_;
    const double tau = t - t0_, wt = M.w * tau;
    // The actuator term by angle addition around theta0, with 1 - cos and sin(wt) - wt formed
    // without cancellation: it stays accurate relative to its own size as tau -> 0, so a contact
    // restart at x = 0 does not see round-off of x_a as motion.
    const Cx eh = expi(0.5 * wt);
    const double sh = eh.im, ch = eh.re;
    const double one_minus_cos = 2.0 * sh * sh, sin_wt = 2.0 * sh * ch;
    double sin_minus = sin_wt - wt;  // sin(wt) - wt
    if (std::fabs(wt) < 0.5) {
      const double w2 = wt * wt;
      sin_minus = -wt * w2 / 6.0 *
                  (1.0 - w2 / 20.0 * (1.0 - w2 / 42.0 * (1.0 - w2 / 72.0 * (1.0 - w2 / 110.0 * (1.0 - w2 / 156.0)))));
    }
    const double dxa = M.A * (-s0_ * one_minus_cos + c0_ * sin_minus);     // x_a(t) - x_a(t0) - x_a'(t0) tau
    const double dva = M.A * M.w * (-c0_ * one_minus_cos - s0_ * sin_wt);  // x_a'(t) - x_a'(t0)
    const double x = x0_ + v0_ * tau - 0.5 * M.g * tau * tau - M.ma_m * dxa;
    const double v = v0_ - M.g * tau - M.ma_m * dva;
    const double s = s0_ * (1.0 - one_minus_cos) + c0_ * sin_wt, c = c0_ * (1.0 - one_minus_cos) - s0_ * sin_wt;
    return Point{t, x, v, s, c};
  }
  /// The initial state as a Point.
  Point start() const { return Point{t0_, x0_, v0_, s0_, c0_}; }

 private:
  const Model& M_;
  double t0_, x0_, v0_, s0_, c0_;
};

// Derivatives d[k] = x^(k) (d[0] = x - x_eq on the ground) at a point, and bounds D[k] on them
// over the coming step; the same for the actuator (xa, XA). P_def and its derivatives follow.
struct Jet {
  double d[6], D[6], xa[6], XA[6];

  // P_def = m_p x'' x' + m_a x_A'' x_A' and its first two derivatives (Leibniz), exact at the point.
  void power(const Model& M, double& P, double& P1, double& P2) const {
    double e[5];
    for (int k = 1; k < 5; ++k) e[k] = d[k] + xa[k];
    P = M.m_p * d[2] * d[1] + M.m_a * e[2] * e[1];
    P1 = M.m_p * (d[3] * d[1] + d[2] * d[2]) + M.m_a * (e[3] * e[1] + e[2] * e[2]);
    P2 = M.m_p * (d[4] * d[1] + 3.0 * d[2] * d[3]) + M.m_a * (e[4] * e[1] + 3.0 * e[2] * e[3]);
  }
  // The third derivative of P_def at the point.
  double power3(const Model& M) const {
    double e[6];
    for (int k = 1; k < 6; ++k) e[k] = d[k] + xa[k];
    return M.m_p * (d[5] * d[1] + 4.0 * d[4] * d[2] + 3.0 * d[3] * d[3]) +
           M.m_a * (e[5] * e[1] + 4.0 * e[4] * e[2] + 3.0 * e[3] * e[3]);
  }
  // Bounds on |P_def''| and |P_def'''| over the step, from the bounds on each factor.
  void power_bounds(const Model& M, double& B2, double& B3) const {
    double E[6];
    for (int k = 1; k < 6; ++k) E[k] = D[k] + XA[k];
    B2 = M.m_p * (D[4] * D[1] + 3.0 * D[2] * D[3]) + M.m_a * (E[4] * E[1] + 3.0 * E[2] * E[3]);
    B3 = M.m_p * (D[5] * D[1] + 4.0 * D[4] * D[2] + 3.0 * D[3] * D[3]) +
         M.m_a * (E[5] * E[1] + 4.0 * E[4] * E[2] + 3.0 * E[3] * E[3]);
  }
};

// Actuator derivatives x_a^(k) = A w^k sin(theta + k pi/2) and their bounds A w^k.
void actuator_jet(const Model& M, double s, double c, Jet& j) {
  double awk = M.A;
  const double sk[4] = {s, c, -s, -c};
  for (int k = 0; k < 6; ++k) {
    j.xa[k] = awk * sk[k % 4];
    j.XA[k] = awk;
    awk *= M.w;
  }
}

// Ground derivatives while running: Eq. 1 differentiated, d[k+2] = F w^k sin(theta + k pi/2)
// - 2 sigma d[k+1] - w0^2 d[k].
void ground_derivatives(const Model& M, const GroundConstants& C, const Point& p, Jet& j) {
  actuator_jet(M, p.s, p.c, j);
  const double sk[4] = {p.s, p.c, -p.s, -p.c};
  j.d[0] = p.x - C.x_eq;
  j.d[1] = p.v;
  double fwk = C.F;
  for (int k = 0; k < 4; ++k) {
    j.d[k + 2] = fwk * sk[k] - 2.0 * C.sigma * j.d[k + 1] - C.w0sq * j.d[k];
    fwk *= C.w;
  }
}

// Bounds on |x^(k)| over [t, t + H] by Gronwall: the pair Y_k = (w0 d[k], d[k+1]) obeys
// Y_k' = S Y_k + (0, forcing^(k)) with S dissipative (Y.S Y = -2 sigma d[k+1]^2 <= 0), so
// |Y_k(s)| <= |Y_k(t)| + F w^k H for any damping, resonance included.
// The norms |Y_k(t)| come first (ground_norms) so that the bounds for several horizons cost a
// few products each.
void ground_norms(const GroundConstants& C, const Jet& j, double Y[5]) {
  for (int k = 0; k < 5; ++k) Y[k] = std::sqrt(C.w0sq * j.d[k] * j.d[k] + j.d[k + 1] * j.d[k + 1]);
}
void ground_bounds(const GroundConstants& C, const double Y[5], double H, Jet& j) {
  double N[5], fwk = C.F;
  for (int k = 0; k < 5; ++k) {
    N[k] = Y[k] + fwk * H;
    fwk *= C.w;
  }
  j.D[0] = N[0] * C.inv_w0;
  for (int k = 1; k < 5; ++k) j.D[k] = fmin_(N[k - 1], N[k] * C.inv_w0);
  j.D[5] = N[4];
}
void ground_bounds(const GroundConstants& C, double H, Jet& j) {
  double Y[5];
  ground_norms(C, j, Y);
  ground_bounds(C, Y, H, j);
}

// Samples the rows due strictly before t_end (a row at an event's time is the event's own).
template <class Seg>
void sample_before(Recorder& rec, double t_end, Phase p, const Seg& seg) {
  if (!rec.sampling()) return;
  for (double ts = rec.next_sample_time(); ts < t_end; ts = rec.next_sample_time())
    rec.sample(ts, seg.at(ts).state(), p);
}

// The extrema of a free ground segment: v = 0 at tau = first + n * period (period infinite
// when there is at most one, for zeta >= 1).
struct VelocityZeros {
  double first = kInf, period = kInf;
};

VelocityZeros velocity_zeros(const GroundConstants& C, double u0, double v0) {
  // v(tau) = e^{-sigma tau} [v0 C(tau) - B S(tau)], C = cos, S = sin(wd tau)/wd continued.
  const double B = C.sigma * v0 + C.w0sq * u0;
  VelocityZeros z;
  switch (C.regime) {
    case Regime::light:
    case Regime::under: {
      // tan(wd tau) = v0 wd / B; atan2 keeps the small-wd limit tau -> v0 / B accurate.
      double angle = std::atan2(v0 * C.wd, B);
      if (!(angle > 0.0)) angle += M_PI;
      z.period = M_PI / C.wd;
      z.first = angle / C.wd;
      return z;
    }
    case Regime::critical: {
      const double tau = v0 / B;
      if (tau > 0.0 && std::isfinite(tau)) z.first = tau;
      return z;
    }
    case Regime::over: {
      const double r = v0 * C.kappa / B;  // tanh(kappa tau) = r
      if (r > 0.0 && r < 1.0) z.first = std::atanh(r) / C.kappa;
      return z;
    }
  }
  return z;
}

// How a segment ended.
enum class End { liftoff, touchdown, stop, energy, time_limit, event_limit, step_limit };

// The end of a segment: when, and the state there (before any jump).
struct Outcome {
  End end;
  double t;
  State s;
};

// P_def and its first two derivatives at one time of a running ground segment.
struct PowerEnd {
  double t, P, P1, P2;
};

// A node of the power search: P_def's jet at t, and bounds B2 >= |P_def''|, B3 >= |P_def'''| up
// to the next node of the same segment (seg indexes Case::segs_).
struct PowerNode {
  PowerEnd e;
  double B2, B3;
  int seg;
};

// max over 0 <= s <= S of P + P1 s + P2 s^2 / 2 + B3 s^3 / 6 (B3 >= 0): the ends and the
// critical points of the cubic.
inline double cubic_max(double P, double P1, double P2, double B3, double S) {
  const auto val = [&](double s) { return P + s * (P1 + s * (0.5 * P2 + s * (B3 / 6.0))); };
  double m = fmax_(P, val(S));
  const double a = 0.5 * B3, b = P2, c = P1;  // derivative a s^2 + b s + c
  if (a > 0.0) {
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

// An upper bound of P_def on [a, b] from the Taylor expansions at both ends with the bounds on
// P_def'' and P_def''' there: the left half from a, the right half from b.
inline double power_upper(const PowerEnd& a, const PowerEnd& b, double B2, double B3, double best) {
  const double S = 0.5 * (b.t - a.t);
  // The quadratic bounds alone first: they are cheap and often enough.
  const double qa = fmax_(a.P, a.P + a.P1 * S + 0.5 * B2 * S * S), qb = fmax_(b.P, b.P - b.P1 * S + 0.5 * B2 * S * S);
  if (qa <= best && qb <= best) return fmax_(qa, qb);
  const double la = fmin_(cubic_max(a.P, a.P1, a.P2, B3, S), fmax_(a.P, a.P + a.P1 * S + 0.5 * B2 * S * S));
  const double lb = fmin_(cubic_max(b.P, -b.P1, b.P2, B3, S), fmax_(b.P, b.P - b.P1 * S + 0.5 * B2 * S * S));
  return fmax_(la, lb);
}

// One case: the event loop of CvodeSolver::run, on closed-form segments.
class Case {
 public:
  Case(const Model& M, const SolverOptions& o, JumpResult& out)
      : M_(M), o_(o), out_(out), rec_(M, o, out), C_(M), t_limit_(M.T + o.time_after_stop),
        // The Gronwall bounds grow with the horizon: a quarter of the faster period keeps them tight.
        h_cap_(0.25 * kTwoPi / fmax_(M.w, std::sqrt(M.k_m))) {}

  /// Runs the case from the start impulse to its end.
  void run();
  /// Completes peak_power with the maxima of P_def on the running ground segments.
  void power_search();

 private:
  Outcome ground_running(double t0, State s0);
  Outcome air_running(double t0, State s0);
  Outcome ground_stopped(double t0, State s0);
  void air_power_maxima(const AirSegment& seg, double ta, double tb);
  PowerEnd power_at(const GroundSegment& seg, double t, double H, double& B2, double& B3);
  void refine(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B2, double B3, int depth);
  void polish_power_max(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b);
  bool lift_off(double t, State s, Phase& phase);
  template <class F>
  double polish_increasing(double lo, double hi, F&& f);
  template <class F>
  Point polish_flat(double lo, double hi, double fhi, double p, double guess, F&& f);
  // Closed-form evaluations are the unit of work, bounded by max_steps like CVODE's steps.
  bool over_steps() { return ++evals_ > o_.max_steps; }

  const Model& M_;
  const SolverOptions& o_;
  JumpResult& out_;
  Recorder rec_;
  GroundConstants C_;
  double t_limit_, h_cap_;
  long evals_ = 0;
  bool search_stopped_ = false;  // the power search ran out of max_steps
  // The running ground segments and the nodes their event stepping evaluated, for the power
  // search after the case (thread-local buffers, reused from case to case).
  std::vector<GroundSegment>& segs_ = tl_segments();
  std::vector<PowerNode>& nodes_ = tl_nodes();
  static std::vector<GroundSegment>& tl_segments() {
    thread_local std::vector<GroundSegment> v;
    v.clear();
    return v;
  }
  static std::vector<PowerNode>& tl_nodes() {
    thread_local std::vector<PowerNode> v;
    v.clear();
    return v;
  }
};

Outcome Case::ground_running(double t0, State s0) {
  // Only the lift-off is tracked here; the node of every step is kept, with bounds on P_def''
  // and P_def''' over the step, for the power search after the case.
  const Model& M = M_;
  segs_.emplace_back(C_, t0, s0, true);
  const int si = int(segs_.size()) - 1;
  const GroundSegment& seg = segs_.back();
  const Phase phase{true, true};
  Point p = seg.start();
  Jet j;
  ground_derivatives(M, C_, p, j);
  PowerEnd e{p.t, 0, 0, 0};
  j.power(M, e.P, e.P1, e.P2);
  while (true) {
    const double rest = M.T - p.t;
    const double H = fmin_(h_cap_, rest);
    double Y[5];
    ground_norms(C_, j, Y);
    ground_bounds(C_, Y, H, j);
    // Lift-off: the safe side is x < 0.
    Step sx = contact_step(p.t, -p.x, -p.v, j.D[2], -j.d[2], j.D[3]);
    if (!sx.newton && sx.h < H) {
      // The cubic bound with x'' exact, |x'''| <= D[3] over the horizon H.
      const double h3 = safe_step3(-p.x, -p.v, -j.d[2], j.D[3], fmin_(H, fmax_(sx.h, kStepFloor)));
      if (h3 > sx.h) sx.h = h3;
    }
    double h = fmin_(sx.h, H);
    // The floor keeps a tangency from stalling the stepping; a final Newton step needs none.
    const bool newton = h == sx.h && sx.newton;
    if (h < kStepFloor && !newton) h = kStepFloor;
    h = fmin_(h, rest);
    const double t_new = h >= rest ? M.T : p.t + h;
    // The node's bounds on P_def'' and P_def''' hold up to the next node (with a margin for the
    // rounding of t_new - p.t).
    ground_bounds(C_, Y, fmin_(H, (t_new - p.t) * (1.0 + 1e-9)), j);
    double B2, B3;
    j.power_bounds(M, B2, B3);
    nodes_.push_back(PowerNode{e, B2, B3, si});
    if (over_steps()) return Outcome{End::step_limit, p.t, p.state()};
    const Point q = seg.at(t_new);
    sample_before(rec_, t_new, phase, seg);
    ground_derivatives(M, C_, q, j);
    e.t = q.t;
    j.power(M, e.P, e.P1, e.P2);
    if (q.x > 0.0 || t_new == M.T) {
      nodes_.push_back(PowerNode{e, 0.0, 0.0, si});
      if (q.x > 0.0) return Outcome{End::liftoff, q.t, State{0.0, q.v}};
      return Outcome{End::stop, M.T, q.state()};
    }
    p = q;
  }
}

PowerEnd Case::power_at(const GroundSegment& seg, double t, double H, double& B2, double& B3) {
  const Point q = seg.at(t);
  Jet j;
  ground_derivatives(M_, C_, q, j);
  PowerEnd e{t, 0, 0, 0};
  j.power(M_, e.P, e.P1, e.P2);
  ground_bounds(C_, H, j);
  j.power_bounds(M_, B2, B3);
  return e;
}

void Case::polish_power_max(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b) {
  // P_def is concave on [a, b] with P_def'(a) > 0 > P_def'(b): its maximum is the one root of
  // P_def' there. Safeguarded Halley from the secant point; the value is converged once the
  // quadratic deficit P'^2 / (2 |P''|) is below round-off.
  double lo = a.t, hi = b.t;
  double t = a.t + (b.t - a.t) * (a.P1 / (a.P1 - b.P1));
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  double& best = out_.peak_power;
  for (int i = 0; i < 60; ++i) {
    if (over_steps()) {
      search_stopped_ = true;
      return;
    }
    const Point q = seg.at(t);
    Jet j;
    ground_derivatives(M_, C_, q, j);
    double P, P1, P2;
    j.power(M_, P, P1, P2);
    if (P > best) best = P;
    if (P1 > 0.0) lo = t;
    else hi = t;
    if (P2 < 0.0 && P1 * P1 <= 2e-16 * -P2 * std::fabs(P)) return;  // converged
    if (hi - lo <= 4e-16 * fmax_(1.0, hi)) return;
    const double P3 = j.power3(M_);
    const double newton = -P1 / P2;
    const double den = 1.0 - 0.5 * newton * P3 / P2;
    double tn = t + (den > 0.5 && den < 2.0 ? newton / den : newton);
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    t = tn;
  }
}

void Case::refine(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B2, double B3, int depth) {
  double& best = out_.peak_power;
  // A NaN bound (non-finite input) is dropped too; the evaluations count against max_steps.
  if (!(power_upper(a, b, B2, B3, best) > best) || search_stopped_) return;
  const double h = b.t - a.t;
  if (0.5 * (a.P2 + b.P2 + B3 * h) < 0.0) {  // P_def'' < 0 on [a, b]: one maximum at most
    if (a.P1 > 0.0 && b.P1 < 0.0) polish_power_max(seg, a, b);
    return;  // otherwise it is at an end, a node already counted
  }
  if (depth >= 64 || h <= 1e-15 * fmax_(1.0, b.t)) return;  // the bound is then round-off above the ends
  if (over_steps()) {
    search_stopped_ = true;
    return;
  }
  // Split at the secant root of P_def' when [a, b] brackets a maximum (it lands near the
  // maximum, which raises best and leaves a short interval around it), else halve.
  double frac = 0.5;
  if (a.P1 > 0.0 && b.P1 < 0.0) frac = fmin_(0.75, fmax_(0.25, a.P1 / (a.P1 - b.P1)));
  const double tm = a.t + frac * h;
  double B2m, B3m;
  const PowerEnd m = power_at(seg, tm, b.t - tm, B2m, B3m);
  if (m.P > best) best = m.P;
  B2m = fmin_(B2m, B2);
  B3m = fmin_(B3m, B3);
  if (a.P >= b.P) {
    refine(seg, a, m, B2, B3, depth + 1);
    refine(seg, m, b, B2m, B3m, depth + 1);
  } else {
    refine(seg, m, b, B2m, B3m, depth + 1);
    refine(seg, a, m, B2, B3, depth + 1);
  }
}

void Case::power_search() {
  // The supremum of P_def over the running ground segments: every node counts; an interval
  // between nodes is dropped once its bound is below the best value so far, else halved, and a
  // maximum inside a provably concave interval is polished. The interval next to the largest node
  // value, on the side P_def rises to, goes first, so that the best value is high early.
  const std::size_t n = nodes_.size();
  if (n == 0) return;
  double& best = out_.peak_power;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (nodes_[i].e.P > best) best = nodes_[i].e.P;
    if (nodes_[i].e.P > nodes_[k].e.P) k = i;
  }
  const auto interval = [&](std::size_t i) {
    if (i + 1 >= n || nodes_[i].seg != nodes_[i + 1].seg) return;
    refine(segs_[nodes_[i].seg], nodes_[i].e, nodes_[i + 1].e, nodes_[i].B2, nodes_[i].B3, 0);
  };
  const std::size_t first = nodes_[k].e.P1 >= 0.0 || k == 0 ? k : k - 1;
  interval(first);
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (i != first) interval(i);
  if (search_stopped_ && out_.status == Status::ok) {
    out_.status = Status::step_limit;
    out_.message = "more than max_steps = " + std::to_string(o_.max_steps) + " steps (in the peak-power search)";
  }
}

Outcome Case::air_running(double t0, State s0) {
  const Model& M = M_;
  const AirSegment seg(M, t0, s0);
  const Phase phase{false, true};
  const double F = M.ma_m * M.A * M.w * M.w;
  const double bx = M.g + F, bv = F * M.w;  // |x''| and |x'''| in the air
  Point p = seg.start();
  Outcome o{End::stop, M.T, p.state()};
  while (true) {
    const double rest = M.T - p.t;
    const double a = -M.g + F * p.s;
    // Touchdown: the safe side is x > 0. Apexes: zeros of v (both ways, only downward ones count).
    Step sx = contact_step(p.t, p.x, p.v, bx, a, bv);
    const double sv = (p.v > 0.0 || (p.v == 0.0 && a > 0.0)) ? 1.0 : -1.0;
    Step svs = root_step(p.t, sv * p.v, sv * a, bv);
    // The cubic bounds with x'' and x''' exact at the point: |x'''| <= F w, |x''''| <= F w^2.
    if (!svs.newton) svs.h = fmax_(svs.h, safe_step3(sv * p.v, sv * a, sv * F * M.w * p.c, bv * M.w, fmax_(svs.h, kStepFloor)));
    double h = fmin_(sx.h, svs.h);
    const bool newton = (h == sx.h && sx.newton) || (h == svs.h && svs.newton);
    if (h < kStepFloor && !newton) h = kStepFloor;
    h = fmin_(h, rest);
    const double t_new = h >= rest ? M.T : p.t + h;
    if (over_steps()) {
      o = Outcome{End::step_limit, p.t, p.state()};
      break;
    }
    const Point q = seg.at(t_new);
    sample_before(rec_, t_new, phase, seg);
    if (q.x < 0.0) {  // a touchdown takes precedence over an apex at the same root, as in CVODE
      o = Outcome{End::touchdown, q.t, State{0.0, q.v}};
      break;
    }
    if (sv > 0.0 && q.v <= 0.0) {
      rec_.apex(q.t, q.state(), phase);
      if (rec_.events() > o_.max_events) {
        o = Outcome{End::event_limit, q.t, q.state()};
        break;
      }
    }
    if (t_new == M.T) {
      o = Outcome{End::stop, M.T, q.state()};
      break;
    }
    p = q;
  }
  air_power_maxima(seg, t0, o.t);
  return o;
}

void Case::air_power_maxima(const AirSegment& seg, double ta, double tb) {
  // In the air P_def = -m g v_cm + mu x_a' x_a'' with v_cm' = -g, so P_def' = m g^2 - mu A^2 w^4
  // cos(2 theta): its downward zeros are at theta = -acos(r)/2 + n pi, r = m g^2 / (mu A^2 w^4),
  // where mu x_a' x_a'' = mu A^2 w^3 sqrt(1 - r^2) / 2. As v_cm only falls, the last of them
  // in (ta, tb) is the largest.
  const Model& M = M_;
  const double mu = M.m_a * M.m_p / M.m;
  const double w2 = M.w * M.w;
  const double amp = mu * M.A * M.A * w2 * w2;
  if (!(amp > 0.0)) return;
  const double r = M.m * M.g * M.g / amp;
  if (!(r < 1.0)) return;
  const double half = 0.5 * std::acos(r);
  const auto at_n = [&](double n) { return (n * M_PI - half - M.phi) / M.w; };
  double n = std::ceil((M.w * tb + M.phi + half) / M_PI);
  // ceil() lands within a step or two of the last zero before tb. Past 2^53, n - 1 == n and
  // the phase is not resolved by a double at all: stop after a few steps instead of looping.
  for (int i = 0; i < 4 && at_n(n) >= tb; ++i) n -= 1.0;
  const double t = at_n(n);
  if (!(t > ta && t < tb)) return;
  const Point p0 = seg.start();
  const double vcm = p0.v + M.ma_m * M.A * M.w * p0.c - M.g * (t - ta);
  const double P = -M.m * M.g * vcm + 0.5 * mu * M.A * M.A * w2 * M.w * std::sqrt((1.0 - r) * (1.0 + r));
  if (P > out_.peak_power) out_.peak_power = P;
}

template <class F>
double Case::polish_increasing(double lo, double hi, F&& f) {
  // Safeguarded Newton on a bracket [lo, hi] with f(lo) <= 0 < f(hi), f increasing: Newton from
  // hi, bisection whenever the Newton point leaves the bracket.
  double t = hi, fv, df;
  f(t, fv, df);
  for (int i = 0; i < 200; ++i) {
    double tn = t - fv / df;
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    double fn, dn;
    f(tn, fn, dn);
    (fn > 0.0 ? hi : lo) = tn;
    const bool done = std::fabs(tn - t) <= 4e-16 * fmax_(1.0, tn) || hi - lo <= 4e-16 * fmax_(1.0, hi);
    t = tn;
    fv = fn;
    df = dn;
    if (done) break;
  }
  return t;
}

template <class F>
Point Case::polish_flat(double lo, double hi, double fhi, double p, double guess, F&& f) {
  // The root of an increasing f on [lo, hi] (f(lo) <= 0 < f(hi) = fhi) where hi is a turning
  // point: f(hi) - f(t) ~ a (hi - t)^p there (p = 2 for x, 3 for the energy, whose rate -c v^2
  // vanishes to second order), so that a root near hi is nearly multiple and plain Newton only
  // converges linearly. Newton on g = (fhi - f)^(1/p) - fhi^(1/p), whose root is simple (g is
  // about linear in hi - t near hi), from the model guess; bisection whenever its step leaves the
  // bracket, which f's sign keeps.
  const double root_fhi = p == 2.0 ? std::sqrt(fhi) : std::cbrt(fhi);
  double t = guess > lo && guess < hi ? guess : 0.5 * (lo + hi);
  Point q{};
  for (int i = 0; i < 200; ++i) {
    double fv, df;
    q = f(t, fv, df);
    (fv > 0.0 ? hi : lo) = t;
    // Converged once f's own Newton step from this end of the bracket is below round-off: near a
    // flat end df is small and that step large, so this cannot stop early there.
    if (fv == 0.0 || (df > 0.0 && std::fabs(fv) <= 4e-16 * fmax_(1.0, t) * df)) break;
    const double D = fhi - fv;
    double tn = kInf;
    if (D > 0.0 && df > 0.0) {
      const double rD = p == 2.0 ? std::sqrt(D) : std::cbrt(D);
      tn = t + (rD - root_fhi) * p * (D / rD) / df;  // g / -g', g' = -df D^(1/p - 1) / p
    }
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    const bool done = std::fabs(tn - t) <= 4e-16 * fmax_(1.0, tn) || hi - lo <= 4e-16 * fmax_(1.0, hi);
    t = tn;
    if (done) {
      q = f(t, fv, df);
      break;
    }
  }
  return q;
}

Outcome Case::ground_stopped(double t0, State s0) {
  // Free damped oscillation: x is monotone between consecutive zeros of v (known in closed form)
  // and E decreases, so each interval holds at most one lift-off or one energy root. E > 0 at a
  // maximum of x is the same as x > 0 there, so the case resolves by the first maximum ahead.
  const Model& M = M_;
  const GroundSegment seg(C_, t0, s0, false);
  const Phase phase{true, false};
  const VelocityZeros z = velocity_zeros(C_, seg.u0(), seg.v0());
  Point lo = seg.start();
  for (int n = 0;; ++n) {
    const double te = n == 0 ? t0 + z.first : t0 + z.first + n * z.period;  // 0 * inf is NaN
    const double thi = fmin_(te, t_limit_);
    if (over_steps()) return Outcome{End::step_limit, lo.t, lo.state()};
    const Point hi = seg.at(thi);
    // thi is a turning point (v = 0) unless it is the time limit; |x''| there sets the guess.
    const bool turning = te < t_limit_;
    const double a = std::fabs(C_.w0sq * (hi.x - C_.x_eq) + 2.0 * C_.sigma * hi.v);
    if (hi.x > 0.0 && hi.x > lo.x) {
      const auto fx = [&](double t, double& f, double& df) {
        const Point q = seg.at(t);
        f = q.x;
        df = q.v;
        return q;
      };
      Point q;
      if (turning) {
        q = polish_flat(lo.t, thi, hi.x, 2.0, thi - std::sqrt(2.0 * hi.x / a), fx);
      } else {
        q = seg.at(polish_increasing(lo.t, thi, fx));
      }
      sample_before(rec_, q.t, phase, seg);
      return Outcome{End::liftoff, q.t, State{0.0, q.v}};
    }
    const double Ehi = M.energy(hi.x, hi.v);
    if (Ehi <= 0.0) {
      const auto fe = [&](double t, double& f, double& df) {
        const Point q = seg.at(t);
        f = -M.energy(q.x, q.v);
        df = M.c * q.v * q.v;
        return q;
      };
      Point q;
      if (turning) {
        q = polish_flat(lo.t, thi, -Ehi, 3.0, thi - std::cbrt(3.0 * -Ehi / (M.c * a * a)), fe);
      } else {
        q = seg.at(polish_increasing(lo.t, thi, fe));
      }
      sample_before(rec_, q.t, phase, seg);
      return Outcome{End::energy, q.t, q.state()};
    }
    if (thi == t_limit_) {
      sample_before(rec_, thi, phase, seg);
      return Outcome{End::time_limit, thi, hi.state()};
    }
    lo = hi;
  }
}

bool Case::lift_off(double t, State s, Phase& phase) {
  rec_.liftoff(t, s);
  phase.ground = false;
  if (phase.running) return false;
  rec_.finish_ballistic(t, s);  // after the stop a flight is ballistic and ends the case
  return true;
}

void Case::run() {
  const Model& M = M_;
  const State rest = o_.initial_state.value_or(State{-M.m * M.g / M.k, 0.0});
  State s{rest.x, rest.v - M.ma_m * M.xa_dot_start()};  // the start impulse
  Phase phase{Model::starts_on_ground(s), true};
  rec_.start(rest, s, phase);
  double t = 0.0;
  const auto event_limit = [&](double te) {
    rec_.finish(Status::event_limit, te, "more than max_events = " + std::to_string(o_.max_events) + " events");
  };
  while (true) {
    if (rec_.events() > o_.max_events) return event_limit(t);
    const Outcome o = !phase.running ? ground_stopped(t, s) : phase.ground ? ground_running(t, s) : air_running(t, s);
    t = o.t;
    s = o.s;
    switch (o.end) {
      case End::event_limit:
        return event_limit(o.t);
      case End::step_limit:
        rec_.finish(Status::step_limit, o.t, "more than max_steps = " + std::to_string(o_.max_steps) + " steps");
        return;
      case End::liftoff:
        if (lift_off(o.t, o.s, phase)) return;
        break;
      case End::touchdown: {
        const State after{o.s.x, M.e * o.s.v};
        rec_.touchdown(o.t, o.s, after, phase.running);
        phase.ground = true;
        s = after;
        // With e = 0 the robot lands at rest on an unloaded spring: if the actuator pulls it up
        // there, it leaves at once (a contact of zero duration), as in the CVODE path.
        if (after.v >= 0.0 && M.accel(o.t, after.x, after.v, phase) > 0.0 && lift_off(o.t, after, phase)) return;
        break;
      }
      case End::stop: {
        const State after{o.s.x, o.s.v + M.ma_m * M.xa_dot_stop()};
        rec_.actuator_stop(o.s, after, phase.ground);
        phase.running = false;
        s = after;
        if (!phase.ground) {
          rec_.finish_ballistic(M.T, after);
          return;
        }
        if (M.energy(after.x, after.v) <= 0.0) {
          rec_.closing_event(EventKind::energy_exhausted, M.T, after, phase);
          rec_.finish(Status::ok, M.T);
          return;
        }
        break;
      }
      case End::energy:
        rec_.closing_event(EventKind::energy_exhausted, o.t, o.s, phase);
        rec_.finish(Status::ok, o.t);
        return;
      case End::time_limit:
        rec_.closing_event(EventKind::time_limit, o.t, o.s, phase);
        rec_.finish(Status::time_limit, o.t, "still on the ground at the time limit");
        return;
    }
  }
}

}  // namespace

void ExactSolver::run(const Model& model, JumpResult& out) const {
  Case c(model, options_, out);
  c.run();
  c.power_search();
}

}  // namespace liftoff::detail
