#pragma once
// Helpers for the exact-solver tests: comparing one case between the exact and CVODE paths,
// and detecting the near-grazing cases where the two may legitimately differ.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "liftoff/simulate.hpp"

namespace liftoff::test {

/// Options for the exact method.
inline SolverOptions exact_options() {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.method = Method::exact;
  return o;
}

/// CVODE at the tolerance issue 3 compares against: rtol = 1e-11, atol = 1e-14.
inline SolverOptions tight_cvode() {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.rtol = 1e-11;
  o.atol = 1e-14;
  return o;
}

/// Apex below which a flight counts as a grazing micro-hop [m]: the lift-off was within
/// a few micrometres of tangent, so h_max and even n_flights depend on 1e-12 errors.
constexpr double kGrazingApex = 2e-6;

/// True when a result has a flight that barely leaves the ground (apex below kGrazingApex).
inline bool has_micro_hop(const JumpResult& r) {
  for (const Flight& f : r.flights)
    if (!(f.apex >= kGrazingApex)) return true;
  return false;
}

/// Highest local maximum of x on the ground while the actuator runs, from a trajectory
/// sampled finely (< 0: a near miss of a lift-off); -inf if none.
inline double highest_ground_max(const JumpResult& r) {
  const Trajectory& tr = r.trajectory;
  double best = -INFINITY;
  for (std::size_t i = 1; i + 1 < tr.size(); ++i)
    if (tr.on_ground[i] && tr.on_ground[i - 1] && tr.on_ground[i + 1] && tr.x[i] >= tr.x[i - 1] &&
        tr.x[i] >= tr.x[i + 1])
      best = std::max(best, tr.x[i]);
  return best;
}

/// One case compared: both results and the relative h_max difference.
struct Comparison {
  JumpResult exact, cvode;
  double rel_h = 0.0;
  bool same_discrete = true;  ///< status, n_flights and mode identical
  /// True when h_max agrees to `tol` relative (both zero counts as agreeing).
  bool h_agrees(double tol) const { return rel_h <= tol; }
  /// True when a micro-hop in either result explains a difference.
  bool near_grazing() const { return has_micro_hop(exact) || has_micro_hop(cvode); }
};

/// Runs one case on both paths.
inline Comparison compare(Simulator& ex, Simulator& cv, const RobotParams& robot, const Actuation& act) {
  Comparison c;
  ex.run(robot, act, c.exact);
  cv.run(robot, act, c.cvode);
  const double scale = std::max(std::fabs(c.exact.h_max), std::fabs(c.cvode.h_max));
  c.rel_h = scale > 0.0 ? std::fabs(c.exact.h_max - c.cvode.h_max) / scale : 0.0;
  c.same_discrete = c.exact.status == c.cvode.status && c.exact.n_flights == c.cvode.n_flights &&
                    c.exact.mode == c.cvode.mode;
  return c;
}

/// A one-line description of a case and its two results, for the list of exceptions.
inline std::string describe(const RobotParams& r, const Actuation& a, const Comparison& c) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "m_a=%.4g m_p=%.4g k=%.6g zeta=%.4g g=%.4g e=%.3g | f=%.9g phi=%.9g A=%.4g N=%.3g | "
                "exact h=%.12g n=%d mode=%s | cvode h=%.12g n=%d mode=%s | rel %.2e",
                r.m_a, r.m_p, r.k, r.damping_ratio(), r.g, r.e, a.frequency, a.phase, a.amplitude, a.cycles,
                c.exact.h_max, c.exact.n_flights, to_string(c.exact.mode), c.cvode.h_max, c.cvode.n_flights,
                to_string(c.cvode.mode), c.rel_h);
  return buf;
}

}  // namespace liftoff::test
