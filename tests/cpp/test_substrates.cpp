// Substrates (MODEL.md, "Substrates"): the compliant platform and the granular bed against the
// spec's reference numbers, the limits that must converge (to rigid ground, and to the plastic
// yield of a drag-free bed computed here by an independent integrator), the energy balance with
// the substrate's work, and the refusals by name.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "liftoff/batch.hpp"
#include "liftoff/error.hpp"
#include "liftoff/simulate.hpp"

using namespace liftoff;
using liftoff::test::drive;
using liftoff::test::tight;

namespace {

// The paper's best single jump and its stutter jump (MODEL.md's reference cases).
Actuation single_jump(const RobotParams& r) { return drive(1.55 * r.natural_frequency(), 1.5 * M_PI); }
Actuation stutter_jump(const RobotParams& r) { return drive(0.72 * r.natural_frequency(), 0.5 * M_PI); }

RobotParams on(const Substrate& s, RobotParams r = {}) {
  r.substrate = s;
  return r;
}

CompliantPlatform platform(double m_s, double k_s, double zeta_s) {
  CompliantPlatform p;
  p.m_s = m_s;
  p.k_s = k_s;
  p.zeta_s = zeta_s;
  return p;
}

GranularBed bed(double k_g, double b_g = 200.0) {
  GranularBed b;
  b.k_g = k_g;
  b.b_g = b_g;
  return b;
}

// The drag-free limit of the bed (b_g -> 0): a quasi-static plastic yield, the bed's force k_g z
// while the foot sinks, integrated here on its own by classical Runge-Kutta with a fixed step
// for a robot driven by a sine. While compressed the foot is held unless the spring-damper's
// force would exceed k_g z; then, with damping c, it sinks at z' = Q / c (Q as in granular.cpp),
// or without damping it sits at the depth where k (-(x + z)) = k_g z, z = max(z so far, k (-x) /
// (k + k_g)). Lift-off and touchdown at x + z = 0, v <- e v at touchdown. Returns the highest x.
double plastic_yield_height(const RobotParams& r, double k_g, const Actuation& a) {
  const double m = r.mass(), k = r.k, c = r.damping(), g = r.g, mam = r.m_a / m, w = a.omega(), A = a.amplitude,
               T = a.duration();
  double z = m * g / k_g, x = -m * g / k - z, v = -mam * A * w * std::cos(a.phase);
  bool ground = true, stopped = false;
  double t = 0.0, top = -HUGE_VAL;
  const double dt = 2e-7;
  // The foot's depth and rate at (x, v, z) in the current phase.
  const auto foot = [&](double xs, double vs, double zs, double& rate) {
    rate = 0.0;
    if (!ground) return zs;
    if (c == 0.0) return std::max(zs, -k * xs / (k + k_g));
    rate = std::max(-k * (xs + zs) - c * vs - k_g * zs, 0.0) / c;
    return zs;
  };
  const auto accel = [&](double ts, double xs, double vs, double zs, double& rate) {
    const double xa2 = ts < T ? -A * w * w * std::sin(w * ts + a.phase) : 0.0;
    const double depth = foot(xs, vs, zs, rate);
    const double fs = ground ? -k * (xs + depth) - c * (vs + rate) : 0.0;
    return -mam * xa2 + fs / m - g;
  };
  while (t < T + 2.0) {
    double h = dt;
    if (!stopped && t + h >= T) h = T - t;  // land on the stop exactly
    double r1, r2, r3, r4, unused;
    const double k1x = v, k1v = accel(t, x, v, z, r1);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(t + 0.5 * h, x + 0.5 * h * k1x, v + 0.5 * h * k1v, z + 0.5 * h * r1, r2);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(t + 0.5 * h, x + 0.5 * h * k2x, v + 0.5 * h * k2v, z + 0.5 * h * r2, r3);
    const double k4x = v + h * k3v, k4v = accel(t + h, x + h * k3x, v + h * k3v, z + h * r3, r4);
    const double gap0 = x + foot(x, v, z, unused);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    z = foot(x, v, z + h / 6.0 * (r1 + 2 * r2 + 2 * r3 + r4), unused);
    const double gap1 = x + z;
    t += h;
    if (!stopped && t >= T) {
      stopped = true;
      v += mam * A * w * std::cos(w * T + a.phase);
    }
    if (ground && gap0 < 0.0 && gap1 >= 0.0) {
      ground = false;
    } else if (!ground) {
      top = std::max(top, x);
      if (gap0 > 0.0 && gap1 <= 0.0) {
        if (stopped) break;  // the first touchdown after the stop ends the case
        ground = true;
        v *= r.e;
      }
    }
  }
  return top;
}

// The robot's mechanical energy (both masses' kinetic energy, gravity on the centre of mass, the
// spring while compressed against its base at b) with the actuator at x_a, x_a' = u.
double robot_energy(const RobotParams& r, State s, double b, bool contact, double xa, double u) {
  const double m = r.mass();
  return 0.5 * r.m_p * s.v * s.v + 0.5 * r.m_a * (s.v + u) * (s.v + u) + r.g * m * (s.x + r.m_a / m * xa) +
         (contact ? 0.5 * r.k * (s.x - b) * (s.x - b) : 0.0);
}

// The spring's base (position, velocity) from a row's substrate state.
struct Base {
  double x, v;
};
Base base_of(const RobotParams& r, double sx, double sv) {
  return r.substrate.compliant() ? Base{sx, sv} : Base{-sx, -sv};
}

// motor_work's independent counterpart on a substrate: the robot's energy change from 0- to T+,
// its touchdown losses from the events, the damper's c (v - b')^2 by the trapezoid rule over the
// rows in contact, and the substrate's work (the spring's -F_s b' integrated by CVODE). A foot
// with mass hangs on the spring in the air too: there the spring and the damper act throughout.
double energy_balance(const RobotParams& r, const Actuation& a, const JumpResult& res) {
  const double T = a.duration(), c = r.damping();
  const double m_f = r.substrate.granular() ? r.substrate.granular()->m_f : 0.0;
  const bool carried = m_f > 0.0;
  const Trajectory& tr = res.trajectory;
  const Waveform w(a);
  double sum = res.substrate_work;
  for (const Event& ev : res.events) {
    if (ev.kind == EventKind::start) {
      // At rest the base carries the weight: the platform at -m g / k_s, the foot at m g / k_g deep.
      const double b0 = r.substrate.compliant() ? -r.mass() * r.g / r.substrate.compliant()->k_s
                                                : -r.substrate.granular()->rest_depth((r.mass() + m_f) * r.g);
      sum -= robot_energy(r, ev.before, b0, true, w.position(0.0), 0.0);
    }
    if (ev.kind == EventKind::touchdown && ev.t < T) {
      const double u = w.velocity(ev.t);
      sum += robot_energy(r, ev.before, 0.0, false, 0.0, u) - robot_energy(r, ev.after, 0.0, false, 0.0, u);
    }
  }
  std::size_t last_at_T = 0;
  for (std::size_t i = 0; i < tr.size() && tr.t[i] <= T; ++i) last_at_T = i;
  const Event& stop = *std::find_if(res.events.begin(), res.events.end(),
                                    [](const Event& e) { return e.kind == EventKind::actuator_stop; });
  const Base bT = base_of(r, tr.substrate_x[last_at_T], tr.substrate_v[last_at_T]);
  sum += robot_energy(r, stop.after, bT.x,
                      carried || stop.after.x < bT.x || (stop.after.x == bT.x && tr.on_ground[last_at_T]), w.position(T), 0.0);
  for (std::size_t i = 0; i + 1 < tr.size() && tr.t[i + 1] <= T; ++i) {
    if (!carried && !(tr.on_ground[i] && tr.on_ground[i + 1])) continue;
    const double d0 = tr.v[i] - base_of(r, tr.substrate_x[i], tr.substrate_v[i]).v;
    const double d1 = tr.v[i + 1] - base_of(r, tr.substrate_x[i + 1], tr.substrate_v[i + 1]).v;
    sum += 0.5 * c * (d0 * d0 + d1 * d1) * (tr.t[i + 1] - tr.t[i]);
  }
  return sum;
}

std::string refusal(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("a platform of the robot's mass and stiffness halves the paper's jumps", "[substrate][compliant]") {
  // MODEL.md's reference: m_s = m, k_s = k, zeta_s = 0.05 gives 18.3 mm (single) and 12.6 mm
  // (stutter), from an independent reference.
  const RobotParams rigid;
  const RobotParams r = on(platform(rigid.mass(), rigid.k, 0.05));
  const JumpResult single = simulate(r, single_jump(r), tight()), stutter = simulate(r, stutter_jump(r), tight());
  CHECK(single.h_max == Approx(18.3e-3).margin(0.05e-3));
  CHECK(stutter.h_max == Approx(12.6e-3).margin(0.05e-3));
  CHECK(single.mode == Mode::single);
  CHECK(stutter.mode == Mode::stutter);
  CHECK(single.method == Method::cvode);
  // The platform sinks under the push and rings: its deepest point below its unloaded
  // equilibrium is beyond its rest under the robot (m g / k_s), and it did work.
  for (const JumpResult* res : {&single, &stutter}) {
    CHECK(res->z_max > rigid.mass() * rigid.g / rigid.k);
    CHECK(res->platform_peak > 0.0);
    CHECK(res->substrate_work > 0.0);
    CHECK(res->status == Status::ok);
  }
}

TEST_CASE("the default granular bed destroys the stutter jump", "[substrate][granular]") {
  // MODEL.md's reference: phi = pi/2, f = 0.72 f0 on the default bed is a single hop of 1.6 mm.
  const RobotParams r = on(GranularBed{});
  const JumpResult stutter = simulate(r, stutter_jump(r), tight());
  CHECK(stutter.h_max == Approx(1.6e-3).margin(0.05e-3));
  CHECK(stutter.mode == Mode::single);
  // The best single jump's push sinks the foot: the bed sits at its yield under the robot's
  // weight, so every push beyond it intrudes (see docs/substrates.md on MODEL.md's 35.9 mm).
  const JumpResult single = simulate(r, single_jump(r), tight());
  const double z0 = GranularBed{}.rest_depth(r.mass() * r.g);
  CHECK(single.z_max > z0 + 3e-3);
  CHECK(single.h_max < 0.5 * simulate(RobotParams{}, single_jump(r), tight()).h_max);
  CHECK(std::isnan(single.platform_peak));
}

TEST_CASE("a stiff, heavy platform and a stiff bed approach rigid ground", "[substrate][limits]") {
  const RobotParams rigid;
  for (const Actuation& a : {single_jump(rigid), stutter_jump(rigid)}) {
    const double h = simulate(rigid, a, tight()).h_max;
    double last = HUGE_VAL;
    // (k_s, m_s) to (1e9, 1e6): the platform's give m g / k_s and its ringing vanish.
    for (const double scale : {1e2, 1e4, 1e6}) {
      const JumpResult res = simulate(on(platform(scale, 1e3 * scale, 0.05)), a, tight());
      const double err = std::fabs(res.h_max - h) / h;
      INFO("m_s = " << scale << ", rigid h = " << h << ", platform h = " << res.h_max);
      CHECK(err < last);
      last = err;
    }
    CHECK(last < 2e-5);
    // k_g to 1e9: the foot's rest depth m g / k_g and its intrusion vanish.
    last = HUGE_VAL;
    for (const double k_g : {1e5, 1e7, 1e9}) {
      const JumpResult res = simulate(on(bed(k_g)), a, tight());
      const double err = std::fabs(res.h_max - h) / h;
      INFO("k_g = " << k_g << ", rigid h = " << h << ", bed h = " << res.h_max);
      CHECK(err < last);
      last = err;
      if (k_g == 1e9) CHECK(res.mode == simulate(rigid, a, tight()).mode);
    }
    CHECK(last < 1e-5);
    // MODEL.md: k_g = 1e8 is within 6e-5 of rigid (the reference's figure is the stutter jump's;
    // the single jump's is 7.5e-5, the foot's rest depth m g / k_g = 3.2e-8 m being most of it).
    CHECK(std::fabs(simulate(on(bed(1e8)), a, tight()).h_max - h) < (a.phase < M_PI ? 6e-5 : 8e-5) * h);
  }
}

TEST_CASE("a drag-free bed (b_g to 0) approaches the quasi-static plastic yield", "[substrate][limits]") {
  // The damped robot on the quasi-static bed, and the undamped one (where the intrusion speed
  // sqrt(Q / b_g) is not Lipschitz at Q = 0, and a small b_g takes CVODE many short steps).
  const RobotParams damped;
  RobotParams undamped;
  undamped.zeta = 0.0;
  struct Case {
    const RobotParams* robot;
    Actuation a;
    double k_g;
    std::vector<double> b_g;
    double tol;
  };
  const double f0 = damped.natural_frequency();
  std::vector<Case> cases;
  for (const Actuation& a : {single_jump(damped), stutter_jump(damped), drive(1.1 * f0, 1.0)})
    for (const double k_g : {2000.0, 20000.0}) cases.push_back({&damped, a, k_g, {1.0, 1e-2, 1e-4}, 1e-5});
  cases.push_back({&undamped, single_jump(undamped), 2000.0, {1.0, 1e-2}, 2e-4});
  for (const Case& c : cases) {
    const double reference = plastic_yield_height(*c.robot, c.k_g, c.a);
    double last = HUGE_VAL;
    for (const double b_g : c.b_g) {
      SolverOptions o = tight();
      o.max_steps = 1000000;
      const JumpResult res = simulate(on(bed(c.k_g, b_g), *c.robot), c.a, o);
      REQUIRE(res.status == Status::ok);
      const double err = std::fabs(res.h_max - reference);
      INFO("zeta = " << c.robot->damping_ratio() << ", f = " << c.a.frequency << ", k_g = " << c.k_g << ", b_g = " << b_g
                     << ": " << res.h_max << " against the plastic yield's " << reference);
      // Not worse as b_g falls, down to the reference's own accuracy (about 1e-7 m: its fixed step
      // meets the switches' kinks); a first hop that ends before the foot sinks is the same for
      // any b_g.
      CHECK(err <= last + 2e-7);
      last = err;
    }
    CHECK(last < c.tol * reference);
  }
}

TEST_CASE("motor_work balances the robot's energy, the damper, the touchdowns and the substrate's work",
          "[substrate][motor]") {
  std::mt19937 rng(151215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  RobotParams damped, undamped;
  undamped.zeta = 0.0;
  const double f0 = damped.natural_frequency(), m = damped.mass();
  int checked = 0, flights = 0, feet = 0;
  for (int n = 0; n < 40; ++n) {
    const RobotParams& robot = n % 2 ? undamped : damped;
    // Platforms, massless feet, and feet with mass (every fourth from the 20th on).
    Substrate s;
    if (n % 4 < 2) {
      s = platform(m * (0.3 + 2.0 * u(rng)), damped.k * (0.3 + 3.0 * u(rng)), 0.1 * u(rng));
    } else {
      GranularBed b = bed(500.0 + 20000.0 * u(rng), 20.0 + 400.0 * u(rng));
      if (n >= 20 && n % 4 == 3) {
        b.m_f = 0.005 + 0.1 * u(rng);
        b.alpha = 5.0 * u(rng);
        b.m_add_max = 0.05 * u(rng);
      }
      s = b;
    }
    const RobotParams r = on(s, robot);
    const Actuation a = drive(f0 * (0.5 + 2.0 * u(rng)), 2.0 * M_PI * u(rng), 0.001 + 0.005 * u(rng), 0.5 * (1 + int(4 * u(rng))));
    SolverOptions o = tight();
    o.trajectory = true;
    o.sample_interval = 2e-6;
    o.time_after_stop = 1e-3;
    const JumpResult res = simulate(r, a, o);
    if (res.status != Status::ok && res.status != Status::time_limit) continue;
    INFO("case " << n << " on " << s.name() << ", f = " << a.frequency << ", phi = " << a.phase);
    REQUIRE(res.trajectory.substrate_x.size() == res.trajectory.size());
    // Undamped, the balance is CVODE's to its tolerance; damped, the trapezoid's to about 1e-7.
    const double tol = (n % 2 ? 1e-8 : 1e-6) * res.positive_work;
    CHECK(res.motor_work == Approx(energy_balance(r, a, res)).margin(tol));
    ++checked;
    flights += res.n_flights > 0;
    feet += s.granular() && s.granular()->m_f > 0.0;
  }
  CHECK(checked >= 36);
  CHECK(feet >= 4);
  CHECK(flights >= 10);
}

TEST_CASE("a platform's grazing touch inside one step is not stepped over", "[substrate][compliant]") {
  // The paper grid's case (24, 26) on the study's platform: after the stop the platform, swinging
  // up, meets the falling robot for less than one step (the air's cap is a quarter of the
  // platform's period, 22 ms). At rtol 3e-10 no step end had the gap below 0: without the root on
  // the gap's rate (a minimum below 0) the touchdown was stepped over and the case went on to a
  // later one, at 5.24 mm instead of 2.21. The case ends at that touchdown (rule 1).
  const RobotParams rigid;
  const RobotParams r = on(platform(rigid.mass(), rigid.k, 0.05));
  const Actuation a = drive(2.0 + 28.0 * 24 / 111.0, 2.0 * M_PI * 26 / 60.0);
  const JumpResult reference = simulate(r, a, tight());
  REQUIRE(reference.events.back().kind == EventKind::touchdown);
  CHECK(reference.events.back().t > a.duration());
  CHECK(reference.h_max == Approx(2.214e-3).margin(0.001e-3));
  CHECK(reference.t_end == Approx(0.1274).margin(1e-4));
  for (const double rtol : {1e-5, 1e-7, 3e-10}) {
    SolverOptions o;
    o.method = Method::cvode;
    o.rtol = rtol;
    o.atol = rtol * 3.33e-3;
    const JumpResult res = simulate(r, a, o);
    INFO("rtol " << rtol);
    CHECK(res.n_flights == reference.n_flights);
    CHECK(res.t_end == Approx(reference.t_end).epsilon(1e-4));
    CHECK(res.h_max == Approx(reference.h_max).epsilon(1e-4));
  }
}

TEST_CASE("the foot only sinks, and the trajectory carries the substrate's state", "[substrate][granular]") {
  const RobotParams r = on(GranularBed{});
  SolverOptions o = tight();
  o.trajectory = true;
  o.sample_interval = 1e-4;
  const JumpResult res = simulate(r, stutter_jump(r), o);
  const Trajectory& tr = res.trajectory;
  REQUIRE(tr.substrate_x.size() == tr.size());
  REQUIRE(tr.substrate_v.size() == tr.size());
  for (std::size_t i = 1; i < tr.size(); ++i) {
    // To round-off: Dormand-Prince's interpolant of a constant z comes back within 1e-17 of it.
    CHECK(tr.substrate_x[i] >= tr.substrate_x[i - 1] * (1.0 - 1e-14));
    CHECK(tr.substrate_v[i] >= 0.0);
    // In contact the spring is compressed (x + z <= 0), in the air free (x + z >= 0).
    const double gap = tr.x[i] + tr.substrate_x[i];
    CHECK((tr.on_ground[i] ? gap <= 1e-12 : gap >= -1e-12));
  }
  CHECK(res.z_max == Approx(*std::max_element(tr.substrate_x.begin(), tr.substrate_x.end())).epsilon(1e-12));
  // Rigid ground keeps no substrate columns.
  CHECK(simulate(RobotParams{}, stutter_jump(r), o).trajectory.substrate_x.empty());
}

TEST_CASE("a bed too soft to hold the robot ends with a status, not a hang", "[substrate][granular][hardening]") {
  for (const double k_g : {1e-3, 1.0, 30.0}) {
    SolverOptions o = tight();
    o.max_steps = 20000;
    const JumpResult res = simulate(on(bed(k_g)), drive(10.0, 1.0), o);
    INFO("k_g = " << k_g << ": " << to_string(res.status) << " " << res.message);
    CHECK(std::isfinite(res.t_end));
    CHECK(res.stats.steps <= 20000);
  }
}

// A lift-off at 300 m/s: a flight of 221 s over a platform that rings down to nothing (its
// amplitude reaches 1e-310 m, subnormal, and then 0). The rod flies ballistic after T, so its apex
// and its touchdown on the platform, back at rest at 0, are closed forms of its state at T.
TEST_CASE("a flight long enough for the platform to ring down ends at the ballistic touchdown",
          "[substrate][compliant][hardening]") {
  RobotParams robot = on(platform(1.178, 5800.0, 0.05));
  SolverOptions o = tight();
  o.time_after_stop = 1e4;
  o.max_steps = 100000;
  o.initial_state = State{-1e-3, 300.0};
  for (const NonstiffScheme scheme : {NonstiffScheme::erk_dormand_prince, NonstiffScheme::cvode_adams}) {
    o.nonstiff = scheme;
    const JumpResult res = simulate(robot, drive(11.0, 1.0), o);
    INFO("non-stiff scheme " << int(scheme) << ": " << to_string(res.status) << " " << res.message);
    REQUIRE(res.status == Status::ok);
    REQUIRE(res.n_flights == 1);
    const auto stop = std::find_if(res.events.begin(), res.events.end(),
                                   [](const Event& e) { return e.kind == EventKind::actuator_stop; });
    REQUIRE(stop != res.events.end());
    const double x = stop->after.x, v = stop->after.v, g = robot.g;
    CHECK(res.h_max == Approx(x + v * v / (2.0 * g)).epsilon(1e-10));
    CHECK(res.t_end == Approx(stop->t + (v + std::sqrt(v * v + 2.0 * g * x)) / g).epsilon(1e-10));
  }
}

// The integrators are called with the stop time as tout whether rows are recorded or not: when
// it was the next sample time, CVODE's and ARKODE's first step after each restart read it, and a
// recorded jump differed from the same jump unrecorded by up to 4e-6 of h_max (the bed).
TEST_CASE("recording a trajectory does not change the jump, on any ground", "[substrate][trajectory]") {
  GranularBed heavy;
  heavy.m_f = 0.02;
  const RobotParams grounds[] = {RobotParams{}, on(platform(1.178, 5800.0, 0.05)), on(bed(2000.0)), on(heavy)};
  for (const RobotParams& robot : grounds) {
    for (const Actuation& act : {single_jump(robot), stutter_jump(robot), drive(23.0, 4.0)}) {
      SolverOptions plain;
      plain.method = liftoff::Method::cvode;
      SolverOptions rows = plain;
      rows.trajectory = true;
      rows.sample_interval = 1e-4;
      const JumpResult a = simulate(robot, act, plain), b = simulate(robot, act, rows);
      INFO(robot.substrate.name() << " at f = " << act.frequency);
      CHECK(b.trajectory.t.size() > 100);
      CHECK(a.h_max == b.h_max);
      CHECK(a.t_end == b.t_end);
      CHECK(a.z_max == b.z_max);
      CHECK(a.positive_work == b.positive_work);
      CHECK(a.stats.steps == b.stats.steps);
      CHECK(a.events.size() == b.events.size());
    }
  }
}

TEST_CASE("substrates: auto runs CVODE, exact refuses, batches and sweeps carry them", "[substrate]") {
  const RobotParams r = on(GranularBed{});
  SolverOptions o;
  CHECK(simulate(r, drive(12.0, 1.0), o).method == Method::cvode);
  o.method = Method::exact;
  const std::string message = refusal([&] { simulate(r, drive(12.0, 1.0), o); });
  CHECK(message.find("method = exact") == 0);
  CHECK(message.find("granular") != std::string::npos);
  // One batch over rigid, compliant and granular robots, row by row as each alone.
  const std::vector<RobotParams> robots = {RobotParams{}, on(platform(1.0, 5000.0, 0.05)), r};
  const std::vector<Waveform> waves = {Waveform(drive(12.0, 1.0)), Waveform(drive(20.0, 4.7))};
  SweepOptions two;
  two.threads = 2;
  const SweepResult batch = run_batch(robots, waves, SolverOptions{}, two);
  for (std::size_t i = 0; i < robots.size(); ++i) {
    for (std::size_t j = 0; j < waves.size(); ++j) {
      const JumpResult alone = simulate(robots[i], waves[j]);
      const std::size_t row = i * waves.size() + j;
      CHECK(batch.h_max[row] == alone.h_max);
      CHECK(batch.z_max[row] == alone.z_max);
      CHECK(batch.substrate_work[row] == alone.substrate_work);
      CHECK(std::isnan(batch.platform_peak[row]) == std::isnan(alone.platform_peak));
    }
  }
}

TEST_CASE("substrates: every parameter is refused by name and value", "[substrate][validation]") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  struct Row {
    const char* name;
    std::function<void(RobotParams&, double)> set;
    std::vector<double> bad;
  };
  const auto compliant = [](std::function<void(CompliantPlatform&, double)> f) {
    return [f](RobotParams& r, double v) {
      CompliantPlatform p = platform(1.0, 1000.0, 0.05);
      f(p, v);
      r.substrate = p;
    };
  };
  const auto granular = [](std::function<void(GranularBed&, double)> f) {
    return [f](RobotParams& r, double v) {
      GranularBed b;
      f(b, v);
      r.substrate = b;
    };
  };
  const std::vector<Row> rows = {
      {"substrate.m_s", compliant([](CompliantPlatform& p, double v) { p.m_s = v; }), {nan, inf, 0.0, -1.0}},
      {"substrate.k_s", compliant([](CompliantPlatform& p, double v) { p.k_s = v; }), {nan, -inf, 0.0, -5.0}},
      {"substrate.zeta_s", compliant([](CompliantPlatform& p, double v) { p.zeta_s = v; }), {nan, inf, -0.1}},
      {"substrate.c_s", compliant([](CompliantPlatform& p, double v) { p.zeta_s.reset(); p.c_s = v; }), {nan, inf, -1.0}},
      {"substrate.k_g", granular([](GranularBed& b, double v) { b.k_g = v; }), {nan, inf, 0.0, -2000.0}},
      {"substrate.b_g", granular([](GranularBed& b, double v) { b.b_g = v; }), {nan, inf, 0.0, -1.0}},
      {"substrate.m_f", granular([](GranularBed& b, double v) { b.m_f = v; }), {nan, inf, -0.1}},
      {"substrate.alpha", granular([](GranularBed& b, double v) { b.alpha = v; }), {nan, inf, -2.0}},
      {"substrate.m_add_max", granular([](GranularBed& b, double v) { b.m_add_max = v; }), {nan, -inf, -0.05}},
  };
  for (const Row& row : rows) {
    for (const double value : row.bad) {
      RobotParams r;
      row.set(r, value);
      const std::string message = refusal([&] { simulate(r, drive(10.0, 0.0)); });
      INFO(row.name << " = " << value << ": '" << message << "'");
      CHECK(message.rfind(row.name, 0) == 0);
    }
  }
  // Both platform dampings, or neither.
  CompliantPlatform both = platform(1.0, 1000.0, 0.05);
  both.c_s = 1.0;
  CHECK(refusal([&] { simulate(on(both), drive(10.0, 0.0)); }).find("zeta_s and c_s are both given") != std::string::npos);
  CompliantPlatform neither = platform(1.0, 1000.0, 0.05);
  neither.zeta_s.reset();
  CHECK(refusal([&] { simulate(on(neither), drive(10.0, 0.0)); }).find("neither zeta_s nor c_s") != std::string::npos);
  // The restitution on a substrate is the robot's e, refused as before.
  RobotParams bouncy = on(GranularBed{});
  bouncy.e = 1.5;
  CHECK(refusal([&] { simulate(bouncy, drive(10.0, 0.0)); }).rfind("e = 1.5", 0) == 0);
}

TEST_CASE("substrates: Dormand-Prince and Adams agree on the non-stiff phases", "[substrate][erk]") {
  // NonstiffScheme::automatic runs ERK on the platform and the massless foot's bed (its intrusion
  // too, at the default bed's relaxation rate); each scheme must give the other's results.
  const RobotParams rigid;
  const std::vector<RobotParams> robots = {on(platform(rigid.mass(), rigid.k, 0.05)), on(GranularBed{}), on(bed(1e6))};
  for (const RobotParams& r : robots) {
    long erk_steps = 0, adams_steps = 0;
    for (const Actuation& a : {single_jump(r), stutter_jump(r), drive(7.0, 2.0), drive(25.0, 4.0)}) {
      SolverOptions erk = tight(), adams = tight();
      erk.nonstiff = NonstiffScheme::erk_dormand_prince;
      adams.nonstiff = NonstiffScheme::cvode_adams;
      const JumpResult e = simulate(r, a, erk), d = simulate(r, a, adams);
      INFO(r.substrate.name() << " k_g " << (r.substrate.granular() ? r.substrate.granular()->k_g : 0.0) << ", f = "
                              << a.frequency << ", phi = " << a.phase);
      REQUIRE(e.status == Status::ok);
      REQUIRE(d.status == Status::ok);
      CHECK(e.n_flights == d.n_flights);
      CHECK(e.h_max == Approx(d.h_max).margin(1e-10));
      CHECK(e.z_max == Approx(d.z_max).margin(1e-10));
      CHECK(e.motor_work == Approx(d.motor_work).epsilon(1e-8));
      // At the defaults, within the tolerances' reach (the bed's max error over the paper grid is
      // 3e-10 m for both; docs/arkode.md).
      SolverOptions erk_default, adams_default;
      erk_default.nonstiff = NonstiffScheme::erk_dormand_prince;
      adams_default.nonstiff = NonstiffScheme::cvode_adams;
      const JumpResult ed = simulate(r, a, erk_default), dd = simulate(r, a, adams_default);
      CHECK(ed.h_max == Approx(d.h_max).margin(2e-9));
      CHECK(dd.h_max == Approx(d.h_max).margin(2e-9));
      erk_steps += ed.stats.steps;
      adams_steps += dd.stats.steps;
    }
    // On the default bed ERK follows the intrusion that Adams leaves to BDF's many short steps
    // (measured on the paper grid: 151 steps a case against 410 at the defaults).
    if (r.substrate.granular() && r.substrate.granular()->k_g == 2000.0) CHECK(erk_steps < 0.7 * adams_steps);
  }
  // automatic is ERK on the platform and the bed, Adams under a foot with mass: it equals the
  // one it picks, bit for bit.
  SolverOptions automatic, erk, adams;
  erk.nonstiff = NonstiffScheme::erk_dormand_prince;
  adams.nonstiff = NonstiffScheme::cvode_adams;
  CHECK(simulate(robots[1], single_jump(rigid), automatic).h_max == simulate(robots[1], single_jump(rigid), erk).h_max);
  CHECK(simulate(robots[0], single_jump(rigid), automatic).h_max == simulate(robots[0], single_jump(rigid), erk).h_max);
  GranularBed foot;
  foot.m_f = 0.02;
  CHECK(simulate(on(foot), single_jump(rigid), automatic).h_max == simulate(on(foot), single_jump(rigid), adams).h_max);
  SolverOptions bad;
  bad.nonstiff = static_cast<NonstiffScheme>(7);
  CHECK(refusal([&] { simulate(robots[1], single_jump(rigid), bad); }).rfind("nonstiff = 7", 0) == 0);
}
