// The exact method's closed forms for the ppoly family: x_a a polynomial of degree <= 5 on each
// piece (the Form of exact_wave_case.hpp).
//
// Ground: on a piece the forcing -(m_a/m) x_a'' is a polynomial f of degree <= 3 in s = t - t_i,
// and u'' + 2 sigma u' + w0^2 u = f has the polynomial particular solution p of the same degree,
// by back-substitution from the top coefficient: p_m = (f_m - 2 sigma (m + 1) p_{m+1} - (m + 2)
// (m + 1) p_{m+2}) / w0^2 (w0 > 0: no resonance). p^(n) = 0 for n > 3, so the modal bound on
// |x^(6)| is the free oscillation's alone.
//
// Air: x = x_cm - (m_a/m) x_a is a polynomial of degree <= 5 on the piece, x_a's Taylor expansion
// about the segment's start giving x_a(t) - x_a(t0) - x_a'(t0) tau = sum_{j >= 2} c_j tau^j with
// no cancellation; v^(6) = -(m_a/m) x_a^(7) = 0, so v's Taylor model is v itself and the steps'
// root isolation is exact.
//
// Bounds of a polynomial's derivatives over [t0, t1]: from its Taylor coefficients c_j at the
// midpoint, |q^(n)| <= sum_{j >= n} |c_j| j! / (j - n)! L^{j - n}, L the half-width.

#include <cmath>

#include "exact/exact_wave.hpp"
#include "exact/exact_wave_case.hpp"
#include "exact/exact_wave_power.hpp"

namespace liftoff::detail::exact {

namespace {

constexpr int kCoef = PiecewisePolynomial::max_degree + 1;  // coefficients of a piece, degree <= 5
constexpr double kFactorial[kXaBound] = {1, 1, 2, 6, 24, 120, 720, 5040, 40320};

// Taylor coefficients at s of the polynomial sum_j c[j] s^j of degree < kCoef (repeated Horner).
inline void taylor_at(const double c[kCoef], double s, double out[kCoef]) {
  for (int j = 0; j < kCoef; ++j) out[j] = c[j];
  for (int j = 0; j < kCoef; ++j)
    for (int i = kCoef - 2; i >= j; --i) out[i] += s * out[i + 1];
}

// j! / (j - n)!, the factor of c_j in the n-th derivative of c_j s^j.
struct Falling {
  double f[kCoef][kCoef] = {};
  constexpr Falling() {
    for (int j = 0; j < kCoef; ++j) {
      double v = 1.0;
      for (int n = 0; n <= j; ++n) {
        f[j][n] = v;
        v *= double(j - n);
      }
    }
  }
};
constexpr Falling kFalling{};

// Bounds on |q^(n)| over [m - L, m + L], n < N, from q's Taylor coefficients tm at m (0 above the
// degree).
inline void derivative_bounds(const double tm[kCoef], double L, double* out, int N) {
  double a[kCoef];
  for (int j = 0; j < kCoef; ++j) a[j] = std::fabs(tm[j]);
  for (int n = 0; n < N; ++n) {
    double b = 0.0;
    if (n < kCoef) {
      // sum_{j >= n} |tm_j| j! / (j - n)! L^(j - n), by Horner in L from the top.
      for (int j = kCoef - 1; j >= n; --j) b = b * L + a[j] * kFalling.f[j][n];
    }
    out[n] = b;
  }
}

class PolyForm {
 public:
  // A segment's piece: its start t_i, x_a's coefficients in s = t - t_i, the ground's particular
  // solution p (degree <= 3, in s) and x_a's Taylor coefficients at the segment's start.
  struct Seg {
    double tp;
    double a[kCoef];
    double p[kCoef];
    double xt[kCoef];
  };

  PolyForm(const Model& M, const GroundConstants& C)
      : pp_(std::get<PiecewisePolynomial>(M.wave->parameters())), C_(C), ma_m_(M.ma_m),
        ground_cap_(0.25 * kTwoPi / C.w0) {
    deg_ = int(pp_.coefficients.size()) - 1;
  }

  int pieces() const { return pp_.pieces(); }
  double piece_start(int i) const { return pp_.breakpoints[std::size_t(i)]; }
  double piece_end(int i) const { return pp_.breakpoints[std::size_t(i) + 1]; }
  double period() const { return kInf; }
  // A quarter of the spring's period on the ground; in the air v's Taylor model is exact, so a
  // step may cover the piece.
  double ground_cap(int) const { return ground_cap_; }
  double air_cap(int) const { return kInf; }

  void ground_start(Seg& s, int piece, double t0, double& uf0, double& vf0) const {
    load(s, piece, t0);
    // f = -(m_a/m) x_a'' in s, then p by back-substitution.
    double f[kCoef] = {};
    for (int m = 0; m + 2 < kCoef; ++m) f[m] = -ma_m_ * double((m + 2) * (m + 1)) * s.a[m + 2];
    for (int m = 0; m < kCoef; ++m) s.p[m] = 0.0;
    const double inv_w0sq = 1.0 / C_.w0sq;
    for (int m = kCoef - 3; m >= 0; --m) {
      const double next = m + 1 < kCoef ? s.p[m + 1] : 0.0, next2 = m + 2 < kCoef ? s.p[m + 2] : 0.0;
      s.p[m] = (f[m] - 2.0 * C_.sigma * double(m + 1) * next - double((m + 2) * (m + 1)) * next2) * inv_w0sq;
    }
    const double s0 = t0 - s.tp;
    poly2(s.p, s0, uf0, vf0);
  }

  // No angle: the forced response is a polynomial.
  double drive_rate() const { return 0.0; }

  template <int N>
  void ground_forced(const Seg& s, double t, double, Cx, Cx, double& uf, double& vf, double xa[]) const {
    const double sv = t - s.tp;
    poly2(s.p, sv, uf, vf);
    xa_from(s.a, sv, xa, N);
  }

  bool forced_bounds(const Seg& s, double t0, double t1, double F[kJet], double FA[kJet]) const {
    const double mid = 0.5 * (t0 + t1) - s.tp, L = 0.5 * (t1 - t0);
    double q[kCoef], tm[kCoef];
    taylor_at(s.p, mid, tm);
    derivative_bounds(tm, L, F, kJet);
    for (int j = 0; j < kCoef; ++j) q[j] = s.p[j] + s.a[j];
    taylor_at(q, mid, tm);
    derivative_bounds(tm, L, FA, kJet);
    return true;
  }

  void air_start(Seg& s, int piece, double t0) const { load(s, piece, t0); }

  template <int N>
  void air_increments(const Seg& s, double, double tau, double& dx, double& dv, double xa[]) const {
    const double* c = s.xt;
    dx = tau * tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5])));
    dv = tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
    xa_from(c, tau, xa, N);
  }

  // x_a^(k)(t), k < kJet (the peak_power search's evaluation).
  template <int N>
  void xa_at(const Seg& s, double t, double, double xa[]) const {
    xa_from(s.a, t - s.tp, xa, N);
  }

  void xa_start(const Seg& s, double xa[kJet]) const { values(s.xt, xa); }

  void xa_bounds(const Seg& s, double t0, double t1, double B[kXaBound]) const {
    double tm[kCoef];
    taylor_at(s.a, 0.5 * (t0 + t1) - s.tp, tm);
    derivative_bounds(tm, 0.5 * (t1 - t0), B, kXaBound);
  }

 private:
  // The piece's coefficients (scipy's c[j][i] multiplies s^(degree - j)) and x_a's Taylor
  // coefficients at t0.
  void load(Seg& s, int piece, double t0) const {
    s.tp = pp_.breakpoints[std::size_t(piece)];
    for (int m = 0; m < kCoef; ++m) s.a[m] = m <= deg_ ? pp_.coefficients[std::size_t(deg_ - m)][std::size_t(piece)] : 0.0;
    taylor_at(s.a, t0 - s.tp, s.xt);
  }
  // x_a^(n)(s), n < N, of the polynomial with coefficients c: the Taylor shift's first N (the
  // higher ones are not formed).
  static void xa_from(const double c[kCoef], double s, double xa[], int N) {
    double out[kCoef];
    for (int j = 0; j < kCoef; ++j) out[j] = c[j];
    const int top = N < kCoef ? N : kCoef;
    for (int j = 0; j < top; ++j)
      for (int i = kCoef - 2; i >= j; --i) out[i] += s * out[i + 1];
    for (int n = 0; n < N; ++n) xa[n] = n < kCoef ? kFactorial[n] * out[n] : 0.0;
  }
  // x_a^(n) = n! c_n from Taylor coefficients, n < kJet (0 above the degree).
  static void values(const double c[kCoef], double xa[kJet]) {
    for (int n = 0; n < kJet; ++n) xa[n] = n < kCoef ? kFactorial[n] * c[n] : 0.0;
  }
  // A polynomial and its derivative at s (Horner).
  static void poly2(const double c[kCoef], double s, double& value, double& slope) {
    value = c[kCoef - 1];
    slope = 0.0;
    for (int j = kCoef - 2; j >= 0; --j) {
      slope = slope * s + value;
      value = value * s + c[j];
    }
  }

  const PiecewisePolynomial& pp_;
  const GroundConstants& C_;
  double ma_m_, ground_cap_;
  int deg_ = 0;
};

}  // namespace

void run_exact_ppoly(const Model& model, const SolverOptions& options, JumpResult& out) {
  run_wave_case<PolyForm>(model, options, out);
}

double peak_p_def_com_ppoly(const Model& model) { return wave_peak_p_def_com<PolyForm>(model); }

}  // namespace liftoff::detail::exact
