#pragma once
// peak_power of a general waveform: the supremum of the centre-of-mass P_def = mu x_a' x_a'' over
// (0, T), its one-sided limits at the breakpoints included (MODEL.md, "Results of one case"). It
// depends on the waveform alone, so both methods report this one value (Model::peak_p_def_com).
//
// On each piece (for a periodic waveform, over one period at most: P_def repeats with it) nodes
// carry P_def's jet P^(n) = mu sum_j C(n, j) x_a^(1+j) x_a^(2+n-j), n < kPower, from the Form's x_a
// jet, and the bound |P^(kPower)| <= mu (B1 B7 + 6 B2 B6 + 15 B3 B5 + 10 B4^2) from its bounds B_k >=
// |x_a^(k)| over each interval; PowerSearch then finds the supremum to round-off. The nodes are
// spaced so that the remainder over half an interval, B S^5 / 5!, is a quarter of the bound mu B1 B2
// on |P| itself: most intervals are then dropped at once.

#include <algorithm>
#include <cmath>
#include <vector>

#include "exact/exact_power_search.hpp"
#include "exact/exact_wave_case.hpp"

namespace liftoff::detail::exact {

// P = mu x_a' x_a'' and its derivatives to order kPower - 1 from x_a^(k), k <= kPower + 1 (Leibniz).
inline void com_power_jet(double mu, const double xa[kJet], double P[kPower]) {
  P[0] = mu * xa[1] * xa[2];
  P[1] = mu * (xa[2] * xa[2] + xa[1] * xa[3]);
  P[2] = mu * (3.0 * xa[2] * xa[3] + xa[1] * xa[4]);
  P[3] = mu * (3.0 * xa[3] * xa[3] + 4.0 * xa[2] * xa[4] + xa[1] * xa[5]);
  P[4] = mu * (10.0 * xa[3] * xa[4] + 5.0 * xa[2] * xa[5] + xa[1] * xa[6]);
}
// A bound on |P^(kPower)| from bounds B on |x_a^(k)|.
inline double com_power_bound(double mu, const double B[kXaBound]) {
  return mu * (B[1] * B[7] + 6.0 * B[2] * B[6] + 15.0 * B[3] * B[5] + 10.0 * B[4] * B[4]);
}

template <class Form>
double wave_peak_p_def_com(const Model& M) {
  const GroundConstants C(M);
  const Form F(M, C);
  const double mu = M.m_a * M.m_p / M.m;
  double best = 0.0;  // clamped at 0, as the lab frame's peak
  typename Form::Seg seg;
  double t0 = 0.0;
  // Evaluations allowed: a bounded amount of work however the waveform is made (each search then
  // returns its best value so far, a lower bound).
  long budget = 4096 + 64L * F.pieces();
  const auto jet_at = [&](double t, PowerEnd& e) {
    double xa[kJet];
    F.template xa_at<kJet>(seg, t, t - t0, xa);
    e.t = t;
    com_power_jet(mu, xa, e.P);
  };
  const auto eval = [&](double t, double, PowerEnd& e, double& B) {
    if (--budget < 0) return false;
    jet_at(t, e);
    B = kInf;  // the interval's bound serves
    return true;
  };
  PowerSearch<decltype(eval)> search{eval, best};
  std::vector<PowerEnd> nodes;
  std::vector<double> bounds;
  for (int i = 0; i < F.pieces() && !search.stopped; ++i) {
    const double a = F.piece_start(i), b = std::min(F.piece_end(i), a + F.period());
    t0 = a;
    F.air_start(seg, i, a);
    double XB[kXaBound];
    F.xa_bounds(seg, a, b, XB);
    const double B = com_power_bound(mu, XB), scale = mu * XB[1] * XB[2];
    // Spacing 2 S with B S^5 / 5! = scale / 4; at least one interval, at most 4096 a piece. Where
    // the bounds overflow (derivatives beyond a double's range), the 4096 nodes' best value is all
    // there is: no interval can be dropped or refined.
    const bool bounded = B < kInf && scale < kInf;
    const double S = !bounded ? 0.0 : B > 0.0 ? std::pow(30.0 * scale / B, 0.2) : kInf;
    const double count = std::ceil((b - a) / (2.0 * S));
    const int n = count >= 1.0 ? int(std::min(count, 4096.0)) : 1;
    nodes.resize(std::size_t(n) + 1);
    bounds.resize(std::size_t(n));
    std::size_t top = 0;
    for (int k = 0; k <= n; ++k) {
      jet_at(k == n ? b : a + (b - a) * k / n, nodes[std::size_t(k)]);
      if (nodes[std::size_t(k)].P[0] > best) best = nodes[std::size_t(k)].P[0];
      if (nodes[std::size_t(k)].P[0] > nodes[top].P[0]) top = std::size_t(k);
    }
    if (!bounded) continue;
    // Each interval's own bound (tighter than the piece's for a polynomial).
    for (int k = 0; k < n; ++k) {
      if (n > 1) F.xa_bounds(seg, nodes[std::size_t(k)].t, nodes[std::size_t(k) + 1].t, XB);
      bounds[std::size_t(k)] = n > 1 ? std::min(B, com_power_bound(mu, XB)) : B;
    }
    // The interval beside the largest node, on the side P rises to, first.
    const std::size_t first = nodes[top].P[1] >= 0.0 || top == 0 ? std::min<std::size_t>(top, std::size_t(n) - 1) : top - 1;
    search.refine(nodes[first], nodes[first + 1], bounds[first], 0);
    for (std::size_t k = 0; k < std::size_t(n); ++k)
      if (k != first) search.refine(nodes[k], nodes[k + 1], bounds[k], 0);
  }
  return best;
}

}  // namespace liftoff::detail::exact
