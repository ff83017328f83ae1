// Hardening, solver faults: each non-ok status is reachable and says why (step limit, event
// limit, time limit, CVODE failure with the flag's name); such a case inside a sweep keeps its
// row and status while the other rows equal standalone runs; and parameters that overflow
// during integration end with a status at their first non-finite value, not in an endless loop.
// Bounds are asserted as counts of steps and events, never as seconds.
#include <catch2/catch.hpp>

#include <cstring>
#include <optional>
#include <cmath>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "liftoff/sweep.hpp"

using namespace liftoff;

namespace {

const Method kMethods[] = {Method::cvode, Method::exact};
const char* method_name(Method m) { return m == Method::cvode ? "cvode" : "exact"; }

SolverOptions with_method(Method m, SolverOptions o = {}) {
  o.method = m;
  return o;
}

RobotParams bouncy() {  // e = 1, zeta = 0: no loss at all, so continuous driving bounces forever
  RobotParams r;
  r.e = 1.0;
  r.zeta = 0.0;
  return r;
}

RobotParams undamped() {
  RobotParams r;
  r.zeta = 0.0;
  return r;
}

// Every row of `sweep` equals a standalone simulate of its case: same status, same values.
void check_rows_match_standalone(const Grid& grid, const SweepResult& sweep, const RobotParams& robot,
                                 const SolverOptions& solver) {
  REQUIRE(sweep.size() == grid.size());
  CHECK(sweep.n_done == grid.size());
  CHECK_FALSE(sweep.cancelled);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const GridCase c = grid.at(i);
    const JumpResult one = simulate(grid.robots.empty() ? robot : grid.robots[c.robot], c.actuation, solver);
    INFO("row " << i << ": standalone status " << to_string(one.status) << " '" << one.message << "'");
    CHECK(sweep.status[i] == one.status);
    CHECK(sweep.n_flights[i] == one.n_flights);
    CHECK(sweep.mode[i] == one.mode);
    // Bit-identical: the same simulator code on the same input.
    CHECK(std::memcmp(&sweep.h_max[i], &one.h_max, sizeof(double)) == 0);
    CHECK(std::memcmp(&sweep.t_end[i], &one.t_end, sizeof(double)) == 0);
    if (one.status == Status::ok) {
      CHECK(sweep.messages.count(i) == 0);
    } else {
      REQUIRE(sweep.messages.count(i) == 1);
      CHECK(sweep.messages.at(i) == one.message);
    }
  }
}

std::size_t count_status(const SweepResult& r, Status s) {
  std::size_t n = 0;
  for (Status x : r.status) n += x == s;
  return n;
}

SweepOptions threads(int n, std::optional<Method> method = std::nullopt) {
  SweepOptions s;
  s.threads = n;
  s.method = method;
  return s;
}

}  // namespace

TEST_CASE("faults: a tiny max_steps ends with step_limit and says so", "[hardening][faults]") {
  for (const Method m : kMethods) {
    for (const long steps : {1L, 5L}) {  // both end before T = 1/8 s at 8 Hz
      SolverOptions o = with_method(m);
      o.max_steps = steps;
      INFO(method_name(m) << " max_steps = " << steps);
      const JumpResult r = simulate(RobotParams{}, test::drive(8.0, 1.0), o);
      CHECK(r.status == Status::step_limit);
      CHECK(r.message == "more than max_steps = " + std::to_string(steps) + " steps");
      CHECK(r.t_end < 1.0 / 8.0);  // stopped before the actuator did
      CHECK(std::isnan(r.work));   // the stroke never finished
      if (m == Method::cvode) CHECK(r.stats.steps <= steps);
    }
  }
}

TEST_CASE("faults: e = 1, zeta = 0 under continuous driving bounces until the event limit", "[hardening][faults]") {
  const double f0 = RobotParams{}.natural_frequency();
  for (const Method m : kMethods) {
    SolverOptions o = with_method(m);
    o.max_events = 50;
    INFO(method_name(m));
    const JumpResult r = simulate(bouncy(), test::drive(f0, M_PI / 2, 0.004, 200.0), o);
    CHECK(r.status == Status::event_limit);
    CHECK(r.message == "more than max_events = 50 events");
    CHECK(r.events.size() == 51);
    CHECK(r.n_flights >= 10);
    CHECK(r.t_end < 200.0 / f0);  // long before the actuator stops
  }
}

TEST_CASE("faults: still on the ground at T + time_after_stop ends with time_limit", "[hardening][faults]") {
  const double f0 = RobotParams{}.natural_frequency();
  for (const Method m : kMethods) {
    INFO(method_name(m));
    // An undamped robot left with E > 0 on the ground when the actuator stops, given 10 ms.
    SolverOptions o = with_method(m);
    o.time_after_stop = 0.01;
    const Actuation act = test::drive(f0, M_PI / 2, 0.004, 1.0);
    const JumpResult r = simulate(undamped(), act, o);
    CHECK(r.status == Status::time_limit);
    CHECK(r.message == "still on the ground at the time limit");
    CHECK(r.t_end == Approx(act.duration() + 0.01).epsilon(1e-12));
    CHECK(r.events.back().kind == EventKind::time_limit);
    // Without the short limit the same case ends normally.
    CHECK(simulate(undamped(), act, with_method(m)).status == Status::ok);
    // Constructed with initial_state: a compressed spring (E > 0, it would lift off after 26 ms)
    // with no drive for T = 1 ms and 1 ms to spare.
    SolverOptions c = with_method(m);
    c.initial_state = State{-0.003, 0.0};
    c.time_after_stop = 1e-3;
    const JumpResult q = simulate(undamped(), test::drive(1000.0, 0.0, 0.0), c);
    CHECK(q.status == Status::time_limit);
    CHECK(q.t_end == Approx(2e-3).epsilon(1e-12));
    CHECK(q.n_flights == 0);
  }
}

TEST_CASE("faults: an absurd tolerance fails CVODE with the flag's name, and the exact method ignores it",
          "[hardening][faults]") {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.rtol = 1e-300;
  o.atol = 1e-300;
  for (const CvodeScheme scheme : {CvodeScheme::adams_fixed_point, CvodeScheme::bdf_newton_dense}) {
    o.scheme = scheme;
    const JumpResult r = simulate(RobotParams{}, test::drive(8.0, 1.0), o);
    CHECK(r.status == Status::solver_failure);
    CHECK_THAT(r.message, Catch::StartsWith("CV_TOO_MUCH_ACC: "));
    CHECK_THAT(r.message, Catch::Contains("too much accuracy"));  // CVODE's own explanation follows the flag
  }
  CHECK(simulate(RobotParams{}, test::drive(8.0, 1.0), with_method(Method::exact, o)).status == Status::ok);
}

namespace {

struct OverflowRow {
  const char* name;
  RobotParams robot;
  Actuation act;
  SolverOptions options;
  const char* cvode_flag;  // the flag CVODE reports
};

std::vector<OverflowRow> overflow_table() {
  RobotParams heavy_gravity, huge_mass;
  heavy_gravity.g = 1e300;  // m g x overflows once integrating: inf in the root functions
  huge_mass.m_a = 1e300;
  huge_mass.m_p = 1e-300;
  SolverOptions crushed;
  crushed.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  crushed.initial_state = State{-1e305, 0.0};  // k x overflows: the first right-hand side is inf
  SolverOptions flung;
  flung.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  flung.initial_state = State{0.01, -1e300};
  return {
      // A w^2 = 4e295 passes validation (A w^3 is finite) but the energy overflows at t = 0.
      {"A = 1e300 at 1 mHz", {}, test::drive(1e-3, 0.3, 1e300, 1e-3), {}, "CV_RTFUNC_FAIL"},
      {"g = 1e300", heavy_gravity, test::drive(8.0, 1.0), {}, "CV_RTFUNC_FAIL"},
      {"m_a = 1e300", huge_mass, test::drive(8.0, 1.0), {}, "CV_RTFUNC_FAIL"},
      {"initial x = -1e305", {}, test::drive(8.0, 1.0), crushed, "CV_FIRST_RHSFUNC_ERR"},
      {"initial v = -1e300", {}, test::drive(8.0, 1.0), flung, "CV_RTFUNC_FAIL"},
  };
}

// Runs one case that must end with a status, never hang: it may not use more work than the
// solver's own limits allow (max_steps evaluations, plus the one that finds them exceeded, and
// max_events), so a loop that creeps on at the step floor shows up as a count, not as a clock.
JumpResult run_bounded(const OverflowRow& row, Method m) {
  JumpResult r;
  REQUIRE_NOTHROW(r = simulate(row.robot, row.act, with_method(m, row.options)));
  INFO("status " << to_string(r.status) << ": " << r.message << ", " << r.stats.steps << " steps, "
                 << r.events.size() << " events");
  CHECK(r.stats.steps <= row.options.max_steps + 2);
  CHECK(r.events.size() <= std::size_t(row.options.max_events) + 2);
  if (r.status != Status::ok) CHECK_FALSE(r.message.empty());
  return r;
}

// An overflow ends the case at the first non-finite value: CVODE's root functions meet it within
// about 110 steps in these rows (of max_steps = 200000), the exact method in its first segment.
// Before, the exact method crept on at its step floor for all of max_steps (4.7 s for A = 1e300
// at 1 mHz).
constexpr long kOverflowSteps = 200;

}  // namespace

TEST_CASE("faults: non-finite right-hand sides and root functions end with a status at the first non-finite value",
          "[hardening][faults]") {
  for (const OverflowRow& row : overflow_table()) {
    INFO(row.name << ", cvode");
    const JumpResult r = run_bounded(row, Method::cvode);
    CHECK(r.status == Status::solver_failure);
    CHECK_THAT(r.message, Catch::StartsWith(std::string(row.cvode_flag) + ": "));
    CHECK(r.stats.steps <= kOverflowSteps);
  }
}

// k = 1e300 leaves the robot's rest compression m g / k = 3e-300 m as the contact root's value,
// whose sign products with its partners underflowed in CVODE's root search until guard_roots
// raised small root values to sqrt(DBL_MIN) (the case failed with CV_RTFUNC_FAIL at its
// touchdown). CVODE now reaches the stiff spring's limit, which k = 1e100 already shows; the
// exact method's Taylor bounds overflow at t = 0 and end the case with a status.
TEST_CASE("a spring of k = 1e300 reaches the stiff limit on CVODE, and the exact method fails with a status",
          "[hardening][faults]") {
  RobotParams stiff, stiffer;
  stiff.k = 1e100;
  stiffer.k = 1e300;
  const Actuation act = test::drive(8.0, 1.0);
  const JumpResult limit = simulate(stiff, act, with_method(Method::cvode, {}));
  const JumpResult cvode = run_bounded(OverflowRow{"k = 1e300", stiffer, act, {}, ""}, Method::cvode);
  REQUIRE(limit.status == Status::ok);
  CHECK(cvode.status == Status::ok);
  CHECK(cvode.n_flights == limit.n_flights);
  CHECK(cvode.h_max == Approx(limit.h_max).epsilon(1e-9));
  CHECK(cvode.t_end == Approx(limit.t_end).epsilon(1e-9));
  const JumpResult exact = run_bounded(OverflowRow{"k = 1e300", stiffer, act, {}, ""}, Method::exact);
  CHECK(exact.status == Status::solver_failure);
  CHECK_THAT(exact.message, Catch::StartsWith("non-finite value: "));
}

// These hung in the exact solver's peak-power refinement between b78a323 and cf2eef3 (NaN/inf
// bounds never pruned, recursion unbounded by max_steps).
TEST_CASE("exact: overflowing cases end with a status at the first non-finite value", "[hardening][faults][exact]") {
  for (const OverflowRow& row : overflow_table()) {
    INFO(row.name << ", exact");
    const JumpResult r = run_bounded(row, Method::exact);
    CHECK(r.status == Status::solver_failure);
    CHECK_THAT(r.message, Catch::StartsWith("non-finite value: "));
    CHECK(r.stats.steps <= 10);  // closed-form evaluations: the overflow is met in the first segment
  }
}

// Drive angles 2 pi f t + phi past 2^53 pi are not resolved by a double; both methods must
// still end. (The fuzzer, which now gives the exact method every input, found a loop in the
// exact solver's count of the air's P_def maxima there: n - 1 == n.)
TEST_CASE("huge phases and cycle counts end in bounded time", "[hardening][faults][exact]") {
  // A flight of ~1e16 s under g = 1e-32 while the actuator keeps running (N = 1e30).
  RobotParams floating;
  floating.g = 1e-32;
  SolverOptions aloft;
  aloft.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  aloft.initial_state = State{1.0, 0.0};
  for (const Method m : {Method::cvode, Method::exact}) {
    for (const Actuation& act : {test::drive(8.0, 1e17), test::drive(0.086, 0.3, 0.004, 1e30)}) {
      INFO((m == Method::exact ? "exact" : "cvode") << ": phase " << act.phase << ", cycles " << act.cycles);
      run_bounded(OverflowRow{"huge drive angle", {}, act, {}, ""}, m);
    }
    INFO((m == Method::exact ? "exact" : "cvode") << ": a 1e16 s flight");
    run_bounded(OverflowRow{"long flight", floating, test::drive(1.0, 0.3, 0.004, 1e30), aloft, ""}, m);
  }
}

// The fuzzer's input that hung CVODE's root search: at the apex the velocity root function was
// a subnormal 7e-315 (the actuator term of a subnormal amplitude), and CVODE's sign test by
// products (g_lo * g_mid < 0) underflowed to 0, so the search never ended.
TEST_CASE("a subnormal amplitude at an apex ends in bounded time", "[hardening][faults]") {
  RobotParams robot;
  robot.g = 88473.6;
  robot.e = 1.2207031250000001e-05;
  SolverOptions options;
  options.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  options.rtol = 0.00032768;
  options.atol = 3.2768e-06;
  options.max_steps = 5524;
  options.max_events = 1437;
  options.time_after_stop = 32768.0;
  options.initial_state = State{-5.0223179465234207e-166, 819.2};
  const Actuation act = test::drive(11.0, 1.0, 1.7888035636158737e-315);
  const JumpResult cvode = run_bounded(OverflowRow{"subnormal amplitude", robot, act, options, ""}, Method::cvode);
  const JumpResult exact = run_bounded(OverflowRow{"subnormal amplitude", robot, act, options, ""}, Method::exact);
  CHECK(cvode.status == Status::ok);
  CHECK(exact.status == Status::ok);
  CHECK(cvode.n_flights == exact.n_flights);
  CHECK(cvode.events.size() == exact.events.size());
}

// The fuzzer's input that hung the substrate solver: a 36 mg platform, left ringing at 1e-156 m in
// the air, where SUNDIALS' sign products of its extremes root underflowed; ARKODE then returned
// the same two times 1e-14 s apart forever (Adams failed its root search). Now the extremes root
// is of O(1) size and the flight runs on to max_steps, on every non-stiff integrator.
TEST_CASE("a platform ringing at 1e-156 m in the air ends at max_steps, not in a loop", "[hardening][faults][substrate]") {
  RobotParams robot;
  robot.m_a = 5.896445737027118e-306;
  robot.zeta = 0.01;
  CompliantPlatform platform;
  platform.m_s = 3.5949707031249998e-05;
  platform.k_s = 5800.0;
  robot.substrate = platform;
  SolverOptions options;
  options.rtol = 0.00032768;
  options.atol = 3.2768e-06;
  options.max_steps = 5000;
  options.max_events = 1437;
  options.time_after_stop = 32768.0;
  options.initial_state = State{-32.768000000000001, 3276.8000000000002};
  const Actuation act = test::drive(11.0, 1.0);
  for (const NonstiffScheme scheme : {NonstiffScheme::erk_dormand_prince, NonstiffScheme::cvode_adams}) {
    options.nonstiff = scheme;
    INFO("non-stiff scheme " << int(scheme));
    const JumpResult r = run_bounded(OverflowRow{"ringing platform", robot, act, options, ""}, Method::cvode);
    CHECK(r.status == Status::step_limit);
    CHECK(r.stats.steps == 5000);
    CHECK(r.n_flights == 1);
  }
}

// ---------------------------------------------------------------------------------------------
// Each fault inside a sweep whose other rows are normal.

TEST_CASE("faults in a sweep: step_limit rows beside ok rows", "[hardening][faults][sweep]") {
  Grid g;
  g.frequency = {8.0, 11.0, 14.0};
  g.phase = {0.0, M_PI / 2};
  g.cycles = {1.0, 200.0};  // 200 cycles need ~6000 steps
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.max_steps = 2000;
  for (const Method m : kMethods) {
    INFO(method_name(m));
    const SolverOptions om = with_method(m, o);
    const SweepResult r = run_sweep(g, {}, om, threads(3));
    check_rows_match_standalone(g, r, {}, om);
    if (m == Method::cvode) {
      CHECK(count_status(r, Status::step_limit) == 6);
      CHECK(count_status(r, Status::ok) == 6);
    }
  }
}

TEST_CASE("faults in a sweep: event_limit rows of an endlessly bouncing robot beside ok rows",
          "[hardening][faults][sweep]") {
  const double f0 = RobotParams{}.natural_frequency();
  Grid g;
  g.frequency = {0.9 * f0, f0, 1.1 * f0};
  g.phase = {M_PI / 2};
  g.cycles = {1.0, 200.0};
  g.robots = {RobotParams{}, bouncy()};
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.max_events = 60;
  for (const Method m : kMethods) {
    INFO(method_name(m));
    const SolverOptions om = with_method(m, o);
    const SweepResult r = run_sweep(g, {}, om, threads(2));
    check_rows_match_standalone(g, r, {}, om);
    // Rows: robot 0 then 1, N = 1 then 200, three frequencies each.
    for (std::size_t i = 0; i < r.size(); ++i) {
      const bool long_drive = g.at(i).actuation.cycles == 200.0;
      INFO("row " << i);
      CHECK((r.status[i] == Status::event_limit) == long_drive);
      if (!long_drive) CHECK(r.status[i] == Status::ok);
    }
  }
}

TEST_CASE("faults in a sweep: a time_limit row beside ok rows", "[hardening][faults][sweep]") {
  const double f0 = RobotParams{}.natural_frequency();
  Grid g;
  g.frequency = {f0};
  g.phase = {M_PI / 2};
  g.amplitude = {0.001, 0.004};
  g.robots = {RobotParams{}, undamped()};
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.time_after_stop = 0.01;
  for (const Method m : kMethods) {
    INFO(method_name(m));
    const SolverOptions om = with_method(m, o);
    const SweepResult r = run_sweep(g, {}, om, threads(2));
    check_rows_match_standalone(g, r, {}, om);
    CHECK(r.status == std::vector<Status>{Status::ok, Status::ok, Status::ok, Status::time_limit});
    CHECK(r.messages.at(3) == "still on the ground at the time limit");
  }
}

TEST_CASE("faults in a sweep: CVODE failures keep their row and flag beside ok rows", "[hardening][faults][sweep]") {
  RobotParams heavy_gravity;
  heavy_gravity.g = 1e300;
  Grid g;
  g.frequency = {6.0, 8.0, 12.0, 16.0};
  g.phase = {0.0, 1.0, 2.0};
  g.robots = {RobotParams{}, heavy_gravity, RobotParams{}};
  SolverOptions cvode;
  cvode.method = Method::cvode;
  const SweepResult r = run_sweep(g, {}, cvode, threads(3));
  check_rows_match_standalone(g, r, {}, cvode);
  for (std::size_t i = 0; i < r.size(); ++i) {
    INFO("row " << i);
    if (g.at(i).robot == 1) {
      CHECK(r.status[i] == Status::solver_failure);
      CHECK_THAT(r.messages.at(i), Catch::StartsWith("CV_RTFUNC_FAIL: "));
    } else {
      CHECK(r.status[i] == Status::ok);
    }
  }
  CHECK(r.messages.size() == 12);
  // An absurd tolerance fails every CVODE row with its flag, and the sweep still completes.
  SolverOptions absurd;
  absurd.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  absurd.rtol = 1e-300;
  absurd.atol = 1e-300;
  Grid one;
  one.frequency = {8.0, 12.0};
  const SweepResult all = run_sweep(one, {}, absurd, threads(2));
  CHECK(all.n_done == 2);
  CHECK(count_status(all, Status::solver_failure) == 2);
  for (const auto& [index, text] : all.messages) CHECK_THAT(text, Catch::StartsWith("CV_TOO_MUCH_ACC"));
}
