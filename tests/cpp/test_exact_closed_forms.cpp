// The exact solver against the paper's closed forms (Eq. 2, peak power) and across the damping
// regimes and the resonance where its ground closed form changes shape.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <vector>

#include "core_support.hpp"
#include "test_exact_support.hpp"

using namespace liftoff;
using namespace liftoff::test;

namespace {

// Eq. 2: x_A'(t) at phi = 3 pi/2 without damping for a massless rod, before lift-off.
double eq2_xA_dot(double A, double f, double f0, double t) {
  return 2.0 * M_PI * A * f * f * f0 / (f0 * f0 - f * f) *
         (-std::sin(2.0 * M_PI * f0 * t) + (f0 / f) * std::sin(2.0 * M_PI * f * t));
}

// The largest |x| difference over the rows two trajectories share (same row count required).
double max_row_difference(const Trajectory& a, const Trajectory& b) {
  REQUIRE(a.size() == b.size());
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::fabs(a.x[i] - b.x[i]));
  return d;
}

}  // namespace

TEST_CASE("Eq. 2: x_A' on the ground matches the closed form to 1e-7 (zeta = 0, m_p -> 0, phi = 3 pi/2)",
          "[exact][paper]") {
  RobotParams robot;
  robot.m_p = 1e-9;
  robot.zeta = 0.0;
  const double f0 = robot.natural_frequency();
  SolverOptions o = exact_options();
  o.trajectory = true;
  o.sample_interval = 2e-4;
  for (double ratio : {0.6, 0.85, 1.3, 1.8}) {
    const double f = ratio * f0, A = 0.004;
    const JumpResult r = simulate(robot, drive(f, 1.5 * M_PI, A), o);
    REQUIRE(r.n_flights >= 1);
    const double scale = 2.0 * M_PI * A * f;
    double worst = 0.0;
    int rows = 0;
    for (std::size_t i = 0; i < r.trajectory.size() && r.trajectory.t[i] <= r.t_first_liftoff; ++i) {
      worst = std::max(worst, std::fabs(r.trajectory.xA_dot[i] - eq2_xA_dot(A, f, f0, r.trajectory.t[i])));
      ++rows;
    }
    INFO("f/f0 = " << ratio << ": " << rows << " ground rows, worst |x_A' - Eq. 2| / (2 pi A f) = " << worst / scale);
    CHECK(rows > 10);
    CHECK(worst <= 1e-7 * scale);
    // The take-off velocity of the actuator, x_A' at the first lift-off, from Eq. 2 too.
    const double vA = r.flights.front().v_takeoff + A * 2.0 * M_PI * f * std::cos(2.0 * M_PI * f * r.t_first_liftoff + 1.5 * M_PI);
    CHECK(vA == Approx(eq2_xA_dot(A, f, f0, r.t_first_liftoff)).epsilon(1e-7));
  }
}

TEST_CASE("the lab-frame peak P_def tends to 4 pi^3 (m_a m_p / m) A^2 f^3 as f/f0 grows (tiny g)", "[exact][paper]") {
  RobotParams robot;
  robot.g = 1e-6;  // the centre of mass is then unaccelerated in the air
  const double f0 = robot.natural_frequency(), mu = robot.m_a * robot.m_p / robot.mass();
  double previous = INFINITY;
  for (double ratio : {2.0, 4.0, 8.0, 16.0}) {
    const double f = ratio * f0, A = 0.002;
    const JumpResult r = simulate(robot, drive(f, 0.3, A, 1.0), exact_options());
    const double formula = 4.0 * std::pow(M_PI, 3) * mu * A * A * f * f * f;
    const double err = std::fabs(r.peak_power_lab - formula) / formula;
    INFO("f/f0 = " << ratio << ": peak " << r.peak_power_lab << " W, formula " << formula << " W, rel err " << err);
    CHECK(err < previous);
    previous = err;
  }
  CHECK(previous <= 1e-3);
}

TEST_CASE("exact vs CVODE (rtol 1e-12) across damping regimes: trajectories within 1e-10 m", "[exact][regimes]") {
  SolverOptions ex = exact_options(), cv;
  cv.rtol = 1e-12;
  cv.atol = 1e-15;
  ex.trajectory = cv.trajectory = true;
  ex.sample_interval = cv.sample_interval = 1e-3;
  for (double zeta : {0.0, 0.01, 0.3, 0.4999999, 0.5, 0.9, 0.999999, 1.0, 1.000001, 2.0, 8.0}) {
    RobotParams robot;
    robot.zeta = zeta;
    for (const Actuation& act : {drive(7.0, 1.0, 0.0008, 2.0), drive(9.0, 4.0, 0.004, 1.0)}) {
      const JumpResult a = simulate(robot, act, ex), b = simulate(robot, act, cv);
      INFO("zeta = " << zeta << ", f = " << act.frequency << ": n_flights " << a.n_flights << " / " << b.n_flights);
      REQUIRE(a.events.size() == b.events.size());
      CHECK(a.n_flights == b.n_flights);
      CHECK(max_row_difference(a.trajectory, b.trajectory) <= 1e-10);
      CHECK(a.h_max == Approx(b.h_max).epsilon(1e-8).margin(1e-13));
      CHECK(a.peak_power == b.peak_power);  // the actuator's alone, by the same closed form
      CHECK(a.peak_power_lab == Approx(b.peak_power_lab).epsilon(1e-7));
    }
  }
}

TEST_CASE("the ground closed form is continuous across zeta = 1/2 (form switch) and zeta = 1", "[exact][regimes]") {
  for (double z0 : {0.5, 1.0}) {
    std::vector<JumpResult> r;
    for (double dz : {-1e-10, 0.0, 1e-10}) {
      RobotParams robot;
      robot.zeta = z0 + dz;
      r.push_back(simulate(robot, drive(13.0, 4.5, 0.006), exact_options()));
    }
    INFO("zeta around " << z0 << ": h = " << r[0].h_max << ", " << r[1].h_max << ", " << r[2].h_max);
    REQUIRE(r[1].n_flights >= 1);
    for (const JumpResult& x : r) {
      CHECK(x.n_flights == r[1].n_flights);
      CHECK(x.h_max == Approx(r[1].h_max).epsilon(1e-8));
      CHECK(x.t_liftoff == Approx(r[1].t_liftoff).epsilon(1e-8));
    }
  }
}

TEST_CASE("exact resonance without damping (t sin t solution) agrees with CVODE and is continuous in f",
          "[exact][regimes]") {
  RobotParams robot;
  robot.zeta = 0.0;
  const double f0 = robot.natural_frequency();
  // A small amplitude keeps the robot on the ground for the whole burst of 3 cycles, where the
  // resonant response grows linearly in time.
  SolverOptions ex = exact_options(), cv = reference_options();
  ex.trajectory = cv.trajectory = true;
  ex.sample_interval = cv.sample_interval = 1e-3;
  const Actuation at_f0 = drive(f0, 0.7, 0.0002, 3.0);
  const JumpResult a = simulate(robot, at_f0, ex), b = simulate(robot, at_f0, cv);
  CHECK(a.events.size() == b.events.size());
  CHECK(max_row_difference(a.trajectory, b.trajectory) <= 1e-11);
  for (double d : {-1e-9, 1e-9, -1e-6, 1e-6}) {
    const JumpResult c = simulate(robot, drive(f0 * (1.0 + d), 0.7, 0.0002, 3.0), ex);
    INFO("f = f0 (1 + " << d << ")");
    // The response (about 1.6 mm after 3 cycles, growing like t) moves by about d w t times its
    // size: linear in d down to d = 1e-9, with no round-off blow-up at the resonance.
    REQUIRE(c.trajectory.size() == a.trajectory.size());
    CHECK(max_row_difference(c.trajectory, a.trajectory) <= 0.05 * std::fabs(d));
  }
}

TEST_CASE("the first lift-off time is the root of the ground closed form to 1e-15 s (paper grid)", "[exact][events]") {
  // Until the first lift-off x = x_eq + e^{-sigma t} (a cos(wd t) + b sin(wd t)) + Im[X e^{i theta}],
  // X = F / (w0^2 - w^2 + 2 i sigma w), F = (m_a/m) A w^2, theta = w t + phi: the steady state
  // plus the transient that starts at rest at x_eq after the start impulse. Evaluated here in long
  // double, independently of the solver's form: at the reported lift-off x must be 0 to within
  // the time the solver allows itself past the root (a few 1e-16 s) times the take-off velocity.
  using LD = long double;
  const RobotParams robot;
  const LD m = robot.mass(), ma_m = robot.m_a / m, w0sq = LD(robot.k) / m, sigma = LD(robot.damping()) / (2 * m);
  const LD wd = std::sqrt(w0sq - sigma * sigma), x_eq = -LD(robot.g) * m / robot.k;
  int checked = 0;
  double worst = 0.0;
  for (int i = 0; i < 112; ++i) {
    for (int j = 0; j < 60; ++j) {
      const double f = paper_frequency(i), phi = paper_phase(j), A = 0.004;
      const JumpResult r = simulate(robot, drive(f, phi, A), exact_options());
      if (r.n_flights == 0 || !(r.t_first_liftoff < 1.0 / f)) continue;
      const LD w = 2 * LD(M_PI) * f, F = ma_m * A * w * w;
      const std::complex<LD> X = F / std::complex<LD>(w0sq - w * w, 2 * sigma * w);
      const std::complex<LD> e0 = X * std::polar(LD(1), LD(phi));
      const LD v0 = -ma_m * A * w * std::cos(LD(phi));  // after the start impulse
      const LD a = -e0.imag(), b = (v0 - w * e0.real() + sigma * a) / wd;
      const LD t = r.t_first_liftoff;
      const LD x = x_eq + std::exp(-sigma * t) * (a * std::cos(wd * t) + b * std::sin(wd * t)) +
                   (X * std::polar(LD(1), w * t + LD(phi))).imag();
      const double v = r.flights.front().v_takeoff;
      INFO("f = " << f << ", phi = " << phi << ": x(t_liftoff) = " << double(x) << " m, v = " << v);
      CHECK(std::fabs(double(x)) <= 1e-15 * std::fabs(v) + 1e-18);
      worst = std::max(worst, std::fabs(double(x)) / std::fabs(v));
      ++checked;
    }
  }
  INFO("worst |x| / v = " << worst << " s over " << checked << " lift-offs");
  CHECK(checked > 3000);
}

TEST_CASE("touchdowns and apexes while the actuator runs are the roots of the air closed form to 1e-15 s",
          "[exact][events]") {
  // In the air x(t) = v0 tau - g tau^2 / 2 - (m_a/m) (x_a(t) - x_a(t0) - x_a'(t0) tau), tau = t - t0,
  // from the lift-off (t0, x = 0, v0): evaluated here in long double from the reported lift-off.
  // A touchdown must sit on a root of x and the highest point of the flight on a root of v, to
  // within the time the solver allows itself past a root (a few 1e-16 s) times the slope there.
  // Amplitudes up to 8 mm give stutter flights with several apexes and low, slow ones.
  using LD = long double;
  const RobotParams robot;
  const LD ma_m = LD(robot.m_a) / robot.mass(), g = robot.g;
  int touchdowns = 0, apexes = 0;
  double worst_td = 0.0, worst_apex = 0.0;
  for (const double A : {0.004, 0.008}) {
    for (int i = 0; i < 112; i += 3) {
      for (int j = 0; j < 60; j += 2) {
        const double f = paper_frequency(i), phi = paper_phase(j);
        const JumpResult r = simulate(robot, drive(f, phi, A), exact_options());
        const LD w = 2 * LD(M_PI) * f, T = 1 / LD(f);
        for (const Flight& fl : r.flights) {
          if (!(fl.t_touchdown < T)) continue;  // the flight ended after the stop: ballistic
          const LD t0 = fl.t_liftoff, v0 = fl.v_takeoff, th0 = w * t0 + LD(phi);
          const auto xv = [&](LD t, LD& x, LD& v) {
            const LD tau = t - t0, th = w * t + LD(phi);
            x = v0 * tau - g * tau * tau / 2 - ma_m * A * (std::sin(th) - std::sin(th0) - w * std::cos(th0) * tau);
            v = v0 - g * tau - ma_m * A * w * (std::cos(th) - std::cos(th0));
          };
          LD x, v;
          xv(fl.t_touchdown, x, v);
          INFO("f = " << f << ", phi = " << phi << ", A = " << A << ": x(t_touchdown) = " << double(x) << " m, v = " << double(v));
          CHECK(std::fabs(double(x)) <= 1e-15 * std::fabs(double(v)) + 1e-18);
          worst_td = std::max(worst_td, double(std::fabs(x) / std::fabs(v)));
          ++touchdowns;
          xv(fl.t_apex, x, v);
          const LD a = -g + ma_m * A * w * w * std::sin(w * LD(fl.t_apex) + LD(phi));
          INFO("apex at " << fl.t_apex << ": v = " << double(v) << " m/s, x'' = " << double(a));
          CHECK(std::fabs(double(v)) <= 1e-15 * std::fabs(double(a)) + 1e-18);
          CHECK(fl.apex == Approx(double(x)).epsilon(1e-14));
          worst_apex = std::max(worst_apex, double(std::fabs(v) / std::fabs(a)));
          ++apexes;
        }
      }
    }
  }
  INFO("worst |x| / |v| at touchdowns " << worst_td << " s over " << touchdowns << ", worst |v| / |x''| at apexes "
                                        << worst_apex << " s over " << apexes);
  CHECK(touchdowns > 200);
  CHECK(worst_td < 1e-15);
}

TEST_CASE("a long driven flight reports every downward zero of v as an apex at its root (dense scan)",
          "[exact][events]") {
  // Under weak gravity a strong actuator (K = (m_a/m) A w^2 ~ 270 g) makes v oscillate through
  // zero twice a cycle (once downward) while the robot stays aloft: the air walk must split the
  // flight at all of v's closed-form knots. Reference: the downward zeros of the long-double
  // closed form v(t) = v0 - g t - (m_a/m) A w (cos(w t + phi) - cos(phi)), found by a dense
  // scan and bisection, independently of the solver.
  using LD = long double;
  RobotParams robot;
  robot.g = 0.1;
  SolverOptions o = exact_options();
  o.initial_state = State{0.05, 0.0};
  const double f = 10.0, A = 0.008, N = 4.0;
  const LD ma_m = LD(robot.m_a) / robot.mass(), w = 2 * LD(M_PI) * f, T = N / LD(f), g = robot.g;
  for (const double phi : {0.0, 1.0, M_PI / 2, 2.5, M_PI, 4.0, 1.5 * M_PI, 5.5}) {
    const JumpResult r = simulate(robot, drive(f, phi, A, N), o);
    const LD v0 = -ma_m * A * w * std::cos(LD(phi));  // after the start impulse
    const auto v = [&](LD t) { return v0 - g * t - ma_m * A * w * (std::cos(w * t + LD(phi)) - std::cos(LD(phi))); };
    std::vector<double> roots;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      LD a = T * i / n, b = T * (i + 1) / n;
      if (!(v(a) > 0 && v(b) <= 0)) continue;
      for (int k = 0; k < 80; ++k) {
        const LD m = 0.5L * (a + b);
        (v(m) > 0 ? a : b) = m;
      }
      roots.push_back(double(b));
    }
    std::vector<double> apexes;
    for (const Event& e : r.events)
      if (e.kind == EventKind::apex && e.t < double(T)) apexes.push_back(e.t);
    INFO("phi = " << phi << ": " << apexes.size() << " apexes, " << roots.size() << " downward zeros of v");
    REQUIRE(r.n_flights == 1);
    REQUIRE(apexes.size() == roots.size());
    CHECK(roots.size() >= 4);  // one a cycle
    for (std::size_t i = 0; i < roots.size(); ++i) CHECK(std::fabs(apexes[i] - roots[i]) <= 1e-15);
  }
}
