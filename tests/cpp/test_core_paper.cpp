// The paper's claims, convergence in rtol, the accuracy targets, and integrator reuse.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core_support.hpp"

using namespace liftoff;
using namespace liftoff::test;

TEST_CASE("phi = pi/2: the best jump is a stutter jump at f/f0 = 0.72 +/- 0.02", "[paper]") {
  const Best best = best_over_frequency(M_PI / 2, 0.3, 2.5, 0.005);
  CHECK(best.ratio == Approx(0.72).margin(0.02));
  CHECK(best.result.mode == Mode::stutter);
  CHECK(best.result.h_max / 0.004 >= 7.0);
  CHECK(best.result.h_max / 0.004 <= 10.0);
}

TEST_CASE("phi = 3 pi/2: the best jump is a single jump above f0", "[paper]") {
  const Best best = best_over_frequency(1.5 * M_PI, 0.3, 2.5, 0.005);
  CHECK(best.ratio > 1.0);
  CHECK(best.result.mode == Mode::single);
  CHECK(best.result.h_max / 0.004 >= 7.0);
  CHECK(best.result.h_max / 0.004 <= 10.0);
  // Single jumps lift off sooner than stutter jumps (the paper's Fig. 3c).
  const Best stutter = best_over_frequency(M_PI / 2, 0.3, 2.5, 0.005);
  CHECK(best.result.t_liftoff < stutter.result.t_liftoff);
}

TEST_CASE("results converge as rtol shrinks", "[accuracy]") {
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  for (const auto& act : {drive(0.72 * f0, M_PI / 2), drive(1.54 * f0, 1.5 * M_PI), drive(3.3, 2.0)}) {
    const JumpResult ref = simulate(robot, act, reference_options());
    double previous = 1.0;
    for (const double rtol : {1e-6, 1e-8, 1e-10}) {
      SolverOptions o;
      o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
      o.rtol = rtol;
      o.atol = rtol * 1e-3;
      const JumpResult r = simulate(robot, act, o);
      REQUIRE(r.mode == ref.mode);
      const double err = std::fabs(r.h_max - ref.h_max) / ref.h_max;
      CHECK(err < previous);
      CHECK(err < 100 * rtol);
      previous = err;
    }
  }
}

namespace {

// Relative h_max errors over a third of the paper grid against the exact (closed-form) solver.
std::vector<double> grid_errors(const SolverOptions& options, int* mismatches, double* worst_t_liftoff,
                                double* worst_peak_power = nullptr) {
  const RobotParams robot;
  SolverOptions exact;
  exact.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  exact.method = Method::exact;
  Simulator sim(options), ref(exact);
  JumpResult r, rr;
  std::vector<double> errors;
  *mismatches = 0;
  *worst_t_liftoff = 0.0;
  for (int i = 0; i < 112; i += 3) {
    for (int j = 0; j < 60; j += 2) {
      const Actuation act = drive(paper_frequency(i), paper_phase(j));
      sim.run(robot, act, r);
      ref.run(robot, act, rr);
      if (r.mode != rr.mode || r.n_flights != rr.n_flights) ++*mismatches;
      if (rr.h_max > 0.0) errors.push_back(std::fabs(r.h_max - rr.h_max) / rr.h_max);
      if (rr.n_flights > 0) *worst_t_liftoff = std::max(*worst_t_liftoff, std::fabs(r.t_liftoff - rr.t_liftoff));
      if (worst_peak_power)
        *worst_peak_power = std::max(*worst_peak_power, std::fabs(r.peak_power_lab - rr.peak_power_lab) / rr.peak_power_lab);
    }
  }
  std::sort(errors.begin(), errors.end());
  return errors;
}

}  // namespace

TEST_CASE("default tolerances: h_max within 1e-6, modes, lift-off times and peak power right", "[accuracy]") {
  int mismatches = 0;
  double dt = 0.0;
  double power = 0.0;
  const std::vector<double> errors = grid_errors(SolverOptions{}, &mismatches, &dt, &power);
  REQUIRE(errors.size() > 800);
  CHECK(mismatches == 0);
  CHECK(errors.back() <= 1e-6);
  CHECK(dt <= 1e-8);  // lift-off times to 10 ns (the experiment resolved 1 ms)
  CHECK(power <= 1e-7);  // the P_def maxima CVODE's root finding locates, against the closed form
}

TEST_CASE("rtol = 1e-10: h_max within 1e-8 for 95% of cases, all within 1e-6", "[accuracy]") {
  // The worst cases are micro-hops (an apex of micrometres after a near-tangent lift-off) and
  // near-grazing contacts, which amplify state errors (see README, "Accuracy").
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.rtol = 1e-10;
  o.atol = 1e-13;
  int mismatches = 0;
  double dt = 0.0;
  const std::vector<double> errors = grid_errors(o, &mismatches, &dt);
  CHECK(mismatches == 0);
  const std::size_t n = errors.size();
  INFO("median " << errors[n / 2] << ", p95 " << errors[n * 95 / 100] << ", p99 " << errors[n * 99 / 100]
                 << ", max " << errors.back());
  CHECK(errors[n / 2] <= 1e-9);
  CHECK(errors[n * 95 / 100] <= 1e-8);
  CHECK(errors.back() <= 1e-6);
  CHECK(dt <= 1e-9);
  WARN("rtol 1e-10 h_max error: median " << errors[n / 2] << ", p95 " << errors[n * 95 / 100] << ", p99 "
                                         << errors[n * 99 / 100] << ", max " << errors.back());
}

TEST_CASE("a reused simulator gives bit-identical results to fresh ones", "[reuse]") {
  const RobotParams robot;
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.trajectory = true;
  Simulator reused(o);
  JumpResult r;
  for (int i = 0; i < 112; i += 11) {
    for (int j = 0; j < 60; j += 7) {
      const Actuation act = drive(paper_frequency(i), paper_phase(j));
      reused.run(robot, act, r);
      const JumpResult fresh = simulate(robot, act, o);
      CHECK(r.h_max == fresh.h_max);
      CHECK((r.t_liftoff == fresh.t_liftoff || (std::isnan(r.t_liftoff) && std::isnan(fresh.t_liftoff))));
      CHECK(r.peak_power == fresh.peak_power);
      CHECK(r.peak_power_lab == fresh.peak_power_lab);
      CHECK(r.n_flights == fresh.n_flights);
      CHECK(r.events.size() == fresh.events.size());
      CHECK(r.trajectory.x == fresh.trajectory.x);
      CHECK(r.stats.steps == fresh.stats.steps);
    }
  }
}

TEST_CASE("JumpResult::clear restores every default and keeps the capacity", "[reuse]") {
  // clear() resets field by field (it runs once per case): a field it missed would carry over.
  JumpResult r;
  r.h_max = 1.0, r.n_flights = 2, r.mode = Mode::stutter, r.t_first_liftoff = 0.1, r.t_liftoff = 0.2;
  r.v_takeoff = 0.3, r.flight_time = 0.4, r.h_tof = 0.5, r.peak_power = 6.0, r.peak_power_lab = 6.5, r.work = 7.0, r.t_end = 0.8;
  r.peak_force = 1.5, r.peak_motor_power = 2.5, r.motor_work = 3.5, r.positive_work = 4.5, r.efficiency = 0.25, r.n_impulses = 3;
  r.status = Status::step_limit, r.message = "a message longer than any short-string buffer";
  r.flights.resize(3), r.events.resize(9), r.trajectory.t.resize(5), r.trajectory.on_ground.resize(5);
  r.stats = SolverStats{1, 2, 3, 4};
  const std::size_t events_capacity = r.events.capacity();
  r.clear();
  const JumpResult d;
  const auto same = [](double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); };
  CHECK(same(r.h_max, d.h_max));
  CHECK(r.n_flights == d.n_flights);
  CHECK(r.mode == d.mode);
  CHECK(same(r.t_first_liftoff, d.t_first_liftoff));
  CHECK(same(r.t_liftoff, d.t_liftoff));
  CHECK(same(r.v_takeoff, d.v_takeoff));
  CHECK(same(r.flight_time, d.flight_time));
  CHECK(same(r.h_tof, d.h_tof));
  CHECK(same(r.peak_power, d.peak_power));
  CHECK(same(r.peak_power_lab, d.peak_power_lab));
  CHECK(same(r.work, d.work));
  CHECK(same(r.peak_force, d.peak_force));
  CHECK(same(r.peak_motor_power, d.peak_motor_power));
  CHECK(same(r.motor_work, d.motor_work));
  CHECK(same(r.positive_work, d.positive_work));
  CHECK(same(r.efficiency, d.efficiency));
  CHECK(r.n_impulses == d.n_impulses);
  CHECK(same(r.t_end, d.t_end));
  CHECK(r.status == d.status);
  CHECK(r.message.empty());
  CHECK(r.flights.empty());
  CHECK(r.events.empty());
  CHECK(r.trajectory.size() == 0);
  CHECK(r.trajectory.on_ground.empty());
  CHECK(r.stats.steps == 0);
  CHECK(r.stats.rhs_evals == 0);
  CHECK(r.stats.root_evals == 0);
  CHECK(r.stats.restarts == 0);
  CHECK(r.events.capacity() == events_capacity);
}

TEST_CASE("the BDF + dense scheme agrees with Adams", "[accuracy]") {
  const RobotParams robot;
  SolverOptions bdf;
  bdf.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  bdf.scheme = CvodeScheme::bdf_newton_dense;
  bdf.rtol = 1e-11;
  bdf.atol = 1e-14;
  const double f0 = robot.natural_frequency();
  for (const auto& act : {drive(0.72 * f0, M_PI / 2), drive(1.54 * f0, 1.5 * M_PI)}) {
    const JumpResult a = simulate(robot, act, reference_options());
    const JumpResult b = simulate(robot, act, bdf);
    CHECK(b.mode == a.mode);
    CHECK(b.h_max == Approx(a.h_max).epsilon(1e-7));
  }
}
