// The CVODE path against closed forms and conservation laws.
#include <catch2/catch.hpp>

#include <cmath>

#include "core_support.hpp"

using namespace liftoff;
using liftoff::test::drive;

namespace {

// A robot that starts airborne with the actuator at rest (A = 0) for a long T = N/f.
JumpResult passive_case(const RobotParams& robot, State start, bool trajectory = false, double dt = 1e-4) {
  SolverOptions o = test::reference_options();
  o.initial_state = start;
  o.trajectory = trajectory;
  o.sample_interval = dt;
  return simulate(robot, drive(1.0, 0.0, 0.0, 1.0), o);
}

}  // namespace

TEST_CASE("an integrated flight is ballistic: apex = x0 + v0^2 / 2g to 1e-9", "[physics]") {
  const RobotParams robot;
  for (const State start : {State{0.01, 0.5}, State{0.002, 1.2}, State{0.03, 0.05}}) {
    const JumpResult r = passive_case(robot, start);
    REQUIRE(r.status == Status::ok);
    REQUIRE(!r.flights.empty());
    const double expected = start.x + start.v * start.v / (2.0 * robot.g);
    CHECK(r.flights.front().apex == Approx(expected).epsilon(1e-9));
    CHECK(r.flights.front().t_apex == Approx(start.v / robot.g).epsilon(1e-9));
  }
}

TEST_CASE("a flight with the actuator running follows the closed form", "[physics]") {
  // In the air, x'' = -(m_a/m) x_a'' - g integrates to
  // x(t) = x0 + v0 tau - g tau^2/2 - (m_a/m) (x_a(t) - x_a(t0) - x_a'(t0) tau).
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  const Actuation act = drive(0.72 * f0, M_PI / 2);
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.trajectory = true;
  o.sample_interval = 1e-4;
  const JumpResult r = simulate(robot, act, o);
  REQUIRE(r.mode == Mode::stutter);
  const Flight& hop = r.flights.front();
  REQUIRE(hop.t_touchdown < act.duration());
  const double ma_m = robot.m_a / robot.mass(), t0 = hop.t_liftoff, v0 = hop.v_takeoff;
  int checked = 0;
  const Trajectory& tr = r.trajectory;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (!(tr.t[i] > t0 && tr.t[i] < hop.t_touchdown)) continue;
    const double tau = tr.t[i] - t0;
    const double x = v0 * tau - 0.5 * robot.g * tau * tau -
                     ma_m * (act.position(tr.t[i]) - act.position(t0) - act.velocity(t0) * tau);
    CHECK(tr.x[i] == Approx(x).margin(1e-12));
    ++checked;
  }
  CHECK(checked > 500);
}

TEST_CASE("free oscillation on the ground has the damped period and decay", "[physics]") {
  RobotParams robot;
  robot.zeta = 0.05;
  const double w0 = std::sqrt(robot.k / robot.mass());
  const double period = 2.0 * M_PI / (w0 * std::sqrt(1.0 - 0.05 * 0.05));
  const double rest = robot.rest_position();
  // 0.3 mm below rest: the spring never unloads (mg/k = 0.55 mm), so it stays on the ground.
  const JumpResult r = passive_case(robot, State{rest - 3e-4, 0.0}, true, 2e-6);
  REQUIRE(r.n_flights == 0);
  // Maxima of x: v crosses 0 downward; locate each crossing by linear interpolation.
  const Trajectory& tr = r.trajectory;
  std::vector<double> t_max, x_max;
  for (std::size_t i = 1; i < tr.size(); ++i) {
    if (tr.t[i] > 1.0) break;  // the actuator stops at T = 1 s
    if (tr.v[i - 1] > 0.0 && tr.v[i] <= 0.0 && tr.t[i] > tr.t[i - 1]) {
      const double s = tr.v[i - 1] / (tr.v[i - 1] - tr.v[i]);
      t_max.push_back(tr.t[i - 1] + s * (tr.t[i] - tr.t[i - 1]));
      x_max.push_back(std::max(tr.x[i - 1], tr.x[i]) - rest);
    }
  }
  REQUIRE(t_max.size() >= 8);
  const double measured = (t_max.back() - t_max.front()) / double(t_max.size() - 1);
  CHECK(measured == Approx(period).epsilon(1e-7));
  // Successive maxima shrink by exp(-zeta w0 T_d) (sampling error of a maximum ~ (w dt)^2/2).
  const double decay = std::exp(-0.05 * w0 * period);
  for (std::size_t i = 1; i < x_max.size(); ++i) CHECK(x_max[i] / x_max[i - 1] == Approx(decay).epsilon(1e-6));
}

TEST_CASE("a passive drop: each touchdown multiplies the speed by e and loses (1 - e^2) of the energy", "[physics]") {
  RobotParams robot;
  robot.zeta = 0.0;  // no damping: the ground phase returns the landing speed
  robot.e = 0.8;
  const double m = robot.mass(), g = robot.g, e = robot.e;
  const JumpResult r = passive_case(robot, State{0.02, 0.0});
  REQUIRE(r.status == Status::ok);
  std::vector<Event> touchdowns;
  for (const Event& ev : r.events)
    if (ev.kind == EventKind::touchdown) touchdowns.push_back(ev);
  REQUIRE(touchdowns.size() >= 3);
  for (std::size_t i = 0; i < touchdowns.size(); ++i) {
    const Event& td = touchdowns[i];
    CHECK(td.after.v == e * td.before.v);  // the reset is exact
    // The fall from apex h lands at sqrt(2 g h).
    const double h = r.flights[i].apex;
    CHECK(-td.before.v == Approx(std::sqrt(2.0 * g * h)).epsilon(1e-9));
    if (i + 1 < r.flights.size()) {
      const double h_next = r.flights[i + 1].apex;
      CHECK(r.flights[i + 1].v_takeoff == Approx(-td.after.v).epsilon(1e-9));
      CHECK(h_next / h == Approx(e * e).epsilon(1e-8));
      // Energy lost at the collision, (1 - e^2) m v^2 / 2, is the drop in apex energy m g dh.
      CHECK(m * g * (h - h_next) == Approx((1 - e * e) * 0.5 * m * td.before.v * td.before.v).epsilon(1e-8));
    }
  }
}

TEST_CASE("Eq. 2: take-off velocity at phi = 3 pi/2 with c = 0 and a light rod", "[physics][paper]") {
  RobotParams robot;
  robot.m_p = 1e-7;  // the paper's limit m_a = m
  robot.zeta = 0.0;
  const double f0 = robot.natural_frequency(), A = 0.004;
  for (const double ratio : {1.3, 1.6, 2.0}) {
    const double f = ratio * f0;
    const Actuation act = drive(f, 1.5 * M_PI, A);
    const JumpResult r = simulate(robot, act);
    REQUIRE(r.n_flights >= 1);
    const double t = r.t_first_liftoff;
    REQUIRE(t < act.duration());  // the formula is for lift-off while the actuator runs
    const double xA_dot = r.flights.front().v_takeoff + act.velocity(t);
    const double eq2 = 2 * M_PI * A * f * f / (f0 * f0 - f * f) * f0 *
                       (-std::sin(2 * M_PI * f0 * t) + (f0 / f) * std::sin(2 * M_PI * f * t));
    CHECK(xA_dot == Approx(eq2).epsilon(1e-6));
  }
}

TEST_CASE("lab-frame peak deformation power matches 4 pi^3 (m_a m_p/m) A^2 f^3 with the centre of mass at rest",
          "[physics][paper]") {
  // The lab frame's P_def adds the centre of mass's own kinetic-energy rate, which vanishes when no
  // external force accelerates it: airborne, g -> 0. The search over the trajectory then meets the
  // closed form, an independent check of it.
  RobotParams robot;
  robot.g = 1e-9;
  const double A = 0.004, m = robot.mass();
  for (const double f : {5.0, 10.0, 20.0}) {
    SolverOptions o;
    o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
    o.initial_state = State{0.05, 0.0};
    const JumpResult r = simulate(robot, drive(f, 0.3, A), o);
    const double expected = 4 * std::pow(M_PI, 3) * robot.m_a * robot.m_p / m * A * A * f * f * f;
    CHECK(r.peak_power_lab == Approx(expected).epsilon(1e-9));
  }
}

TEST_CASE("peak_power (centre-of-mass frame) is 4 pi^3 (m_a m_p/m) A^2 f^3 for N >= 1/2, and the sampled maximum else",
          "[physics][paper]") {
  // P_def = mu x_a' x_a'' depends on the actuator alone, so it is the same on the ground, in the air
  // and for either method. Checked against the closed form, and for drives too short to span a
  // maximum against a dense sampling of mu x_a' x_a'' (with the ends' limits), which cannot miss
  // an interior maximum by more than its curvature times the spacing squared.
  const RobotParams robot;
  const double mu = robot.m_a * robot.m_p / robot.mass(), f0 = robot.natural_frequency();
  for (const Method method : {Method::cvode, Method::exact}) {
    SolverOptions o;
    o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
    o.method = method;
    for (const double ratio : {0.72, 1.0, 1.55}) {
      for (const double phi : {0.0, M_PI / 2, 1.5 * M_PI, 5.9}) {
        for (const double cycles : {0.5, 1.0, 2.5, 0.05, 0.2}) {
          const double f = ratio * f0, A = 0.004;
          const Actuation act = drive(f, phi, A, cycles);
          const JumpResult r = simulate(robot, act, o);
          INFO("f/f0 " << ratio << ", phi " << phi << ", N " << cycles);
          if (cycles >= 0.5) {
            CHECK(r.peak_power == Approx(4 * std::pow(M_PI, 3) * mu * A * A * f * f * f).epsilon(1e-14));
            continue;
          }
          double sampled = 0.0;
          const int n = 200000;
          for (int i = 0; i <= n; ++i) {
            const double t = act.duration() * i / n;
            sampled = std::max(sampled, mu * act.velocity(t) * act.acceleration(t));
          }
          CHECK(r.peak_power == Approx(sampled).epsilon(1e-9).margin(1e-12));
        }
      }
    }
  }
}

TEST_CASE("work equals the integral of the external power over the stroke", "[physics]") {
  // JumpResult::work comes from the work-energy theorem on the centre of mass; integrate
  // P_ext = F_ext v_cm from the trajectory (trapezoid, fine samples) as an independent check.
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  for (const double ratio : {0.72, 1.5}) {
    const Actuation act = drive(ratio * f0, M_PI / 2);
    SolverOptions o;
    o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
    o.trajectory = true;
    o.sample_interval = 2e-6;
    const JumpResult r = simulate(robot, act, o);
    const Trajectory& tr = r.trajectory;
    double integral = 0.0;
    for (std::size_t i = 1; i < tr.size() && tr.t[i] <= act.duration(); ++i)
      integral += 0.5 * (tr.p_ext[i] + tr.p_ext[i - 1]) * (tr.t[i] - tr.t[i - 1]);
    CHECK(r.work == Approx(integral).epsilon(1e-6));
  }
}

TEST_CASE("every lift-off and touchdown is located on x = 0 to atol", "[events]") {
  const RobotParams robot;
  SolverOptions o;
  o.method = Method::cvode;  // to atol: CVODE's event location
  Simulator sim(o);
  JumpResult r;
  int events = 0;
  for (int i = 0; i < 112; i += 5) {
    for (int j = 0; j < 60; j += 3) {
      sim.run(robot, drive(test::paper_frequency(i), test::paper_phase(j)), r);
      for (const Event& ev : r.events) {
        if (ev.kind != EventKind::liftoff && ev.kind != EventKind::touchdown) continue;
        CHECK(std::fabs(ev.before.x) <= o.atol);
        ++events;
      }
    }
  }
  CHECK(events > 500);
}

TEST_CASE("a hop inside one integrator step is still found", "[events]") {
  // Paper-grid cases whose first hop is shorter than a ground step (90 nm apex, 0.26 ms at
  // f = 7.67 Hz, phi = 13 pi / 10): missing it would make a stutter jump look single.
  const RobotParams robot;
  struct Case { int i, j; Mode mode; };
  for (const Case c : {Case{23, 39, Mode::stutter}, Case{1, 53, Mode::stutter}, Case{78, 7, Mode::single}}) {
    const Actuation act = drive(test::paper_frequency(c.i), test::paper_phase(c.j));
    const JumpResult ref = simulate(robot, act, test::reference_options());
    const JumpResult r = simulate(robot, act);
    bool tiny = false;
    for (const Flight& f : ref.flights) tiny = tiny || f.apex < 1e-6;
    REQUIRE(tiny);
    CHECK(r.mode == c.mode);
    CHECK(r.n_flights == ref.n_flights);
    CHECK(r.h_max == Approx(ref.h_max).epsilon(1e-7));
  }
}

TEST_CASE("events carry the state just before and after their jumps", "[events]") {
  const RobotParams robot;
  const double ma_m = robot.m_a / robot.mass();
  const Actuation act = drive(9.0, 2.0);
  const JumpResult r = simulate(robot, act);
  REQUIRE(r.events.front().kind == EventKind::start);
  const Event& start = r.events.front();
  CHECK(start.before.x == robot.rest_position());
  CHECK(start.after.v - start.before.v == Approx(-ma_m * act.velocity(0.0)).epsilon(1e-15));
  bool stopped = false;
  for (const Event& ev : r.events) {
    if (ev.kind == EventKind::actuator_stop) {
      stopped = true;
      CHECK(ev.t == act.duration());
      CHECK(ev.after.v - ev.before.v == Approx(ma_m * act.velocity(act.duration())).epsilon(1e-12));
    }
    if (ev.kind == EventKind::touchdown) CHECK(ev.after.v == robot.e * ev.before.v);
  }
  CHECK(stopped);
  for (std::size_t i = 1; i < r.events.size(); ++i) CHECK(r.events[i].t >= r.events[i - 1].t);
}
