// The exact method's closed forms for the harmonics family, x_a = offset + sum_k A_k sin(theta_k),
// theta_k = k w t + phi_k (the Form of exact_wave_case.hpp).
//
// Ground: the forcing -(m_a/m) x_a'' = sum_k F_k sin(theta_k), F_k = (m_a/m) A_k (k w)^2, so the
// forced response is a sum over the terms. A term away from resonance takes its steady state
// Im[X_k e^{i theta_k}], X_k = F_k / (w0^2 - (k w)^2 + 2 i sigma k w), as the sine's modal form. In
// the light regime (zeta < 1/2) a term with |i k w - lambda| < w0 / 10 takes instead its response
// from rest at the segment's start, the sine's divided differences (GroundSegment::forced_light),
// where the steady state and the transient would grow as 1 / |i k w - lambda| and cancel; exact
// resonance without damping (the t sin t solution) included.
//
// Bounds: |x_a^(n)| <= sum |A_k| (k w)^n at all times; where every term is in steady state,
// |u_f^(n)| <= sum |X_k| (k w)^n and |(u_f + x_a)^(n)| <= sum |X_k + A_k| (k w)^n, at all times.
//
// Air: x_a(t) - x_a(t0) - x_a'(t0) tau term by term by angle addition about theta_k(t0), with
// 1 - cos and sin - angle formed without cancellation (as AirSegment::at), so that a restart at
// x = 0 does not see x_a's round-off as motion.

#include <cmath>

#include "exact/exact_wave.hpp"
#include "exact/exact_wave_case.hpp"
#include "exact/exact_wave_power.hpp"

namespace liftoff::detail::exact {

namespace {

class HarmonicsForm {
 public:
  static constexpr int kMax = int(Harmonics::max_terms);

  // A segment's start angles e^{i theta_k(t0)} and, on the ground, the steady states there P_k =
  // X_k e^{i theta_k(t0)}.
  struct Seg {
    Cx e0[kMax];
    Cx P[kMax];
  };

  HarmonicsForm(const Model& M, const GroundConstants& C) {
    const Harmonics& h = std::get<Harmonics>(M.wave->parameters());
    K_ = int(h.amplitudes.size());
    T_ = M.T;
    period_ = h.period();
    offset_ = h.offset;
    const double w = 2.0 * M_PI * h.frequency;
    for (int n = 0; n < kXaBound; ++n) XB_[n] = 0.0;
    for (int n = 0; n < kJet; ++n) Fb_[n] = FAb_[n] = 0.0;
    any_dd_ = false;
    double num = 0.0, den = 0.0;
    const bool light = C.regime == Regime::light;
    for (int k = 0; k < K_; ++k) {
      const double kw = double(k + 1) * w, A = h.amplitudes[std::size_t(k)];
      kw_[k] = kw;
      phi_[k] = h.phases[std::size_t(k)];
      Fk_[k] = M.ma_m * A * kw * kw;
      double p = A;
      for (int n = 0; n < kJet; ++n, p *= kw) ap_[k][n] = p;
      for (int i = 0; i < kJet / 2; ++i) ap2_[k][i] = V2{ap_[k][2 * i], ap_[k][2 * i + 1]};
      p = std::fabs(A);
      for (int n = 0; n < kXaBound; ++n, p *= kw) XB_[n] += p;
      X_[k] = Fk_[k] * inverse(Cx{C.w0sq - kw * kw, 2.0 * C.sigma * kw});
      dd_[k] = false;
      if (light) {
        const Cx d1{C.sigma, kw - C.wd};  // i k w - lambda
        dd_[k] = std::sqrt(d1.re * d1.re + d1.im * d1.im) < 0.1 * C.w0;
        if (dd_[k]) {
          d1_[k] = d1;
          inv_d1_[k] = (d1.re != 0.0 || d1.im != 0.0) ? inverse(d1) : Cx{0.0, 0.0};
          inv_d2_[k] = inverse(Cx{C.sigma, kw + C.wd});  // i k w - conj(lambda): never small
          any_dd_ = true;
        }
      }
      const double X = std::sqrt(X_[k].re * X_[k].re + X_[k].im * X_[k].im);
      const double XAre = X_[k].re + A, XA = std::sqrt(XAre * XAre + X_[k].im * X_[k].im);
      p = 1.0;
      for (int n = 0; n < kJet; ++n, p *= kw) {
        Fb_[n] += X * p;
        FAb_[n] += XA * p;
      }
      num += std::fabs(A) * double(k + 1) * double(k + 1);
      den += std::fabs(A) * double(k + 1);
    }
    if (light) {
      lam_ = Cx{-C.sigma, C.wd};
      inv_2iwd_ = inverse(Cx{0.0, 2.0 * C.wd});
    }
    // The steps' cap: a quarter of the faster period, the spring's or the velocity-weighted
    // drive's (f sum |A_k| k^2 / sum |A_k| k, the frequency of the terms that carry x_a'): about
    // the reach of the degree-5 Taylor models, as the sine's quarter period.
    const double wv = den > 0.0 ? w * num / den : w;
    ground_cap_ = 0.25 * kTwoPi / fmax_(wv, C.w0);
    air_cap_ = 0.25 * kTwoPi / wv;
    if (!(air_cap_ > 0.0)) air_cap_ = kInf;  // an overflowing frequency: the bounds end the case
  }

  int pieces() const { return 1; }
  double piece_start(int) const { return 0.0; }
  double piece_end(int) const { return T_; }
  double period() const { return period_; }
  double ground_cap(int) const { return ground_cap_; }
  double air_cap(int) const { return air_cap_; }

  void ground_start(Seg& s, int, double t0, double& uf0, double& vf0) const {
    uf0 = vf0 = 0.0;
    for (int k = 0; k < K_; ++k) {
      s.e0[k] = expi(kw_[k] * t0 + phi_[k]);
      if (dd_[k]) continue;  // a response from rest: 0 at t0
      s.P[k] = X_[k] * s.e0[k];
      uf0 += s.P[k].im;
      vf0 += kw_[k] * s.P[k].re;
    }
  }

  // The base angular rate w: ground_forced's e1 = e^{i w tau}.
  double drive_rate() const { return kw_[0]; }

  template <int N>
  void ground_forced(const Seg& s, double, double tau, Cx el, Cx e1, double& uf, double& vf, double xa[]) const {
    // e^{i k w tau} by powers of e1 = e^{i w tau}: k ulps at most for k <= 32.
    Cx E{1.0, 0.0};
    uf = vf = 0.0;
    XaSum<N> sum;
    for (int k = 0; k < K_; ++k) {
      E = E * e1;
      if (!dd_[k]) {
        const Cx U = s.P[k] * E;
        uf += U.im;
        vf += kw_[k] * U.re;
      } else {
        // F_k Im[e^{i theta_k(t0)} G], G the second divided difference of e^{z tau} over
        // {i k w, lambda, conj(lambda)} (GroundSegment::forced_light).
        const Cx z = tau * d1_[k];
        const Cx D1 = (z.re * z.re + z.im * z.im < 0.25) ? el * (tau * phi1(z)) : (E - el) * inv_d1_[k];
        const Cx D2 = (E - conj(el)) * inv_d2_[k];
        const Cx G = (D1 - D2) * inv_2iwd_;
        const Cx Gp = (lam_ * D1 - conj(lam_) * D2) * inv_2iwd_;
        uf += Fk_[k] * im_mul(s.e0[k], G);
        vf += Fk_[k] * im_mul(s.e0[k], Gp);
      }
      sum.add(ap2_[k], s.e0[k] * E);
    }
    sum.store(offset_, xa);
  }

  bool forced_bounds(const Seg&, double, double, double F[kJet], double FA[kJet]) const {
    if (any_dd_) return false;
    for (int n = 0; n < kJet; ++n) {
      F[n] = Fb_[n];
      FA[n] = FAb_[n];
    }
    return true;
  }

  void air_start(Seg& s, int, double t0) const {
    for (int k = 0; k < K_; ++k) s.e0[k] = expi(kw_[k] * t0 + phi_[k]);
  }

  template <int N>
  void air_increments(const Seg& s, double, double tau, double& dx, double& dv, double xa[]) const {
    // Half angles by powers of e^{i w tau / 2}: 1 - cos = 2 sin^2, sin = 2 sin cos of the half.
    const Cx h1 = expi(0.5 * kw_[0] * tau);
    Cx H{1.0, 0.0};
    dx = dv = 0.0;
    XaSum<N> sum;
    for (int k = 0; k < K_; ++k) {
      H = H * h1;
      const double sh = H.im, ch = H.re, a = kw_[k] * tau;
      const double omc = 2.0 * sh * sh, sn = 2.0 * sh * ch;
      double sm = sn - a;  // sin(a) - a
      if (std::fabs(a) < 0.5) {
        const double a2 = a * a;
        sm = -a * a2 / 6.0 *
             (1.0 - a2 / 20.0 * (1.0 - a2 / 42.0 * (1.0 - a2 / 72.0 * (1.0 - a2 / 110.0 * (1.0 - a2 / 156.0)))));
      }
      const double s0 = s.e0[k].im, c0 = s.e0[k].re, A = ap_[k][0];
      dx += A * (-s0 * omc + c0 * sm);
      dv += A * kw_[k] * (-c0 * omc - s0 * sn);
      sum.add(ap2_[k], Cx{c0 * (1.0 - omc) - s0 * sn, s0 * (1.0 - omc) + c0 * sn});
    }
    sum.store(offset_, xa);
  }

  // x_a^(k)(t), k < kJet, from the segment's start angles (the peak_power search's evaluation).
  template <int N>
  void xa_at(const Seg& s, double, double tau, double xa[]) const {
    const Cx e1 = expi(kw_[0] * tau);
    Cx E{1.0, 0.0};
    XaSum<N> sum;
    for (int k = 0; k < K_; ++k) {
      E = E * e1;
      sum.add(ap2_[k], s.e0[k] * E);
    }
    sum.store(offset_, xa);
  }

  void xa_start(const Seg& s, double xa[kJet]) const {
    XaSum<kJet> sum;
    for (int k = 0; k < K_; ++k) sum.add(ap2_[k], s.e0[k]);
    sum.store(offset_, xa);
  }

  void xa_bounds(const Seg&, double, double, double B[kXaBound]) const {
    for (int n = 0; n < kXaBound; ++n) B[n] = XB_[n];
  }

 private:
  // x_a^(n) = sum_k A_k (k w)^n sin(theta_k + n pi / 2), n < N, accumulated in pairs (n, n + 1) held
  // in registers, from e^{i theta_k}: (sin, cos) times (A (kw)^n, A (kw)^(n+1)), signs + + - - + + - -.
  template <int N>
  struct XaSum {
    static_assert(N % 2 == 0 && N <= kJet, "x_a^(0..N-1) in pairs");
    V2 p[N / 2] = {};
    void add(const V2* a, Cx e) {
      const V2 sc = {e.im, e.re};
      for (int i = 0; i < N / 2; ++i) {
        if (i % 2 == 0) p[i] += a[i] * sc;
        else p[i] -= a[i] * sc;
      }
    }
    void store(double offset, double xa[]) const {
      for (int i = 0; i < N / 2; ++i) {
        xa[2 * i] = p[i][0];
        xa[2 * i + 1] = p[i][1];
      }
      xa[0] += offset;
    }
  };

  int K_ = 0;
  double T_ = 0.0, period_ = kInf, offset_ = 0.0, ground_cap_ = kInf, air_cap_ = kInf;
  double kw_[kMax], phi_[kMax], Fk_[kMax], ap_[kMax][kJet];
  V2 ap2_[kMax][kJet / 2];  // (ap_[k][2i], ap_[k][2i+1])
  Cx X_[kMax];
  bool dd_[kMax];
  bool any_dd_ = false;
  Cx d1_[kMax], inv_d1_[kMax], inv_d2_[kMax];
  Cx lam_{0.0, 0.0}, inv_2iwd_{0.0, 0.0};
  double XB_[kXaBound], Fb_[kJet], FAb_[kJet];
};

}  // namespace

void run_exact_harmonics(const Model& model, const SolverOptions& options, JumpResult& out) {
  run_wave_case<HarmonicsForm>(model, options, out);
}

double peak_p_def_com_harmonics(const Model& model) { return wave_peak_p_def_com<HarmonicsForm>(model); }

}  // namespace liftoff::detail::exact
