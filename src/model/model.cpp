#include "model/model.hpp"

#include <algorithm>
#include <cmath>

namespace liftoff::detail {

double Model::peak_p_def_com_wave() const {
  // P_def = mu x_a' x_a'' on each piece (its one-sided limits at the piece's ends included), from
  // samples 16 to a period of the fastest term (8 to a period of P_def's fastest component, at twice
  // its frequency), at least 64 a piece, at most 2^18 in all; every sampled local maximum is then
  // polished to the root of P_def' = mu (x_a''^2 + x_a' x_a''') between its neighbours, where that
  // changes sign, by safeguarded bisection on the bracket. A periodic waveform (harmonics) is
  // searched over one period: P_def repeats with it, so a longer drive reaches nothing higher, and
  // the work stays bounded however many cycles it runs.
  const double mu = m_a * m_p / m;
  const Waveform& W = *wave;
  const int pieces = W.pieces();
  const double scale = W.time_scale();
  double best = 0.0;  // clamped at 0, as the lab frame's peak
  const auto power = [&](double t, int i) {
    const Derivatives d = W.at(t, i);
    return mu * d.v * d.a;
  };
  const auto slope = [&](double t, int i) {
    const Derivatives d = W.at(t, i);
    return d.a * d.a + d.v * d.j;
  };
  const double budget = double(1 << 18) / pieces;
  for (int i = 0; i < pieces; ++i) {
    const double a = W.piece_start(i), b = std::fmin(W.piece_start(i + 1), a + W.period());
    const int n = int(std::clamp(std::ceil(16.0 * (b - a) / scale), 64.0, std::max(64.0, budget)));
    const double h = (b - a) / n;
    double p_prev = power(a, i), p_here = power(a + h, i);
    int polished = 0;
    best = std::max(best, p_prev);
    for (int s = 1; s < n; ++s) {
      const double t = a + s * h, p_next = power(s + 1 == n ? b : t + h, i);
      // At most 64 polishes a piece: more sampled maxima than that are round-off's (a flat P_def).
      if (p_here >= p_prev && p_here >= p_next && polished < 64) {
        ++polished;
        double lo = t - h, hi = t + h;
        if (slope(lo, i) > 0.0 && slope(hi, i) < 0.0) {
          for (int it = 0; it < 100 && hi - lo > 4e-16 * std::max(1.0, std::fabs(hi)); ++it) {
            const double mid = 0.5 * (lo + hi);
            (slope(mid, i) > 0.0 ? lo : hi) = mid;
          }
          best = std::max(best, power(0.5 * (lo + hi), i));
        }
      }
      best = std::max(best, p_here);
      p_prev = p_here;
      p_here = p_next;
    }
    best = std::max(best, p_here);  // the piece's end, its left limit
  }
  return best;
}

}  // namespace liftoff::detail
