#pragma once
// The branch and bound of exact_power.cpp for the supremum of any function P between nodes where
// its jet P^(n), n < kPower, is known, with bounds B >= |P^(kPower)| between them: an interval whose
// upper bound (power_upper) cannot beat the best value so far is dropped; where P is proven
// concave with P' changing sign its one maximum is polished by safeguarded Halley; other intervals
// are split. The other families' lab-frame search (exact_wave_case.hpp) and the centre-of-mass
// peak of a general waveform (exact_wave_power.hpp) run on it; the sine keeps its own, inlined.

#include <cmath>

#include "exact/exact_power_bounds.hpp"

namespace liftoff::detail::exact {

// Eval: bool eval(double t, double H, PowerEnd& e, double& B) sets e to P's jet at t and B to a
// bound on |P^(kPower)| over [t, t + H] (infinite: the enclosing interval's bound serves), false
// once the work allowed is spent (the search then stops, its best value a lower bound).
template <class Eval>
struct PowerSearch {
  Eval& eval;
  double& best;
  bool stopped = false;

  void refine(const PowerEnd& a, const PowerEnd& b, double B, int depth) {
    // A NaN bound is dropped too.
    if (!stopped && power_upper(a, b, B, best) > best) open_interval(a, b, B, depth);
  }

  void open_interval(const PowerEnd& a, const PowerEnd& b, double B, int depth) {
    const double h = b.t - a.t;
    if (concave(a, b, B)) {  // one maximum at most
      if (a.P[1] > 0.0 && b.P[1] < 0.0) polish(a, b, B);
      return;  // otherwise it is at an end, a node already counted
    }
    if (depth >= 64 || h <= 1e-15 * fmax_(1.0, b.t)) return;  // the bound is then round-off above the ends
    // Split at the secant root of P' when [a, b] brackets a maximum, else halve.
    double frac = 0.5;
    if (a.P[1] > 0.0 && b.P[1] < 0.0) frac = fmin_(0.75, fmax_(0.25, a.P[1] / (a.P[1] - b.P[1])));
    const double tm = a.t + frac * h;
    PowerEnd m;
    double Bm;
    if (!eval(tm, b.t - tm, m, Bm)) {
      stopped = true;
      return;
    }
    if (m.P[0] > best) best = m.P[0];
    Bm = fmin_(Bm, B);
    if (a.P[0] >= b.P[0]) {
      refine(a, m, B, depth + 1);
      refine(m, b, Bm, depth + 1);
    } else {
      refine(m, b, Bm, depth + 1);
      refine(a, m, B, depth + 1);
    }
  }

  void polish(const PowerEnd& a, const PowerEnd& b, double B) {
    // P concave on [a, b] with P'(a) > 0 > P'(b): its maximum is the one root of P' there.
    // Safeguarded Halley from the guess of Newton on the nearer end's Taylor model of P'; the value
    // is converged once the quadratic deficit P'^2 / (2 |P''|) is below round-off, or once the
    // maximum is so close to the last point that its Taylor polynomial (remainder below B r^5 / 5!)
    // gives the value to round-off with no further evaluation.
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
    for (int i = 0; i < 60; ++i) {
      PowerEnd q;
      double Bq;
      if (!eval(t, 0.0, q, Bq)) {
        stopped = true;
        return;
      }
      const double* P = q.P;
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
        // Within [t - r, t + r] the polynomial is P to 1e-17 relative: its own maximum (two Newton
        // steps on its derivative from the Halley point) is the value.
        double sm = tn - t;
        for (int k = 0; k < 2; ++k) {
          const double d1 = P[1] + sm * (P[2] + sm * (0.5 * P[3] + sm * (P[4] * (1.0 / 6))));
          const double d2 = P[2] + sm * (P[3] + sm * (0.5 * P[4]));
          sm -= d1 / d2;
        }
        if (std::fabs(sm) <= 0.5 * std::fabs(r)) {
          const double value =
              P[0] + sm * (P[1] + sm * (0.5 * P[2] + sm * ((1.0 / 6) * P[3] + sm * (P[4] * (1.0 / 24)))));
          if (value > best) best = value;
          return;
        }
      }
      t = tn;
    }
  }
};

}  // namespace liftoff::detail::exact
