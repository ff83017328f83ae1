// The derivative bounds behind the exact solver's safe steps and its power search
// (src/exact/exact_segments.hpp), checked against the derivatives themselves sampled along driven
// ground segments: a bound that fails anywhere would let a step skip a root.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "core_support.hpp"
#include "exact/exact_segments.hpp"
#include "model/model.hpp"

namespace {

using namespace liftoff;
using namespace liftoff::detail;
using namespace liftoff::detail::exact;

// A robot of the paper with damping ratio zeta.
RobotParams robot_with_zeta(double zeta) {
  RobotParams r;
  r.zeta = zeta;
  return r;
}

}  // namespace

TEST_CASE("modal and Gronwall bounds hold along driven ground segments", "[exact][bounds]") {
  int checked = 0;
  double tightest = 0.0;  // largest |x_A^(k)| / DA[k] met: the modal bound is not vacuous
  for (double zeta : {0.0, 0.01, 0.3, 0.7}) {
    const RobotParams robot = robot_with_zeta(zeta);
    const double f0 = robot.natural_frequency();
    for (double ratio : {0.3, 0.9, 1.0, 1.7, 2.5}) {
      for (int ph = 0; ph < 6; ++ph) {
        const Model M(robot, test::drive(ratio * f0, test::paper_phase(10 * ph)));
        const GroundConstants C(M);
        // From rest after the start impulse, over the whole stroke (lift-off ignored: the closed
        // form and the bounds hold as long as the segment is driven).
        const State s0{-M.m * M.g / M.k, -M.ma_m * M.xa_dot_start()};
        const GroundSegment seg(C, 0.0, s0, true);
        const ModalBounds mb = modal_bounds(C, seg.start());
        // Gronwall bounds from a node at t0 over the horizon H, checked at points in it.
        const double H = 0.25 * M.T;
        Jet node;
        for (int n = 0; n < 4; ++n) {
          const double t0 = n * H;
          ground_derivatives(C, seg.at(t0), node);
          ground_bounds(C, H, node);
          for (int i = 0; i <= 40; ++i) {
            const double t = t0 + H * i / 40.0;
            Jet j;
            ground_derivatives(C, seg.at(t), j);
            for (int k = 1; k < kJet; ++k) {
              const double dk = std::fabs(j.d[k]), dak = std::fabs(j.d[k] + j.xa[k]);
              const double scale = 1e-12 * (node.D[k] + C.awk[k]);  // round-off of the samples
              INFO("zeta " << zeta << " f/f0 " << ratio << " phase " << ph << " t " << t << " k " << k);
              CHECK(dk <= node.D[k] + scale);
              CHECK(dk <= mb.D[k] * (1.0 + 1e-9) + scale);
              CHECK(dak <= mb.DA[k] * (1.0 + 1e-9) + scale);
              if (std::isfinite(mb.DA[k])) tightest = std::max(tightest, dak / mb.DA[k]);
              ++checked;
            }
          }
        }
      }
    }
  }
  CHECK(checked > 10000);
  CHECK(tightest > 0.5);
}

TEST_CASE("the modal bound on x_A sees the actuator and the rod move against each other", "[exact][bounds]") {
  // Above f0 the steady response X = (m_a/m) A w^2 / (w0^2 - w^2) is opposite to x_a (at 2 f0,
  // X = -1.13 A), so x_A = x + x_a moves far less than either: the modal bound, with |X + A|,
  // shows it, where |x^(k)| + |x_a^(k)| cannot (the transient from rest adds the same to both).
  const RobotParams robot;
  const Model M(robot, test::drive(2.0 * robot.natural_frequency(), 0.0));
  const GroundConstants C(M);
  const GroundSegment seg(C, 0.0, State{-M.m * M.g / M.k, 0.0}, true);
  const ModalBounds mb = modal_bounds(C, seg.start());
  for (int k = 1; k < kJet; ++k) {
    INFO("k " << k);
    CHECK(mb.DA[k] < 0.5 * (mb.D[k] + M.A * std::pow(M.w, k)));
  }
}
