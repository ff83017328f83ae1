#pragma once
// The exact solver's closed-form segments (ground, driven or free; air, driven) and the bounds
// on their derivatives (Jet) that make its steps safe.

#include <cmath>

#include "exact/exact_math.hpp"
#include "model/model.hpp"

#ifdef LIFTOFF_EXACT_COUNT
namespace liftoff::detail {
extern long g_exact_evals;  // closed-form evaluations, for profiling builds only
}
#define LIFTOFF_COUNT_EVAL() (++g_exact_evals)
#else
#define LIFTOFF_COUNT_EVAL() ((void)0)
#endif

// The exact solver's internals live in their own namespace: the names are short and shared
// by several files.
namespace liftoff::detail::exact {

// Position, velocity and the forcing angle's sine and cosine at one time.
struct Point {
  double t, x, v, s, c;
  State state() const { return State{x, v}; }
};

// Derivatives kept at a point: order 7 gives x a Taylor model of degree 5 with a bound on x^(6),
// and P_def one of degree 4 with a bound on P_def^(5).
constexpr int kJet = 8;
constexpr int kPower = 5;  // P_def^(n) exact for n < kPower

// Damping regimes of the ground oscillator u'' + 2 sigma u' + w0^2 u = F sin(theta).
enum class Regime { light, under, critical, over };

// The ground closed form's constants for one case (x = x_eq + u; the forcing F sin(w t + phi)).
struct GroundConstants {
  double sigma, w0, w0sq, inv_w0, wd = 0.0, kappa = 0.0, F, w, phi, x_eq;
  Regime regime;
  // Light damping (zeta < 1/2): the forced response through the poles lambda, conj(lambda).
  Cx lam{0, 0}, d1{0, 0}, inv_d1{0, 0}, inv_d2{0, 0}, inv_2iwd{0, 0};
  // The steady-state amplitude X = F / (w0^2 - w^2 + 2 i sigma w), for the closed form with
  // heavier damping and for the modal bounds (not finite at undamped resonance).
  Cx X{0, 0};
  double A;  // the actuator's amplitude
  // The powers the jets and their bounds use, once per case: w^k, w0^k, F w^k (the forcing's
  // derivatives) and A w^k (the actuator's).
  double wk[kJet], w0k[kJet], fwk[kJet], awk[kJet];
  // Light damping away from resonance (|i w - lambda| >= w0 / 10): the driven segments take the
  // modal form, two complex exponentials with coefficients fixed per segment. Nearer resonance
  // the two grow as 1 / |i w - lambda| and cancel, and forced_light's divided differences keep
  // the digits instead.
  bool modal = false;
  double inv_wd = 0.0;

  /// Classifies the damping regime and precomputes the constants it needs.
  explicit GroundConstants(const Model& M);

  // e^{-sigma tau} cos(wd tau) and e^{-sigma tau} sin(wd tau) / wd, continued to zeta >= 1.
  void homogeneous(double tau, Cx el, double& EC, double& ES) const {
    switch (regime) {
      case Regime::light:
      case Regime::under:
        EC = el.re;
        ES = el.im / wd;  // sin is relatively accurate, so ES stays accurate as wd -> 0
        return;
      case Regime::critical: {
        const double e = exp_(-sigma * tau);
        EC = e;
        ES = tau * e;
        return;
      }
      case Regime::over: {
        const double kt = kappa * tau;
        if (kt < 1.0) {
          const double e = exp_(-sigma * tau);
          EC = e * std::cosh(kt);
          ES = e * std::sinh(kt) / kappa;
        } else {
          // Split the growing and decaying modes so that cosh cannot overflow; sigma - kappa is
          // formed as w0^2 / (sigma + kappa) to avoid cancellation.
          const double p = exp_(-w0sq / (sigma + kappa) * tau), q = exp_(-(sigma + kappa) * tau);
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
    if (running_ && C.modal) {
      modal_ = true;
      // u = Im[P e^{i w tau}] + Im[Q e^{lambda tau}]: the steady state P = X e^{i theta0}, and the
      // free response Q that matches the initial state, Im[P + Q] = u0 and Im[i w P + lambda Q]
      // = v0. Q taken from the rounded P keeps the start exact, so that P's rounding only enters
      // as delta P (e^{i w tau} - e^{lambda tau}), small near the start.
      const Cx P = C.X * eth0_;
      Cx Q;
      Q.im = u0_ - P.im;
      Q.re = (v0_ - C.w * P.re + C.sigma * Q.im) * C.inv_wd;
      const Cx Pv{-C.w * P.im, C.w * P.re};  // i w P and lambda Q, for v
      const Cx Qv{-C.sigma * Q.re - C.wd * Q.im, v0_ - C.w * P.re};
      PPv_re_ = V2{P.re, Pv.re};
      PPv_im_ = V2{P.im, Pv.im};
      QQv_re_ = V2{Q.re, Qv.re};
      QQv_im_ = V2{Q.im, Qv.im};
    }
  }

  /// The state at t >= t0, with the forcing angle's sine and cosine.
  Point at(double t) const {
    LIFTOFF_COUNT_EVAL();
    // The modal form (most driven segments) inline; the other forms out of line.
    if (modal_) {
      const GroundConstants& C = C_;
      const double tau = t - t0_;
      Cx ed, ew;
      expi2(C.wd * tau, C.w * tau, ed, ew);
      const Cx el = exp_(-C.sigma * tau) * ed, eth = eth0_ * ew;
      // x - x_eq and v side by side: lanes of (P, Pv) and (Q, Qv).
      const V2 xv = (PPv_re_ * ew.im + PPv_im_ * ew.re) + (QQv_re_ * el.im + QQv_im_ * el.re);
      return Point{t, C.x_eq + xv[0], xv[1], eth.im, eth.re};
    }
    return at_general(t);
  }

  /// Whether the segment is driven and in the modal form (its modal bounds then hold throughout).
  bool modal() const { return modal_; }
  /// The initial state as a Point (exact, no evaluation).
  Point start() const { return Point{t0_, u0_ + C_.x_eq, v0_, eth0_.im, eth0_.re}; }
  /// Position relative to equilibrium and velocity at the start.
  double u0() const { return u0_; }
  double v0() const { return v0_; }

 private:
  // at() in the forms other than the modal one: free segments, and driven ones with zeta >= 1/2
  // or near resonance.
  Point at_general(double t) const;

  // Response from rest to F sin(theta0 + w tau): F Im[e^{i theta0} G], G the second divided
  // difference of e^{z tau} over {i w, lambda, conj(lambda)}. The part at (i w, lambda) is
  // (e^{i w tau} - e^{lambda tau}) / (i w - lambda), evaluated as e^{lambda tau} tau phi1((i w -
  // lambda) tau) when that difference is small, so resonance (zeta = 0, f = f0: tau e^{lambda tau},
  // the t sin t solution) and its neighbourhood lose no digits.
  void forced_light(double tau, Cx el, Cx ew, double& uf, double& vf) const;

  const GroundConstants& C_;
  double t0_, u0_, v0_;
  bool running_;
  bool modal_ = false;  // driven, in the modal form (C.modal)
  Cx eth0_{1.0, 0.0};
  double us0_ = 0.0, vs0_ = 0.0;
  // The modal form's coefficients (C.modal), paired by part for the evaluation: (P, i w P) and
  // (Q, lambda Q), the coefficients of x - x_eq and of v.
  V2 PPv_re_{0, 0}, PPv_im_{0, 0}, QQv_re_{0, 0}, QQv_im_{0, 0};
};

// One airborne segment with the actuator running: ballistic plus the actuator's reaction.
class AirSegment {
 public:
  AirSegment(const Model& M, double t0, State s0)
      : M_(M), t0_(t0), x0_(s0.x), v0_(s0.v) {
    const Cx e0 = expi(M.w * t0 + M.phi);  // the forcing angle at the start, once
    s0_ = e0.im;
    c0_ = e0.re;
  }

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

// Derivatives d[k] = x^(k) (d[0] = x - x_eq on the ground) at a point, for k < kJet, and bounds
// D[k] on them over the coming step; the actuator's x_a^(k) (xa), bounded by GroundConstants::awk.
struct Jet {
  double d[kJet], D[kJet], xa[kJet];

  // P_def = m_p x'' x' + m_a x_A'' x_A' (x_A = x + x_a) and its derivatives P[n] = P_def^(n),
  // n < kPower, exact at the point (Leibniz, written out).
  void power(const Model& M, double P[kPower]) const {
    // The m_p and m_a terms are the same products of x's and of x_A's derivatives: lane 0 and
    // lane 1 of one pair z[k] = (x^(k), x_A^(k)), so that each product serves both (the same
    // operations in the same order as the scalar form, so the same bits).
    V2 z[kPower + 2];
    for (int k = 1; k < kPower + 2; ++k) z[k] = V2{d[k], d[k] + xa[k]};
    const V2 m = {M.m_p, M.m_a};
    const V2 p[kPower] = {z[2] * z[1], z[3] * z[1] + z[2] * z[2], z[4] * z[1] + 3.0 * z[3] * z[2],
                          z[5] * z[1] + 4.0 * z[4] * z[2] + 3.0 * z[3] * z[3],
                          z[6] * z[1] + 5.0 * z[5] * z[2] + 10.0 * z[4] * z[3]};
    for (int n = 0; n < kPower; ++n) {
      const V2 q = m * p[n];
      P[n] = q[0] + q[1];
    }
  }
  // A bound on |P_def^(kPower)| over the step, from D for x and D + A w^k for x_A (power_bound).
  double power_bound(const Model& M, const GroundConstants& C) const;
};

// A bound on |P_def^(kPower)| from bounds X on |x^(k)| and E on |x_A^(k)|: Leibniz on the factors
// of m_p x'' x' + m_a x_A'' x_A'.
inline double power_bound(const Model& M, const double X[kJet], const double E[kJet]) {
  return M.m_p * (X[7] * X[1] + 6.0 * X[6] * X[2] + 15.0 * X[5] * X[3] + 10.0 * X[4] * X[4]) +
         M.m_a * (E[7] * E[1] + 6.0 * E[6] * E[2] + 15.0 * E[5] * E[3] + 10.0 * E[4] * E[4]);
}

inline double Jet::power_bound(const Model& M, const GroundConstants& C) const {
  double E[kJet];
  for (int k = 1; k < kJet; ++k) E[k] = D[k] + C.awk[k];
  return exact::power_bound(M, D, E);
}

// Bounds on |x^(k)| (D) and |x_A^(k)| (DA), k < kJet, over all of a running ground segment, from
// its modal form (zeta < 1): u = x - x_eq = T + Im[X e^{i theta}] with the transient T =
// Re[a e^{lambda tau}] never growing (|lambda| = w0), so |u^(k)| <= |a| w0^k + |X| w^k; and
// x_A - x_eq = T + Im[(X + A) e^{i theta}], the same with |X + A|. Unlike Gronwall's they do not
// grow with the horizon, and |X + A| is far below |X| + A where x and x_a move against each other,
// as they do on the ground. Infinite where the modal form does not apply (zeta >= 1, resonance).
struct ModalBounds {
  double D[kJet], DA[kJet];
};
inline ModalBounds modal_bounds(const GroundConstants& C, const Point& p) {
  ModalBounds b;
  double amp = kInf, X = kInf, XA = kInf;
  if (C.regime == Regime::light || C.regime == Regime::under) {
    const Cx Xe = C.X * Cx{p.c, p.s};  // X e^{i theta} at the start
    const double T0 = p.x - C.x_eq - Xe.im, T1 = p.v - C.w * Xe.re;
    // Moduli by sqrt rather than hypot (a library call): an overflow only makes a bound infinite.
    const double T1s = (T1 + C.sigma * T0) / C.wd, XAre = C.X.re + C.A;
    amp = std::sqrt(T0 * T0 + T1s * T1s);
    X = std::sqrt(C.X.re * C.X.re + C.X.im * C.X.im);
    XA = std::sqrt(XAre * XAre + C.X.im * C.X.im);
  }
  for (int k = 0; k < kJet; ++k) {
    b.D[k] = amp * C.w0k[k] + X * C.wk[k];
    b.DA[k] = amp * C.w0k[k] + XA * C.wk[k];
    if (!(b.D[k] < kInf)) b.D[k] = kInf;  // NaN (undamped resonance) proves nothing
    if (!(b.DA[k] < kInf)) b.DA[k] = kInf;
  }
  return b;
}

// Ground derivatives while running: Eq. 1 differentiated, d[k+2] = F w^k sin(theta + k pi/2)
// - 2 sigma d[k+1] - w0^2 d[k]; and the actuator's, x_a^(k) = A w^k sin(theta + k pi/2).
// Orders k < n (kJet for Gronwall's bounds, whose norms reach x^(kJet - 1); kPower + 2 is all that
// P_def's jet and the Taylor models read, enough where the modal bounds stand in for Gronwall's).
template <int n = kJet>
inline void ground_derivatives(const GroundConstants& C, const Point& p, Jet& j) {
  static_assert(n >= kPower + 2 && n <= kJet, "P_def's jet reads x^(kPower + 1)");
  const double sk[4] = {p.s, p.c, -p.s, -p.c};
  j.d[0] = p.x - C.x_eq;
  j.d[1] = p.v;
  for (int k = 0; k + 2 < n; ++k) j.d[k + 2] = C.fwk[k] * sk[k % 4] - 2.0 * C.sigma * j.d[k + 1] - C.w0sq * j.d[k];
  for (int k = 0; k < n; ++k) j.xa[k] = C.awk[k] * sk[k % 4];
}
// The orders a segment's steps need: fewer where its modal bounds hold.
inline void ground_derivatives(const GroundConstants& C, const Point& p, Jet& j, bool modal) {
  if (modal) ground_derivatives<kPower + 2>(C, p, j);
  else ground_derivatives(C, p, j);
}

// Bounds on |x^(k)| over [t, t + H] by Gronwall: the pair Y_k = (w0 d[k], d[k+1]) obeys
// Y_k' = S Y_k + (0, forcing^(k)) with S dissipative (Y.S Y = -2 sigma d[k+1]^2 <= 0), so
// |Y_k(s)| <= |Y_k(t)| + F w^k H for any damping, resonance included.
// The norms |Y_k(t)| come first (ground_norms) so that the bounds for several horizons cost a
// few products each.
constexpr int kNorms = kJet - 1;
inline void ground_norms(const GroundConstants& C, const Jet& j, double Y[kNorms]) {
  for (int k = 0; k < kNorms; ++k) Y[k] = std::sqrt(C.w0sq * j.d[k] * j.d[k] + j.d[k + 1] * j.d[k + 1]);
}
inline void ground_bounds(const GroundConstants& C, const double Y[kNorms], double H, Jet& j) {
  double N[kNorms];
  for (int k = 0; k < kNorms; ++k) N[k] = Y[k] + C.fwk[k] * H;
  j.D[0] = N[0] * C.inv_w0;
  for (int k = 1; k < kNorms; ++k) j.D[k] = fmin_(N[k - 1], N[k] * C.inv_w0);
  j.D[kNorms] = N[kNorms - 1];
}
inline void ground_bounds(const GroundConstants& C, double H, Jet& j) {
  double Y[kNorms];
  ground_norms(C, j, Y);
  ground_bounds(C, Y, H, j);
}

// The extrema of a free ground segment: v = 0 at tau = first + n * period (period infinite
// when there is at most one, for zeta >= 1).
struct VelocityZeros {
  double first = kInf, period = kInf;
};

/// The velocity zeros of the free segment from u0 = x0 - x_eq, v0.
VelocityZeros velocity_zeros(const GroundConstants& C, double u0, double v0);

}  // namespace liftoff::detail::exact
