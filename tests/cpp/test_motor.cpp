// The motor's force, power and work (MODEL.md, "The motor"): closed forms in the air, the energy
// balance on random waveforms with both methods, and the peaks against the sampled trajectory.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "core_support.hpp"
#include "liftoff/simulate.hpp"
#include "waveform_support.hpp"

using namespace liftoff;
using liftoff::test::drive;

namespace {

// A C1 piecewise cubic (Hermite) through random knots, with random end slopes (impulses at the
// start and the stop) and, at some knots, a jump of the slope (an impulse there).
PiecewisePolynomial random_hermite(std::mt19937& rng, double T, int pieces, double amp, double slope) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::bernoulli_distribution kink(0.3);
  PiecewisePolynomial p;
  p.coefficients.assign(4, std::vector<double>(std::size_t(pieces)));
  std::vector<double> x(std::size_t(pieces) + 1), left(x.size()), right(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    p.breakpoints.push_back(T * double(i) / pieces);
    x[i] = amp * u(rng);
    left[i] = right[i] = slope * u(rng);
    if (kink(rng)) right[i] = slope * u(rng);
  }
  for (std::size_t i = 0; i < std::size_t(pieces); ++i) {
    const double h = p.breakpoints[i + 1] - p.breakpoints[i], v0 = right[i], v1 = left[i + 1];
    p.coefficients[0][i] = (2.0 * (x[i] - x[i + 1]) + h * (v0 + v1)) / (h * h * h);
    p.coefficients[1][i] = (3.0 * (x[i + 1] - x[i]) - h * (2.0 * v0 + v1)) / (h * h);
    p.coefficients[2][i] = v0;
    p.coefficients[3][i] = x[i];
  }
  return p;
}

// A random waveform of family `family` (0 sine, 1 harmonics, 2 ppoly) around the robot's f0.
Waveform random_waveform(std::mt19937& rng, int family, double f0) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double f = f0 * (0.5 + 2.0 * u(rng));
  if (family == 0) return Waveform(drive(f, 2.0 * M_PI * u(rng), 0.001 + 0.005 * u(rng), 0.5 * (1 + int(4 * u(rng)))));
  if (family == 1) {
    Harmonics h;
    h.frequency = f;
    h.cycles = 1.0 + 0.5 * int(2 * u(rng));
    const int K = 1 + int(4 * u(rng));
    for (int k = 1; k <= K; ++k) {
      h.amplitudes.push_back(0.004 * (2.0 * u(rng) - 1.0) / k);
      h.phases.push_back(2.0 * M_PI * u(rng));
    }
    return Waveform(h);
  }
  return Waveform(random_hermite(rng, 1.0 / f, 2 + int(6 * u(rng)), 0.004, 0.004 * 2.0 * M_PI * f));
}

// The mechanical energy with the actuator at x_a, x_a' = u: both masses' kinetic energy, gravity
// on the centre of mass, and the spring while it touches the ground.
double energy(const RobotParams& r, State s, double xa, double u) {
  const double m = r.mass();
  return 0.5 * r.m_p * s.v * s.v + 0.5 * r.m_a * (s.v + u) * (s.v + u) + m * r.g * (s.x + r.m_a / m * xa) +
         (s.x < 0.0 ? 0.5 * r.k * s.x * s.x : 0.0);
}

struct Balance {
  double delta_e, touchdowns, damper;
};

// motor_work's independent counterpart: the energy change from 0- to T+ and the touchdowns'
// losses from the events, the damper's dissipation c v^2 on the ground by the trapezoid rule over
// the trajectory's rows up to T.
Balance balance(const RobotParams& r, const Waveform& w, const JumpResult& res) {
  const double T = w.duration(), c = r.damping();
  Balance b{0.0, 0.0, 0.0};
  for (const Event& ev : res.events) {
    if (ev.kind == EventKind::start) b.delta_e -= energy(r, ev.before, w.position(0.0), 0.0);
    if (ev.kind == EventKind::actuator_stop) b.delta_e += energy(r, ev.after, w.position(T), 0.0);
    if (ev.kind == EventKind::touchdown && ev.t < T) {
      const double u = w.velocity(ev.t);
      b.touchdowns += energy(r, ev.before, 0.0, u) - energy(r, ev.after, 0.0, u);
    }
  }
  const Trajectory& tr = res.trajectory;
  for (std::size_t i = 0; i + 1 < tr.size() && tr.t[i + 1] <= T; ++i)
    if (tr.on_ground[i] && tr.on_ground[i + 1])
      b.damper += 0.5 * c * (tr.v[i] * tr.v[i] + tr.v[i + 1] * tr.v[i + 1]) * (tr.t[i + 1] - tr.t[i]);
  return b;
}

SolverOptions options_for(Method method) {
  SolverOptions o;
  o.method = method;
  o.rtol = 1e-11;
  o.atol = 1e-14;
  return o;
}

}  // namespace

TEST_CASE("in the air the motor's peaks and work are the sine's closed forms", "[motor]") {
  // Started 1 m up, the robot stays airborne through the cycle: F_m = mu x_a'', P_m = mu x_a'
  // x_a'', so peak_force = mu A w^2, peak_motor_power = mu A^2 w^3 / 2, the work is 0 over the
  // cycle with its two impulses, and the positive work is the start impulse's mu (A w cos phi)^2
  // / 2 plus the two rises of mu x_a'^2 / 2 from 0 to mu (A w)^2 / 2.
  const RobotParams robot;
  const double mu = robot.m_a * robot.m_p / robot.mass();
  for (const Method method : {Method::exact, Method::cvode}) {
    for (const double phi : {0.0, 0.9, M_PI / 2, 4.0}) {
      const Actuation a = drive(12.0, phi, 0.004, 1.0);
      SolverOptions o = options_for(method);
      o.initial_state = State{1.0, 0.0};
      const JumpResult r = simulate(robot, a, o);
      const double w = a.omega(), A = a.amplitude, u0 = A * w * std::cos(phi);
      INFO("method " << to_string(method) << ", phi = " << phi);
      // The exact method's quadrature is set to round-off, CVODE's to its rtol.
      const double tol = method == Method::exact ? 1e-13 : 1e-10;
      CHECK(r.peak_force == Approx(mu * A * w * w).epsilon(1e-12));
      CHECK(r.peak_motor_power == Approx(0.5 * mu * A * A * w * w * w).epsilon(1e-12));
      CHECK(r.motor_work == Approx(0.0).margin(tol * mu * A * A * w * w));
      CHECK(r.positive_work == Approx(mu * A * A * w * w + 0.5 * mu * u0 * u0).epsilon(tol));
      CHECK(r.n_impulses == (std::fabs(u0) > 1e-9 * A * w ? 2 : 0));
    }
  }
}

TEST_CASE("motor_work balances the energy change, the damper and the touchdowns", "[motor]") {
  // 60 random waveforms of each family; the sine with both methods, the others with CVODE.
  // Without damping the balance is exact from the events alone; with it the damper's share comes
  // from a trapezoid rule over rows 2 us apart, good to about 1e-8 of it.
  std::mt19937 rng(20261217);
  RobotParams damped, undamped;
  undamped.zeta = 0.0;
  const double f0 = damped.natural_frequency();
  int checked = 0, flights = 0;
  for (int family = 0; family < 3; ++family) {
    for (int n = 0; n < 60; ++n) {
      const Waveform w = random_waveform(rng, family, f0);
      const RobotParams& robot = n % 2 ? undamped : damped;
      for (const Method method : {Method::exact, Method::cvode}) {
        if (method == Method::exact && family != 0) continue;  // CVODE only, so far
        SolverOptions o = options_for(method);
        o.trajectory = !(n % 2);
        o.sample_interval = 2e-6;
        o.time_after_stop = 1e-3;
        const JumpResult r = simulate(robot, w, o);
        if (r.status != Status::ok && r.status != Status::time_limit) continue;
        const Balance b = balance(robot, w, r);
        const double scale = r.positive_work;
        INFO("family " << w.family() << ", case " << n << ", method " << to_string(method));
        REQUIRE(std::isfinite(r.motor_work));
        if (n % 2) CHECK(r.motor_work == Approx(b.delta_e + b.touchdowns).margin((method == Method::exact ? 1e-12 : 1e-8) * scale));
        else CHECK(r.motor_work == Approx(b.delta_e + b.touchdowns + b.damper).margin(1e-7 * scale));
        CHECK(r.positive_work >= r.motor_work - 1e-15 * scale);
        CHECK(r.positive_work >= 0.0);
        CHECK(r.efficiency == Approx(r.n_flights ? robot.mass() * robot.g * r.h_max / r.positive_work : 0.0).epsilon(1e-14));
        CHECK(r.n_impulses == w.n_impulses());
        ++checked;
        flights += r.n_flights > 0;
      }
    }
  }
  CHECK(checked >= 230);
  CHECK(flights >= 60);  // the jumps' touchdowns are part of what is checked
}

TEST_CASE("the exact method and CVODE agree on the motor's peaks and work", "[motor][exact]") {
  const RobotParams robot;
  std::mt19937 rng(7);
  const double f0 = robot.natural_frequency();
  for (int n = 0; n < 100; ++n) {
    const Waveform w = random_waveform(rng, 0, f0);
    const JumpResult e = simulate(robot, w, options_for(Method::exact));
    const JumpResult c = simulate(robot, w, options_for(Method::cvode));
    INFO("case " << n << ": f = " << w.sine()->frequency << ", phi = " << w.sine()->phase);
    CHECK(e.peak_force == Approx(c.peak_force).epsilon(1e-8));
    CHECK(e.peak_motor_power == Approx(c.peak_motor_power).epsilon(1e-8));
    CHECK(e.motor_work == Approx(c.motor_work).margin(1e-8 * e.positive_work));
    CHECK(e.positive_work == Approx(c.positive_work).epsilon(1e-8));
  }
}

TEST_CASE("the peaks bound the trajectory's F_m and P_m and are reached", "[motor]") {
  // The rows up to T, 1 us apart: every |f_motor| and p_motor is at most the peak, and the
  // largest come within the sampling's quadratic error of it.
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  for (const Method method : {Method::exact, Method::cvode}) {
    for (const auto& a : {drive(0.72 * f0, M_PI / 2), drive(1.54 * f0, 1.5 * M_PI), drive(1.1 * f0, 0.3, 0.006, 2.0)}) {
      SolverOptions o = options_for(method);
      o.trajectory = true;
      o.sample_interval = 1e-6;
      o.time_after_stop = 1e-3;
      const JumpResult r = simulate(robot, a, o);
      const Trajectory& tr = r.trajectory;
      // Row 0 is the rest at 0-; the first row at T is the stop's, before its jump (T-).
      double fmax = 0.0, pmax = -HUGE_VAL;
      for (std::size_t i = 1; i < tr.size() && tr.t[i] <= a.duration(); ++i) {
        fmax = std::fmax(fmax, std::fabs(tr.f_motor[i]));
        pmax = std::fmax(pmax, tr.p_motor[i]);
        if (tr.t[i] == a.duration()) break;
      }
      INFO("method " << to_string(method) << ", f = " << a.frequency << ", phi = " << a.phase);
      CHECK(fmax <= r.peak_force * (1 + 1e-12));
      CHECK(fmax >= r.peak_force * (1 - 1e-6));
      CHECK(pmax <= r.peak_motor_power * (1 + 1e-12));
      CHECK(pmax >= r.peak_motor_power * (1 - 1e-6));
      // The rest before the start carries the actuator's weight.
      CHECK(tr.f_motor[0] == Approx(robot.m_a * robot.g).epsilon(1e-12));
    }
  }
}

TEST_CASE("the motor off leaves every other field unchanged", "[motor]") {
  const RobotParams robot;
  for (const Method method : {Method::exact, Method::cvode}) {
    SolverOptions on = options_for(method), off = on;
    off.motor = false;
    const Actuation a = drive(14.0, 1.0);
    const JumpResult r1 = simulate(robot, a, on), r2 = simulate(robot, a, off);
    CHECK(r1.h_max == r2.h_max);
    CHECK(r1.peak_power_lab == r2.peak_power_lab);
    CHECK(r1.events.size() == r2.events.size());
    CHECK(r1.stats.steps == r2.stats.steps);
    CHECK(std::isnan(r2.motor_work));
    CHECK(std::isnan(r2.peak_force));
    CHECK(r1.peak_force > 0.0);
  }
}
