// A granular bed under a foot with mass (MODEL.md, "Substrates": m_f > 0 and its added grains):
// against an independent integrator of the same equations, in the limit m_f -> 0 against the
// massless foot, and its trajectory's shape. The energy balance is test_substrates.cpp's.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core_support.hpp"
#include "liftoff/simulate.hpp"

using namespace liftoff;
using liftoff::test::drive;
using liftoff::test::tight;

namespace {

RobotParams on_foot(double m_f, double alpha, double m_add_max, RobotParams r = {}) {
  GranularBed b;
  b.m_f = m_f;
  b.alpha = alpha;
  b.m_add_max = m_add_max;
  r.substrate = b;
  return r;
}

Actuation single_jump(const RobotParams& r) { return drive(1.55 * r.natural_frequency(), 1.5 * M_PI); }
Actuation stutter_jump(const RobotParams& r) { return drive(0.72 * r.natural_frequency(), 0.5 * M_PI); }

// The same equations (granular_foot.cpp's header) by classical Runge-Kutta with a fixed step, each
// mode's constraint checked at every step's end and a violation located by bisection on the step
// (so the switches are as sharp as the step's own error): held (0 <= N <= k_g z), intruding (u >=
// 0), in the air (z <= the crater's floor). The first touchdown after the stop ends it.
struct Reference {
  double h_max = -HUGE_VAL, z_max = 0.0, t_end = 0.0;
  int flights = 0;
};

Reference foot_reference(const RobotParams& r, const Actuation& a) {
  const GranularBed& b = *r.substrate.granular();
  const double m = r.mass(), k = r.k, c = r.damping(), g = r.g, mam = r.m_a / m, w = a.omega(), A = a.amplitude,
               T = a.duration();
  enum Mode { held, intruding, air } mode = held;
  struct S {
    double x, v, z, u;
  };
  bool running = true;
  double floor = 0.0;
  const auto added = [&](double z) { return std::min(b.alpha * std::max(z, 0.0), b.m_add_max); };
  const auto fs = [&](const S& s) { return -(k * (s.x + s.z) + c * (s.v + (mode == held ? 0.0 : s.u))); };
  const auto deriv = [&](double t, const S& s) {
    const double xa2 = running ? -A * w * w * std::sin(w * t + a.phase) : 0.0;
    const double f = fs(s), n = f + b.m_f * g;
    S d{s.v, -mam * xa2 + f / m - g, mode == held ? 0.0 : s.u, 0.0};
    if (mode == air) d.u = n / b.m_f;
    if (mode == intruding) {
      const double drag = (b.b_g + (b.alpha * s.z < b.m_add_max ? b.alpha : 0.0)) * s.u * std::fabs(s.u);
      d.u = (n - b.k_g * s.z - drag) / (b.m_f + added(s.z));
    }
    return d;
  };
  const auto step = [&](double t, const S& s, double h) {
    const auto add = [](const S& p, const S& d, double f) { return S{p.x + f * d.x, p.v + f * d.v, p.z + f * d.z, p.u + f * d.u}; };
    const S k1 = deriv(t, s), k2 = deriv(t + 0.5 * h, add(s, k1, 0.5 * h)), k3 = deriv(t + 0.5 * h, add(s, k2, 0.5 * h)),
            k4 = deriv(t + h, add(s, k3, h));
    return S{s.x + h / 6 * (k1.x + 2 * k2.x + 2 * k3.x + k4.x), s.v + h / 6 * (k1.v + 2 * k2.v + 2 * k3.v + k4.v),
             s.z + h / 6 * (k1.z + 2 * k2.z + 2 * k3.z + k4.z), s.u + h / 6 * (k1.u + 2 * k2.u + 2 * k3.u + k4.u)};
  };
  // Whether s breaks the current mode's constraint.
  const auto breaks = [&](const S& s) {
    const double n = fs(s) + b.m_f * g;
    if (mode == held) return n > b.k_g * s.z || n < 0.0;
    if (mode == intruding) return s.u < 0.0;
    return s.z > floor;
  };
  const double z0 = (m + b.m_f) * g / b.k_g;
  S s{-m * g / k - z0, -mam * A * w * std::cos(a.phase), z0, 0.0};
  Reference out;
  out.z_max = z0;
  const int per_cycle = 40000;
  const double dt = T / per_cycle;
  double t = 0.0;
  for (long i = 0; t < T + 2.0; ++i) {
    double h = dt;
    if (running && t + h > T) h = T - t;
    S next = step(t, s, h);
    if (breaks(next)) {
      double lo = 0.0, hi = h;
      for (int j = 0; j < 60; ++j) {
        const double mid = 0.5 * (lo + hi);
        (breaks(step(t, s, mid)) ? hi : lo) = mid;
      }
      h = hi;
      next = step(t, s, h);
      t += h;
      s = next;
      const double n = fs(s) + b.m_f * g;
      if (mode != air && n < 0.0) {  // the spring pulls the foot off the bed
        if (mode == intruding) s.u = 0.0;
        mode = air;
        floor = s.z;
        ++out.flights;
      } else if (mode != air) {  // held starts to intrude, or an intruding foot stops
        s.u = 0.0;
        mode = mode == held ? intruding : held;
      } else {
        out.t_end = t;
        if (!running) break;
        s.z = floor;
        s.u *= b.m_f / (b.m_f + added(s.z));
        mode = intruding;
      }
    } else {
      t += h;
      s = next;
    }
    if (running && t >= T) {
      running = false;
      s.v += mam * A * w * std::cos(w * T + a.phase);  // in the air too: the robot is not in free flight
    }
    if (mode == air) out.h_max = std::max(out.h_max, s.x);
    out.z_max = std::max(out.z_max, s.z);
  }
  return out;
}

}  // namespace

TEST_CASE("a foot with mass and added grains agrees with an independent integrator", "[substrate][granular][foot]") {
  // m_add_max = 0.05 is never reached (alpha z stays below 0.014); 0.013 is reached while the
  // stutter jump's foot sinks, so the drag's accretion term ends inside the intrusion.
  const RobotParams damped;
  RobotParams undamped;
  undamped.zeta = 0.0;
  for (const RobotParams* base : {&damped, static_cast<const RobotParams*>(&undamped)}) {
    for (const double m_f : {0.01, 0.05}) {
      for (const double cap : {0.05, 0.013}) {
        const RobotParams r = on_foot(m_f, 2.0, cap, *base);
        for (const Actuation& a : {single_jump(r), stutter_jump(r)}) {
          const JumpResult res = simulate(r, a, tight());
          const Reference ref = foot_reference(r, a);
          INFO("zeta = " << r.damping_ratio() << ", m_f = " << m_f << ", m_add_max = " << cap << ", phi = " << a.phase);
          REQUIRE(res.status == Status::ok);
          CHECK(res.n_flights == ref.flights);
          // Measured: within 1.1e-11 m and 4.1e-9 s (the latter where the cap is reached: the
          // reference steps over that kink of the drag).
          CHECK(res.h_max == Approx(ref.h_max).margin(1e-10));
          CHECK(res.z_max == Approx(ref.z_max).margin(3e-10));
          CHECK(res.t_end == Approx(ref.t_end).margin(1e-8));
        }
      }
    }
  }
}

TEST_CASE("a foot without damping or added grains approaches the massless foot as m_f -> 0", "[substrate][granular][foot]") {
  // With c = 0, alpha = 0 and e = 1 the massless foot's rules are the limit's: the foot's lift-off
  // (N = 0) is the spring at its rest length, and its landing (no grains to share its momentum
  // with) keeps the robot's speed. The error is first order in m_f. With c > 0 the limit is a
  // different rule: the massive foot leaves when the spring-damper's force vanishes, k s + c s' =
  // m_f g, before the spring reaches its rest length (docs/substrates-solver.md).
  RobotParams r;
  r.zeta = 0.0;
  r.e = 1.0;
  r.substrate = GranularBed{};
  for (const Actuation& a : {single_jump(r), stutter_jump(r)}) {
    const double h = simulate(r, a, tight()).h_max;
    std::vector<double> err;
    for (const double m_f : {1e-2, 1e-3, 1e-4}) {
      const JumpResult res = simulate(on_foot(m_f, 0.0, 0.05, r), a, tight());
      REQUIRE(res.status == Status::ok);
      err.push_back(std::fabs(res.h_max - h) / h);
    }
    INFO("phi = " << a.phase << ": relative errors " << err[0] << ", " << err[1] << ", " << err[2]);
    for (std::size_t i = 1; i < err.size(); ++i) CHECK(err[i - 1] / err[i] == Approx(10.0).epsilon(0.25));
    CHECK(err.back() < 5e-4);  // measured 3.8e-4 and 3.5e-4
  }
}

TEST_CASE("a foot rides on the spring in the air and lands on its crater's floor", "[substrate][granular][foot]") {
  const RobotParams r = on_foot(0.02, 2.0, 0.05);
  SolverOptions o = tight();
  o.trajectory = true;
  o.sample_interval = 1e-4;
  const JumpResult res = simulate(r, stutter_jump(r), o);
  REQUIRE(res.status == Status::ok);
  REQUIRE(res.n_flights == 2);
  const Trajectory& tr = res.trajectory;
  double deepest = tr.substrate_x[0], floor = 0.0;
  bool moved_in_air = false;
  for (std::size_t i = 1; i < tr.size(); ++i) {
    const double z = tr.substrate_x[i];
    if (tr.on_ground[i] && tr.on_ground[i - 1]) {
      CHECK(z >= tr.substrate_x[i - 1]);  // on the bed the foot only sinks
      CHECK(tr.substrate_v[i] >= -1e-9);
    }
    if (!tr.on_ground[i - 1] && !tr.on_ground[i]) {
      CHECK(z <= floor + 1e-12);  // above its crater's floor
      moved_in_air = moved_in_air || std::fabs(z - floor) > 1e-4;
    }
    if (tr.on_ground[i - 1] && !tr.on_ground[i]) floor = tr.substrate_x[i];
    deepest = std::max(deepest, z);
  }
  CHECK(moved_in_air);  // the foot left the floor: it hangs on the spring
  CHECK(res.z_max == Approx(deepest).epsilon(1e-12));
  for (const Event& ev : res.events) {
    // The foot lands: the robot's velocity is continuous there (no e on the robot).
    if (ev.kind == EventKind::touchdown) CHECK(ev.after.v == ev.before.v);
  }
}

TEST_CASE("a light, damped foot is stiff in the air and still cheap", "[substrate][granular][foot]") {
  // m_f = 1e-6 kg: the foot's motion on the robot's damper decays at c / m_f ~ 1.6e6 /s. BDF
  // follows it; Adams would take its stability limit's steps (past 2e5 for this case).
  const RobotParams r = on_foot(1e-6, 0.0, 0.05);
  const JumpResult res = simulate(r, single_jump(r), tight());
  CHECK(res.status == Status::ok);
  CHECK(res.stats.steps < 20000);  // measured 4622
  CHECK(res.h_max == Approx(simulate(on_foot(1e-5, 0.0, 0.05), single_jump(r), tight()).h_max).epsilon(1e-4));
}
