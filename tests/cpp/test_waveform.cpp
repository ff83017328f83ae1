// Waveforms beyond the sine (MODEL.md, "Waveforms"): the families' own values, their validation,
// and the CVODE path driven by them, checked against the sine they reduce to, against the
// centre of mass's closed-form flight, and against the impulses' momentum balance.
#include <catch2/catch.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "waveform_support.hpp"
#include "liftoff/error.hpp"
#include "liftoff/batch.hpp"
#include "liftoff/waveform.hpp"

using namespace liftoff;
using liftoff::test::drive;
using liftoff::test::hermite_of;
using liftoff::test::one_term;
using liftoff::test::triangle;

namespace {

SolverOptions cvode_tight() {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.rtol = 1e-11;
  o.atol = 1e-14;
  return o;
}

std::string refusal(const Waveform& w) {
  try {
    w.validate();
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("waveform families: values and derivatives", "[waveform]") {
  const Actuation sine = drive(9.0, 0.7, 0.003, 1.5);
  const Waveform h(one_term(sine)), s(sine);
  for (const double t : {0.0, 0.013, 0.05, sine.duration()}) {
    CHECK(h.position(t) == Approx(sine.position(t)).epsilon(1e-14).margin(1e-18));
    CHECK(h.velocity(t) == Approx(sine.velocity(t)).epsilon(1e-13).margin(1e-16));
    CHECK(h.acceleration(t) == Approx(sine.acceleration(t)).epsilon(1e-13).margin(1e-14));
    CHECK(h.jerk(t) == Approx(sine.jerk(t)).epsilon(1e-13).margin(1e-12));
    CHECK(s.position(t) == Approx(sine.position(t)).epsilon(1e-14).margin(1e-18));
  }
  // Outside [0, T] the actuator is held: its end position, no motion.
  CHECK(h.position(-1.0) == Approx(sine.position(0.0)).epsilon(1e-14));
  CHECK(h.position(10.0) == Approx(sine.position(sine.duration())).epsilon(1e-12));
  CHECK(h.velocity(10.0) == 0.0);

  // A polynomial piece against its derivatives by hand: 2 t^3 - t + 0.5 on [0, 1].
  PiecewisePolynomial p;
  p.breakpoints = {0.0, 1.0};
  p.coefficients = {{2.0}, {0.0}, {-1.0}, {0.5}};
  const Waveform w(p);
  const Derivatives d = w.at(0.3);
  CHECK(d.x == Approx(2 * 0.027 - 0.3 + 0.5));
  CHECK(d.v == Approx(6 * 0.09 - 1));
  CHECK(d.a == Approx(12 * 0.3));
  CHECK(d.j == Approx(12.0));
  CHECK(w.duration() == 1.0);
  CHECK(std::string(w.family()) == "ppoly");
  CHECK(std::string(h.family()) == "harmonics");
  CHECK(std::string(s.family()) == "sine");
}

TEST_CASE("waveform impulses: counted at the start, the stop and every jump of x_a'", "[waveform]") {
  CHECK(Waveform(drive(9.0, 0.0)).n_impulses() == 2);
  CHECK(Waveform(drive(9.0, M_PI / 2)).n_impulses() == 0);  // cos(pi/2) is round-off, not a jump
  CHECK(Waveform(hermite_of(drive(9.0, 0.0), 16)).n_impulses() == 2);
  CHECK(Waveform(hermite_of(drive(9.0, M_PI / 2), 16)).n_impulses() == 0);
  const Waveform tri(triangle(0.002, 0.1, 3));
  CHECK(tri.n_impulses() == 2 + 5);
  CHECK(tri.velocity_jump(1) == Approx(-2 * 2 * 0.002 / 0.05));
  CHECK(tri.velocity_jump(2) == Approx(2 * 2 * 0.002 / 0.05));
}

TEST_CASE("waveform validation names what is wrong", "[waveform][hardening]") {
  PiecewisePolynomial p;
  p.breakpoints = {0.0, 0.05, 0.1};
  p.coefficients = {{1.0, 1.0}, {0.0, 0.0}};
  CHECK_THAT(refusal(p), Catch::Contains("x_a jumps by") && Catch::Contains("breakpoints[1] = 0.05"));
  p.coefficients = {{1.0, -1.0}, {0.0, 0.05}};
  CHECK(refusal(p) == "(accepted)");  // continuous, with a kink: an impulse, allowed
  PiecewisePolynomial q = p;
  q.breakpoints = {0.0, 0.1, 0.05};
  CHECK_THAT(refusal(q), Catch::Contains("breakpoints[2] = 0.05") && Catch::Contains("strictly increasing"));
  q.breakpoints = {0.01, 0.05, 0.1};
  CHECK_THAT(refusal(q), Catch::Contains("breakpoints[0] = 0.01") && Catch::Contains("must be 0"));
  q.breakpoints = {0.0, 0.05, 0.05};
  CHECK_THAT(refusal(q), Catch::Contains("zero-length piece"));
  q = p;
  q.coefficients.assign(7, {0.0, 0.0});
  CHECK_THAT(refusal(q), Catch::Contains("degree 6") && Catch::Contains("at most 5"));
  q = p;
  q.coefficients[1][0] = NAN;
  CHECK_THAT(refusal(q), Catch::Contains("coefficients[1][0] = nan"));
  q = p;
  q.coefficients[0].pop_back();
  CHECK_THAT(refusal(q), Catch::Contains("len(coefficients[0]) = 1"));

  Harmonics h = one_term(drive(9.0, 0.3));
  CHECK(refusal(h) == "(accepted)");
  h.amplitudes.clear();
  h.phases.clear();
  CHECK_THAT(refusal(h), Catch::Contains("len(amplitudes) = 0"));
  h.amplitudes.assign(33, 0.001);
  h.phases.assign(33, 0.0);
  CHECK_THAT(refusal(h), Catch::Contains("len(amplitudes) = 33"));
  h.amplitudes.assign(3, 0.001);
  h.phases.assign(2, 0.0);
  CHECK_THAT(refusal(h), Catch::Contains("len(phases) = 2") && Catch::Contains("len(amplitudes) = 3"));
  h.phases.assign(3, 0.0);
  h.amplitudes[2] = INFINITY;
  CHECK_THAT(refusal(h), Catch::Contains("amplitudes[2] = inf"));
  h.amplitudes[2] = 0.001;
  h.frequency = -1.0;
  CHECK_THAT(refusal(h), Catch::Contains("frequency = -1"));
}

TEST_CASE("a one-term harmonics is the sine: CVODE on it against the exact sine", "[waveform][cvode]") {
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  Simulator cv(cvode_tight());
  SolverOptions exact;
  exact.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  exact.method = Method::exact;
  Simulator ex(exact);
  int lifted = 0;
  for (const double ratio : {0.5, 0.72, 1.0, 1.55, 2.2}) {
    for (const double phi : {0.0, M_PI / 2, M_PI, 1.5 * M_PI, 5.0}) {
      const Actuation sine = drive(ratio * f0, phi);
      const JumpResult a = cv.run(robot, Waveform(one_term(sine))), b = ex.run(robot, sine);
      INFO("f/f0 " << ratio << ", phi " << phi);
      CHECK(a.status == Status::ok);
      CHECK(a.method == Method::cvode);
      CHECK(a.mode == b.mode);
      CHECK(a.n_flights == b.n_flights);
      CHECK(a.h_max == Approx(b.h_max).epsilon(1e-8).margin(1e-12));
      CHECK(a.peak_power == Approx(b.peak_power).epsilon(1e-9));
      lifted += a.n_flights > 0;
    }
  }
  CHECK(lifted >= 20);
}

TEST_CASE("an offset moves x_a only: the jump is unchanged", "[waveform][cvode]") {
  // Eq. 1 sees x_a'' alone; x_a itself only shifts the actuator along the rod.
  Harmonics h = one_term(drive(8.0, 1.0));
  h.amplitudes.push_back(0.001);
  h.phases.push_back(0.4);
  Harmonics shifted = h;
  shifted.offset = 0.003;
  const JumpResult a = simulate(RobotParams{}, Waveform(h), cvode_tight()),
                   b = simulate(RobotParams{}, Waveform(shifted), cvode_tight());
  CHECK(a.n_flights > 0);
  // To the tolerance: in the air CVODE integrates the centre of mass, x + (m_a/m) x_a, which the
  // offset shifts, so its steps differ.
  CHECK(a.h_max == Approx(b.h_max).epsilon(1e-9));
  CHECK(a.events.size() == b.events.size());
}

TEST_CASE("a fine spline of the sine approaches the sine (as n^-4)", "[waveform][cvode]") {
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  SolverOptions exact;
  exact.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  exact.method = Method::exact;
  for (const Actuation& sine : {drive(0.72 * f0, M_PI / 2), drive(1.55 * f0, 1.5 * M_PI), drive(0.9 * f0, 0.0)}) {
    const JumpResult ref = simulate(robot, sine, exact);
    REQUIRE(ref.n_flights > 0);
    double previous = INFINITY;
    for (const int n : {8, 16, 32, 64}) {
      const JumpResult r = simulate(robot, Waveform(hermite_of(sine, n)), cvode_tight());
      const double err = std::fabs(r.h_max - ref.h_max) / ref.h_max;
      INFO("f " << sine.frequency << ", phi " << sine.phase << ", " << n << " pieces: h_max error " << err);
      CHECK(r.mode == ref.mode);
      CHECK(err < previous);
      previous = err;
    }
    CHECK(previous < 1e-5);
  }
}

TEST_CASE("in a flight with no contact the centre of mass is ballistic whatever the waveform", "[waveform][cvode]") {
  // Far above the ground the only external force is gravity: x_cm(t) = x_cm0 + v_cm0 t - g t^2 / 2
  // exactly, with x = x_cm - (m_a/m) x_a, impulses included (they leave v_cm unchanged).
  const RobotParams robot;
  const double ma_m = robot.m_a / robot.mass();
  SolverOptions o = cvode_tight();
  o.initial_state = State{2.0, 0.0};
  o.trajectory = true;
  o.sample_interval = 1e-3;
  Harmonics h = one_term(drive(13.0, 0.3, 0.003, 2.0));
  h.amplitudes.push_back(0.002);
  h.phases.push_back(2.0);
  h.amplitudes.push_back(0.0005);
  h.phases.push_back(4.0);
  for (const Waveform& w : {Waveform(h), Waveform(triangle(0.002, 0.04, 4))}) {
    const JumpResult r = simulate(robot, w, o);
    INFO(w.family());
    // At rest at 0-, v_cm = 0; the start impulse leaves it so (v(0+) = -(m_a/m) x_a'(0+)).
    const double xa0 = w.position(0.0), vcm0 = 0.0;
    double worst = 0.0;
    const Trajectory& tr = r.trajectory;
    for (std::size_t i = 0; i < tr.size() && tr.t[i] <= w.duration(); ++i) {
      const double t = tr.t[i], xcm = 2.0 + ma_m * xa0 + vcm0 * t - 0.5 * robot.g * t * t;
      worst = std::fmax(worst, std::fabs(tr.x[i] - (xcm - ma_m * tr.x_a[i])));
    }
    CHECK(worst < 1e-9);
    if (std::string(w.family()) == "ppoly") {
      int impulses = 0;
      for (const Event& e : r.events) {
        if (e.kind != EventKind::impulse) continue;
        ++impulses;
        const int piece = w.piece_at(e.t);
        CHECK(e.after.v - e.before.v == Approx(-ma_m * w.velocity_jump(piece)).epsilon(1e-12));
      }
      CHECK(impulses == 7);
    }
  }
}

TEST_CASE("method auto: exact for every family on rigid ground, and cvode when asked", "[waveform][method]") {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.method = Method::automatic;
  const Actuation sine = drive(8.0, 1.0);
  CHECK(simulate(RobotParams{}, sine, o).method == Method::exact);
  CHECK(simulate(RobotParams{}, Waveform(sine), o).method == Method::exact);
  CHECK(simulate(RobotParams{}, Waveform(one_term(sine)), o).method == Method::exact);
  CHECK(simulate(RobotParams{}, Waveform(triangle(0.002, 0.05, 2)), o).method == Method::exact);
  o.method = Method::exact;
  CHECK(simulate(RobotParams{}, Waveform(one_term(sine)), o).method == Method::exact);
  CHECK(simulate(RobotParams{}, Waveform(hermite_of(sine, 8)), o).method == Method::exact);
  o.method = Method::cvode;
  CHECK(simulate(RobotParams{}, sine, o).method == Method::cvode);
  CHECK(simulate(RobotParams{}, Waveform(one_term(sine)), o).method == Method::cvode);
}

TEST_CASE("peak_power of a general waveform is the maximum of mu x_a' x_a''", "[waveform][power]") {
  // Against a dense sampling (2e5 points a piece), which cannot fall short of the maximum by more
  // than its curvature times the spacing squared.
  const RobotParams robot;
  const double mu = robot.m_a * robot.m_p / robot.mass();
  Harmonics h = one_term(drive(7.0, 0.2, 0.003, 1.0));
  h.amplitudes.push_back(0.0015);
  h.phases.push_back(1.1);
  h.amplitudes.push_back(0.0007);
  h.phases.push_back(2.9);
  PiecewisePolynomial p = hermite_of(drive(15.0, 1.0, 0.004, 0.7), 5);
  for (const Waveform& w : {Waveform(h), Waveform(p), Waveform(triangle(0.002, 0.05, 2))}) {
    double sampled = 0.0;
    for (int i = 0; i < w.pieces(); ++i) {
      const double a = w.piece_start(i), b = w.piece_start(i + 1);
      for (int k = 0; k <= 200000; ++k) {
        const Derivatives d = w.at(a + (b - a) * k / 200000, i);
        sampled = std::fmax(sampled, mu * d.v * d.a);
      }
    }
    const JumpResult r = simulate(robot, w);
    INFO(w.family());
    CHECK(r.peak_power == Approx(sampled).epsilon(1e-8).margin(1e-15));
  }
}

TEST_CASE("run_batch: robots x waveforms, each row the standalone case, bit-identical on 1 and 2 threads",
          "[waveform][batch]") {
  std::vector<Waveform> waves;
  for (const double f : {7.0, 9.0, 16.0}) {
    waves.emplace_back(drive(f, 1.0));
    Harmonics h = one_term(drive(f, 4.5));
    h.amplitudes.push_back(0.001);
    h.phases.push_back(0.3);
    waves.emplace_back(h);
  }
  waves.emplace_back(triangle(0.003, 0.08, 2));
  RobotParams stiff;
  stiff.k = 9000.0;
  const std::vector<RobotParams> robots{RobotParams{}, stiff};
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.method = Method::automatic;
  SweepOptions one, two;
  one.threads = 1;
  two.threads = 2;
  two.chunk = 1;
  const SweepResult a = run_batch(robots, waves, o, one), b = run_batch(robots, waves, o, two);
  REQUIRE(a.size() == robots.size() * waves.size());
  CHECK(bitwise_equal(a, b));
  CHECK(a.n_done == a.size());
  for (std::size_t row = 0; row < a.size(); ++row) {
    const JumpResult r = simulate(robots[row / waves.size()], waves[row % waves.size()], o);
    INFO("row " << row);
    CHECK(a.h_max[row] == r.h_max);
    CHECK(a.n_flights[row] == r.n_flights);
    CHECK(a.peak_power[row] == r.peak_power);
  }
  std::vector<Waveform> bad = waves;
  PiecewisePolynomial broken;
  broken.breakpoints = {0.0, 0.1};
  broken.coefficients = {{1.0}, {NAN}};
  bad[2] = Waveform(broken);
  CHECK_THROWS_WITH(run_batch(robots, bad, o), Catch::StartsWith("waveforms[2]: coefficients[1][0] = nan"));
}

TEST_CASE("peak_power of a periodic waveform is searched over one period, however long the drive", "[waveform][power]") {
  // A million cycles (the case itself stops at max_steps) have the peak of one: P_def repeats.
  Harmonics h = one_term(drive(7.0, 0.2, 0.003, 1.0));
  h.amplitudes.push_back(0.0015);
  h.phases.push_back(1.1);
  Harmonics many = h;
  many.cycles = 1e6;
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.max_steps = 500;
  const JumpResult one = simulate(RobotParams{}, Waveform(h), o), lots = simulate(RobotParams{}, Waveform(many), o);
  CHECK(lots.status == Status::step_limit);
  CHECK(lots.peak_power == Approx(one.peak_power).epsilon(1e-12));
}
