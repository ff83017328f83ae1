// The peak of P_def: a branch-and-bound search over the nodes the ground stepping kept, and the
// closed-form maxima in the air.

#include <cmath>
#include <string>
#include <vector>

#include "exact/exact_case.hpp"
#include "exact/exact_power_bounds.hpp"

namespace liftoff::detail::exact {

PowerEnd Case::power_at(const GroundSegment& seg, double t, double H, double& B) {
  const Point q = seg.at(t);
  Jet j;
  ground_derivatives(C_, q, j, seg.modal());
  PowerEnd e{t, {}};
  j.power(M_, e.P);
  // A modal segment's nodes all carry its modal bound, which refine passes down (B = min of the
  // two): Gronwall's for the shorter horizon would cost seven square roots and seldom beat it.
  B = kInf;
  if (!seg.modal()) {
    ground_bounds(C_, H, j);
    B = j.power_bound(M_, C_);
  }
  return e;
}

void Case::polish_power_max(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B) {
  // P_def is concave on [a, b] with P_def'(a) > 0 > P_def'(b): its maximum is the one root of
  // P_def' there. Safeguarded Halley from a guess; the value is converged once the quadratic
  // deficit P'^2 / (2 |P''|) is below round-off, or once the maximum is so close to the last
  // point that its Taylor polynomial (remainder below B s^5 / 5!, B >= |P_def^(5)|) gives the value
  // to round-off with no further evaluation. The guess: Newton on the Taylor model of P_def' from
  // the nearer end, started at the secant point (no evaluation).
  double lo = a.t, hi = b.t;
  double t = a.t + (b.t - a.t) * (a.P[1] / (a.P[1] - b.P[1]));
  if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
  const PowerEnd& e = t - lo <= hi - t ? a : b;
  for (int i = 0; i < 3; ++i) {
    const double s = t - e.t;
    const double d1 = e.P[1] + s * (e.P[2] + s * (0.5 * e.P[3] + s * (e.P[4] * (1.0 / 6))));
    const double d2 = e.P[2] + s * (e.P[3] + s * (0.5 * e.P[4]));
    const double tn = t - d1 / d2;
    if (!(tn > lo && tn < hi)) break;
    t = tn;
  }
  double& best = out_.peak_power_lab;
  for (int i = 0; i < 60; ++i) {
    if (over_steps()) {
      search_stopped_ = true;
      return;
    }
    const Point q = seg.at(t);
    Jet j;
    ground_derivatives<kPower + 2>(C_, q, j);  // no bounds needed here
    double P[kPower];
    j.power(M_, P);
    if (P[0] > best) best = P[0];
    if (P[1] > 0.0) lo = t;
    else hi = t;
    if (P[2] < 0.0 && P[1] * P[1] <= 2e-16 * -P[2] * std::fabs(P[0])) return;  // converged
    if (hi - lo <= 4e-16 * fmax_(1.0, hi)) return;
    const double newton = -P[1] / P[2];
    const double den = 1.0 - 0.5 * newton * P[3] / P[2];
    double tn = t + (den > 0.5 && den < 2.0 ? newton / den : newton);
    if (!(tn > lo && tn < hi)) {
      tn = 0.5 * (lo + hi);
    } else if (double r = 2.0 * (tn - t), r2 = r * r; B * (r2 * r2 * r) <= 1.2e-15 * std::fabs(P[0])) {
      // Within [t - r, t + r] the polynomial is P_def to 1e-17 relative: its own maximum (two
      // Newton steps on its derivative from the Halley point) is the value.
      double sm = tn - t;
      for (int k = 0; k < 2; ++k) {
        const double d1 = P[1] + sm * (P[2] + sm * (0.5 * P[3] + sm * (P[4] * (1.0 / 6))));
        const double d2 = P[2] + sm * (P[3] + sm * (0.5 * P[4]));
        sm -= d1 / d2;
      }
      if (std::fabs(sm) <= 0.5 * std::fabs(r)) {
        const double value = P[0] + sm * (P[1] + sm * (0.5 * P[2] + sm * ((1.0 / 6) * P[3] + sm * (P[4] * (1.0 / 24)))));
        if (value > best) best = value;
        return;
      }
    }
    t = tn;
  }
}

void Case::refine(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B, int depth) {
  // A NaN bound (non-finite input) is dropped too; the evaluations count against max_steps.
  // Most intervals end here (6 of a case's 8.4): the test is small enough to inline at the call.
  if (power_upper(a, b, B, out_.peak_power_lab) > out_.peak_power_lab && !search_stopped_) open_interval(seg, a, b, B, depth);
}

void Case::open_interval(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B, int depth) {
  double& best = out_.peak_power_lab;
  const double h = b.t - a.t;
  if (concave(a, b, B)) {  // one maximum at most
    if (a.P[1] > 0.0 && b.P[1] < 0.0) polish_power_max(seg, a, b, B);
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
  if (a.P[1] > 0.0 && b.P[1] < 0.0) frac = fmin_(0.75, fmax_(0.25, a.P[1] / (a.P[1] - b.P[1])));
  const double tm = a.t + frac * h;
  double Bm;
  const PowerEnd m = power_at(seg, tm, b.t - tm, Bm);
  if (m.P[0] > best) best = m.P[0];
  Bm = fmin_(Bm, B);
  if (a.P[0] >= b.P[0]) {
    refine(seg, a, m, B, depth + 1);
    refine(seg, m, b, Bm, depth + 1);
  } else {
    refine(seg, m, b, Bm, depth + 1);
    refine(seg, a, m, B, depth + 1);
  }
}

void Case::power_search() {
  // The supremum of P_def over the running ground segments: every node counts; an interval
  // between nodes is dropped once its bound is below the best value so far, else halved, and a
  // maximum inside a provably concave interval is polished. The interval next to the largest node
  // value, on the side P_def rises to, goes first, so that the best value is high early.
  const std::size_t n = nodes_.size();
  // A case that met a non-finite value has no trustworthy nodes to search between.
  if (n == 0 || nonfinite_[0] != '\0') return;
  double& best = out_.peak_power_lab;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (nodes_[i].e.P[0] > best) best = nodes_[i].e.P[0];
    if (nodes_[i].e.P[0] > nodes_[k].e.P[0]) k = i;
  }
  const auto interval = [&](std::size_t i) {
    if (i + 1 >= n || nodes_[i].seg != nodes_[i + 1].seg) return;
    refine(segs_[nodes_[i].seg], nodes_[i].e, nodes_[i + 1].e, nodes_[i].B, 0);
  };
  const std::size_t first = nodes_[k].e.P[1] >= 0.0 || k == 0 ? k : k - 1;
  interval(first);
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (i != first) interval(i);
  if (search_stopped_ && out_.status == Status::ok) {
    out_.status = Status::step_limit;
    out_.message = "more than max_steps = " + std::to_string(o_.max_steps) + " steps (in the peak-power search)";
  }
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
  if (P > out_.peak_power_lab) out_.peak_power_lab = P;
}

}  // namespace liftoff::detail::exact
