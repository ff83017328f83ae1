#include "simulate/motor.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace liftoff::detail {

namespace {

constexpr int kMaxOrder = 16;
// Subintervals per stretch beyond which the meter gives up (NaN works): about 1e6 periods of
// the stretch's fastest rate, far past what max_steps lets either solver integrate (its budget
// of evaluations, a multiple of max_steps, usually ends it sooner).
constexpr double kMaxSubintervals = 1e6;

// Gauss-Lobatto rules for n = 2..kMaxOrder points on [-1, 1]: the two ends and the n - 2 roots
// of P'_{n-1} (ascending, by Newton's method on the Legendre recurrence), once per process. The
// ends are shared by neighbouring subintervals, so n points cost n - 1 evaluations.
struct Rule {
  double x[kMaxOrder], w[kMaxOrder];
};
const std::array<Rule, kMaxOrder + 1>& rules() {
  static const std::array<Rule, kMaxOrder + 1> table = [] {
    std::array<Rule, kMaxOrder + 1> r{};
    for (int n = 2; n <= kMaxOrder; ++n) {
      const int m = n - 1;
      const auto legendre = [m](double z, double& pm, double& dpm, double& d2pm) {
        double p0 = 1.0, p1 = z;  // P_0, P_1, then up to P_m
        for (int k = 2; k <= m; ++k) {
          const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        if (m == 1) p0 = 1.0;
        pm = p1;
        dpm = m * (z * p1 - p0) / (z * z - 1.0);
        d2pm = (2.0 * z * dpm - m * (m + 1.0) * p1) / (1.0 - z * z);
      };
      r[n].x[0] = -1.0;
      r[n].x[m] = 1.0;
      r[n].w[0] = r[n].w[m] = 2.0 / (m * (m + 1.0));
      for (int i = 1; i < m; ++i) {
        double z = -std::cos(M_PI * i / m), pm = 0.0, dpm = 0.0, d2pm = 1.0;
        for (int it = 0; it < 100; ++it) {
          legendre(z, pm, dpm, d2pm);
          const double dz = dpm / d2pm;
          z -= dz;
          if (std::fabs(dz) < 1e-17) break;
        }
        legendre(z, pm, dpm, d2pm);
        r[n].x[i] = z;
        r[n].w[i] = 2.0 / (m * (m + 1.0) * pm * pm);
      }
    }
    return r;
  }();
  return table;
}

// The widest z = h w of a subinterval that n Lobatto points integrate e^{i w t} over to relative
// error tol: the rule's error constant n (n-1)^3 ((n-2)!)^4 / ((2n-1) ((2n-2)!)^3) times
// z^(2n-2). Kept per thread for the last tolerance asked (a solver's is fixed).
// log(m!) by its sum (std::lgamma writes the global signgam: a data race between sweep threads).
double log_factorial(int m) {
  double s = 0.0;
  for (int k = 2; k <= m; ++k) s += std::log(double(k));
  return s;
}

const double* reach(double tol) {
  thread_local double cached_tol = -1.0;
  thread_local double z[kMaxOrder + 1];
  if (tol != cached_tol) {
    for (int n = 2; n <= kMaxOrder; ++n) {
      const double log_c = std::log(double(n)) + 3.0 * std::log(n - 1.0) + 4.0 * log_factorial(n - 2) -
                           std::log(2.0 * n - 1.0) - 3.0 * log_factorial(2 * n - 2);
      z[n] = std::exp((std::log(tol) - log_c) / (2.0 * n - 2.0));
    }
    cached_tol = tol;
  }
  return z;
}

// Whether a and b have strictly opposite signs.
inline bool opposite(double a, double b) { return (a > 0.0 && b < 0.0) || (a < 0.0 && b > 0.0); }

}  // namespace

MotorMeter::MotorMeter(const Model& M, double rel_tol, long budget)
    // A tolerance below round-off would only add points (and, for an absurd CVODE rtol such as
    // 1e-200, billions of them).
    : M_(M), mu_(M.m_a * M.m_p / M.m), tol_(std::fmax(rel_tol, 1e-17)), budget_(budget) {
  // P_m = F_m x_a': x_a' varies at the waveform's fastest rate, F_m on the ground also at the
  // spring's (its poles' modulus, the faster pole when overdamped), so their product at the sum.
  const double w_wave = M.wave ? 2.0 * M_PI / M.wave->time_scale() : M.w;
  const double sigma = 0.5 * M.c_m, w0 = std::sqrt(M.k_m);
  const double w_ground = std::fmax(w0, sigma + std::sqrt(std::fmax(sigma * sigma - w0 * w0, 0.0)));
  rate_ground_ = w_wave + std::fmax(w_wave, std::fmax(w_ground, M.ground_rate));
  rate_air_ = 2.0 * w_wave;
}

Derivatives MotorMeter::actuator(double t, int first, int last) const {
  if (M_.wave) {
    const int p = last > first ? std::clamp(M_.wave->piece_at(t), first, last) : first;
    return M_.wave->at(t, p);
  }
  const exact::Cx e = exact::expi(M_.w * t + M_.phi);
  return M_.sine_at(e.im, e.re);
}

MotorPoint MotorMeter::at(double t, State s, bool ground, const Derivatives& d) const {
  // F_m = m_a (x'' + x_a'' + g): on the ground m_a ((m_p/m) x_a'' - (k x + c x')/m), in the air
  // mu x_a''; its rate follows from x''' = d/dt of Eq. 1.
  const Model& M = M_;
  double F, dF;
  if (ground) {
    const double a = M.accel_of(s.x, s.v, Phase{true, true}, d.a);
    // The spring's stretch and its rate from its base (at rest at 0 on rigid ground).
    const double dx = s.x - M.base_x, dv = s.v - M.base_v, da = a - M.base_a;
    F = M.m_a * ((1.0 - M.ma_m) * d.a - (M.k * dx + M.c * dv) / M.m);
    dF = M.m_a * ((1.0 - M.ma_m) * d.j - (M.k * dv + M.c * da) / M.m);
  } else {
    F = mu_ * d.a;
    dF = mu_ * d.j;
  }
  return MotorPoint{t, F, dF, F * d.v, dF * d.v + F * d.a, d.v, d.a};
}

void MotorMeter::candidate(const MotorPoint& p) {
  any_ = true;
  peak_force_ = std::fmax(peak_force_, std::fabs(p.F));
  peak_power_ = std::fmax(peak_power_, p.P);
}

void MotorMeter::extremum(const MotorPoint& a, const MotorPoint& b, double MotorPoint::*value, double MotorPoint::*rate,
                          FunctionRef point) {
  // The root of the rate between a and b, where it changes sign, by the Illinois variant of
  // regula falsi (superlinear, and it keeps the bracket), until the quadratic deficit rate^2 /
  // (2 |curvature|), the most the value can still rise, is below round-off. Every point
  // evaluated is a candidate.
  double lo = a.t, hi = b.t, glo = a.*rate, ghi = b.*rate;
  int side = 0;
  for (int i = 0; i < 60 && hi - lo > 4e-16 * std::fabs(hi); ++i) {
    double t = (lo * ghi - hi * glo) / (ghi - glo);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    const MotorPoint q = point(t);
    candidate(q);
    const double g = q.*rate, curvature = std::fabs((ghi - glo) / (hi - lo));
    if (g == 0.0 || g * g <= 2e-16 * curvature * std::fabs(q.*value)) return;
    if ((g > 0.0) == (ghi > 0.0)) {
      hi = t;
      ghi = g;
      if (side == 1) glo *= 0.5;
      side = 1;
    } else {
      lo = t;
      glo = g;
      if (side == -1) ghi *= 0.5;
      side = -1;
    }
  }
}

double MotorMeter::factor_root(const MotorPoint& a, const MotorPoint& b, double MotorPoint::*value,
                               double MotorPoint::*rate, FunctionRef point) {
  // The root of a factor of P_m (F_m or x_a') between a and b, where it changes sign: Newton's
  // method on its rate from the secant point, bisection when a step leaves the bracket, until a
  // step is below 1e-7 of the interval (the root is then good to about 1e-14 of it, and the
  // integral of max(P_m, 0) to far below round-off).
  double lo = a.t, hi = b.t;
  const bool rising = a.*value < 0.0;
  double t = lo + (hi - lo) * (a.*value / (a.*value - b.*value));
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  const double tol = 1e-7 * (hi - lo);
  for (int i = 0; i < 60; ++i) {
    const MotorPoint q = point(t);
    const double g = q.*value;
    if (g == 0.0) return t;
    ((g < 0.0) == rising ? lo : hi) = t;
    double tn = t - g / q.*rate;
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    const bool done = std::fabs(tn - t) <= tol || hi - lo <= tol;
    t = tn;
    if (done) break;
  }
  return t;
}

void MotorMeter::interval(const MotorPoint& a, const MotorPoint& b, FunctionRef point) {
  // Between two neighbouring points (at most a fraction of a radian of the fastest rate apart),
  // an extremum of F_m or a maximum of P_m shows as a sign change of its rate: polish it there,
  // unless the tangents at the two ends (which bound a function of one curvature from the side
  // it bends to), with a 1% margin for the curvature's change, cannot reach the peak so far.
  const auto tangent_meet = [&](double fa, double da, double fb, double db) {
    const double den = da - db;
    if (!(den != 0.0)) return std::fmax(std::fabs(fa), std::fabs(fb));
    const double tm = (fb - fa + da * a.t - db * b.t) / den;
    return std::fabs(fa + da * (std::clamp(tm, a.t, b.t) - a.t));
  };
  if (((a.dF > 0.0 && b.dF < 0.0) || (a.dF < 0.0 && b.dF > 0.0)) &&
      1.01 * tangent_meet(a.F, a.dF, b.F, b.dF) > peak_force_)
    extremum(a, b, &MotorPoint::F, &MotorPoint::dF, point);
  if (a.dP > 0.0 && b.dP < 0.0 && 1.01 * tangent_meet(a.P, a.dP, b.P, b.dP) > peak_power_)
    extremum(a, b, &MotorPoint::P, &MotorPoint::dP, point);
}

double MotorMeter::lobatto(double u, double v, double rate, FunctionRef point) const {
  // The integral of P_m over [u, v] by the fewest Lobatto points that reach the tolerance there.
  const double* z = reach(tol_);
  int order = 3;
  while (order < kMaxOrder && z[order] < (v - u) * rate) ++order;
  const Rule& rule = rules()[order];
  const double mid = 0.5 * (u + v), half = 0.5 * (v - u);
  double s = 0.0;
  for (int k = 0; k < order; ++k) s += rule.w[k] * point(k == 0 ? u : k + 1 == order ? v : mid + half * rule.x[k]).P;
  return half * s;
}

double MotorMeter::positive_part(const MotorPoint* pts, int n, double sum, double rate, FunctionRef point) {
  // The integral of max(P_m, 0) over the subinterval pts[0..n-1] (its ends included, whose
  // integral of P_m is `sum`), where a factor of P_m = F_m x_a' changes sign between two
  // neighbours. The factors' roots are found one by one: each is smoother than the product,
  // whose two close roots (F_m and x_a' crossing 0 near each other) could hide a dip between two
  // points. Between the roots P_m keeps its sign: the positive runs are integrated, or, when the
  // negative ones are shorter, those, and taken from the whole.
  double cut[2 * kMaxOrder + 2];
  int nc = 0;
  cut[nc++] = pts[0].t;
  for (int i = 0; i + 1 < n; ++i) {
    const MotorPoint &a = pts[i], &b = pts[i + 1];
    double r[2];
    int nr = 0;
    if (opposite(a.F, b.F)) r[nr++] = factor_root(a, b, &MotorPoint::F, &MotorPoint::dF, point);
    if (opposite(a.u, b.u)) r[nr++] = factor_root(a, b, &MotorPoint::u, &MotorPoint::du, point);
    if (nr == 2 && r[1] < r[0]) std::swap(r[0], r[1]);
    for (int k = 0; k < nr; ++k) cut[nc++] = r[k];
  }
  cut[nc++] = pts[n - 1].t;
  // The sign of each run: from a point strictly inside it if there is one, else its midpoint.
  bool positive[2 * kMaxOrder + 2];
  double len_pos = 0.0, len_neg = 0.0;
  int j = 0;
  for (int k = 0; k + 1 < nc; ++k) {
    while (j < n && !(pts[j].t > cut[k])) ++j;
    const double P = j < n && pts[j].t < cut[k + 1] ? pts[j].P : point(0.5 * (cut[k] + cut[k + 1])).P;
    positive[k] = P > 0.0;
    (positive[k] ? len_pos : len_neg) += cut[k + 1] - cut[k];
  }
  const bool direct = len_pos <= len_neg;
  double part = 0.0;
  for (int k = 0; k + 1 < nc; ++k)
    if (positive[k] == direct && cut[k + 1] > cut[k]) part += lobatto(cut[k], cut[k + 1], rate, point);
  return direct ? part : sum - part;
}

void MotorMeter::integrate(double t0, double t1, bool ground, FunctionRef point) {
  if (!(t1 >= t0)) return;
  // A stretch that goes on from the last one (no event between: CVODE's steps) starts from its end.
  MotorPoint a = chained_ && last_.t == t0 && last_ground_ == ground ? last_ : point(t0);
  candidate(a);
  if (t1 == t0) return;
  const double* z = reach(tol_);
  const double rate = ground ? rate_ground_ : rate_air_;
  const double subs = std::ceil((t1 - t0) * rate / z[kMaxOrder]);
  if (!(subs <= kMaxSubintervals)) {
    work_ = positive_ = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const int n_sub = std::max(1, int(subs));
  if (evaluations_ + double(n_sub) * kMaxOrder > double(budget_)) {
    work_ = positive_ = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double h = (t1 - t0) / n_sub, zh = h * rate;
  int order = 3;  // at least one interior point
  while (order < kMaxOrder && z[order] < zh) ++order;
  const Rule& rule = rules()[order];
  MotorPoint pts[kMaxOrder];
  for (int k = 0; k < n_sub; ++k) {
    const double ta = t0 + k * h, tb = k + 1 == n_sub ? t1 : t0 + (k + 1) * h;
    const double mid = 0.5 * (ta + tb), half = 0.5 * (tb - ta);
    pts[0] = a;
    pts[order - 1] = point(tb);
    bool changes = false;  // a factor of P_m changes sign between two neighbours
    double sum = rule.w[0] * (a.P + pts[order - 1].P);
    for (int i = 1; i < order; ++i) {
      if (i + 1 < order) {
        pts[i] = point(mid + half * rule.x[i]);
        sum += rule.w[i] * pts[i].P;
      }
      changes |= opposite(pts[i - 1].F, pts[i].F) || opposite(pts[i - 1].u, pts[i].u);
    }
    sum *= half;
    work_ += sum;
    if (changes) positive_ += positive_part(pts, order, sum, rate, point);
    else if (pts[1].P > 0.0 || (pts[1].P == 0.0 && pts[order - 1].P > 0.0)) positive_ += sum;
    for (int i = 1; i < order; ++i) {
      candidate(pts[i]);
      interval(pts[i - 1], pts[i], point);
    }
    const MotorPoint& b = pts[order - 1];
    a = b;
  }
  last_ = a;
  last_ground_ = ground;
  chained_ = true;
}

void MotorMeter::impulse(double u_before, double u_after) {
  chained_ = false;
  const double w = 0.5 * mu_ * (u_after * u_after - u_before * u_before);
  work_ += w;
  if (w > 0.0) positive_ += w;
}

void MotorMeter::write(JumpResult& out, bool complete) const {
  out.stats.motor_evals = evaluations_;
  out.peak_force = any_ ? peak_force_ : 0.0;
  out.peak_motor_power = any_ ? peak_power_ : 0.0;
  if (!complete) {
    out.motor_work = out.positive_work = out.efficiency = JumpResult::nan;
    return;
  }
  out.motor_work = work_;
  out.positive_work = positive_;
  out.efficiency = out.n_flights > 0 && positive_ > 0.0 ? M_.m * M_.g * out.h_max / positive_ : 0.0;
}

}  // namespace liftoff::detail
