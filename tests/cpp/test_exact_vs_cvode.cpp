// The exact (closed-form) solver against CVODE at rtol = 1e-11 over thousands of cases.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "test_exact_support.hpp"

using namespace liftoff;
using namespace liftoff::test;

namespace {

// A robot drawn around the paper's, damping across every regime of the ground closed form.
RobotParams random_robot(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotParams r;
  if (u(rng) < 0.4) return r;  // the paper's robot, often
  r.m_a = 0.5 + 1.5 * u(rng);
  r.m_p = 0.05 + 0.45 * u(rng);
  r.k = 2000.0 + 10000.0 * u(rng);
  const double zetas[] = {0.0, 0.002, 0.01, 0.05, 0.2, 0.49, 0.5, 0.8, 1.0, 1.3, 3.0};
  r.zeta = zetas[std::size_t(u(rng) * 11) % 11];
  r.g = 0.5 + 9.31 * u(rng);
  const double es[] = {0.0, 0.3, 0.8, 1.0};
  r.e = es[std::size_t(u(rng) * 4) % 4];
  return r;
}

// f in [2, 25] Hz, any phase (a quarter of them on the paper grid's phases), A in [0.5, 8] mm.
Actuation random_actuation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cycles[] = {0.5, 1.0, 2.0, 3.0};
  const double phase = u(rng) < 0.25 ? paper_phase(int(u(rng) * 60) % 60) : 2.0 * M_PI * u(rng);
  return drive(2.0 + 23.0 * u(rng), phase, 0.0005 + 0.0075 * u(rng), cycles[std::size_t(u(rng) * 4) % 4]);
}

}  // namespace

TEST_CASE("exact vs CVODE (rtol 1e-11) on 2400 random cases: h_max to 1e-8, n_flights and mode identical",
          "[exact][cvode]") {
  std::mt19937_64 rng(20240603);
  Simulator ex(exact_options()), cv(tight_cvode()), ref(reference_options());
  int cases = 0, lifted = 0, grazing = 0, failures = 0, cvode_limited = 0;
  double worst = 0.0;
  for (int i = 0; i < 2400; ++i) {
    const RobotParams robot = random_robot(rng);
    const Actuation act = random_actuation(rng);
    const Comparison c = compare(ex, cv, robot, act);
    ++cases;
    if (c.exact.n_flights > 0) ++lifted;
    const bool ok = c.same_discrete && c.h_agrees(1e-8);
    if (ok) {
      worst = std::max(worst, c.rel_h);
      continue;
    }
    // Low flights amplify CVODE's 1e-12 state error beyond 1e-8 in h_max: there CVODE at
    // rtol = 1e-13 must agree instead, showing that the difference is CVODE's.
    if (c.same_discrete) {
      const Comparison r = compare(ex, ref, robot, act);
      if (r.same_discrete && r.h_agrees(1e-8)) {
        ++cvode_limited;
        WARN("CVODE-limited at rtol 1e-11 (agrees at 1e-13 to " << r.rel_h << "): " << describe(robot, act, c));
        continue;
      }
    }
    if (c.near_grazing()) {
      ++grazing;
      WARN("near-grazing: " << describe(robot, act, c));
      continue;
    }
    ++failures;
    FAIL_CHECK("disagreement: " << describe(robot, act, c));
  }
  INFO("cases " << cases << ", lifted off " << lifted << ", near-grazing exceptions " << grazing
                << ", CVODE-limited " << cvode_limited
                << ", worst relative h_max difference elsewhere " << worst);
  CHECK(failures == 0);
  CHECK(grazing <= cases / 100);        // exceptions are rare
  CHECK(cvode_limited <= cases / 100);
  CHECK(lifted >= cases / 2);     // and most cases exercise flights
  WARN("exact vs CVODE: " << cases << " cases, " << lifted << " with lift-off, " << grazing << " near-grazing, "
                          << cvode_limited << " CVODE-limited, worst rel h_max " << worst);
}
