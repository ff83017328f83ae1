// The exact solver on the paper grid's special phases, CVODE's convergence towards it, bad input,
// the stored regression table, and (hidden) its timing on the paper grid.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "liftoff/error.hpp"
#include "test_exact_support.hpp"

using namespace liftoff;
using namespace liftoff::test;

TEST_CASE("grid phases 0, pi/2, pi, 3 pi/2 at all 112 frequencies: exact and CVODE agree", "[exact][grid]") {
  // There the forcing's derivatives vanish at t = 0, where a root accepted from one derivative
  // alone goes wrong.
  const RobotParams robot;
  Simulator ex(exact_options()), cv(tight_cvode()), ref(reference_options());
  int lifted = 0, cvode_limited = 0;
  for (int j : {0, 15, 30, 45}) {
    for (int i = 0; i < 112; ++i) {
      const Actuation act = drive(paper_frequency(i), paper_phase(j));
      const Comparison c = compare(ex, cv, robot, act);
      if (c.exact.n_flights > 0) ++lifted;
      INFO(describe(robot, act, c));
      CHECK(c.same_discrete);
      if (c.h_agrees(1e-8)) continue;
      const Comparison r = compare(ex, ref, robot, act);  // a low flight: CVODE at 1e-13 decides
      ++cvode_limited;
      WARN("CVODE-limited at rtol 1e-11: " << describe(robot, act, c) << "; at 1e-13 rel " << r.rel_h);
      CHECK(r.h_agrees(1e-8));
    }
  }
  CHECK(lifted > 200);
  CHECK(cvode_limited <= 4);
}

TEST_CASE("CVODE's h_max error shrinks towards the exact solution as rtol shrinks", "[exact][cvode]") {
  const RobotParams robot;
  Simulator ex(exact_options());
  std::vector<Actuation> cases;
  for (int i = 3; i < 112; i += 9)
    for (int j = 2; j < 60; j += 13) cases.push_back(drive(paper_frequency(i), paper_phase(j)));
  double previous = INFINITY;
  for (double rtol : {1e-7, 1e-9, 1e-11, 1e-13}) {
    SolverOptions o;
    o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
    o.rtol = rtol;
    o.atol = rtol * 1e-3;
    Simulator cv(o);
    double sum = 0.0;  // summed |h_max error| over the cases [m]
    for (const Actuation& act : cases) {
      const JumpResult a = ex.run(robot, act), b = cv.run(robot, act);
      REQUIRE(a.n_flights == b.n_flights);
      sum += std::fabs(a.h_max - b.h_max);
    }
    INFO("rtol " << rtol << ": summed |h_max - exact| = " << sum << " m over " << cases.size() << " cases");
    CHECK(sum < 0.5 * previous);
    previous = sum;
  }
  CHECK(previous <= 1e-11);
}

TEST_CASE("bad input: the exact method validates and fails exactly as the CVODE method", "[exact][validation]") {
  const auto message = [](Method m, const RobotParams& r, const Actuation& a, SolverOptions o) {
    o.method = m;
    try {
      simulate(r, a, o);
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  RobotParams bad_mass;
  bad_mass.m_a = -1.0;
  RobotParams bad_e;
  bad_e.e = 1.5;
  Actuation no_frequency;  // frequency defaults to NaN
  Actuation bad_cycles = drive(5.0, 0.0);
  bad_cycles.cycles = 0.0;
  SolverOptions bad_interval;
  bad_interval.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  bad_interval.trajectory = true;
  bad_interval.sample_interval = 1e-12;
  struct Bad {
    RobotParams r;
    Actuation a;
    SolverOptions o;
  };
  const std::vector<Bad> bad = {{bad_mass, drive(5.0, 0.0), {}},
                                {bad_e, drive(5.0, 0.0), {}},
                                {RobotParams{}, no_frequency, {}},
                                {RobotParams{}, bad_cycles, {}},
                                {RobotParams{}, drive(5.0, 0.0), bad_interval}};
  for (const Bad& b : bad) {
    const std::string ex = message(Method::exact, b.r, b.a, b.o), cv = message(Method::cvode, b.r, b.a, b.o);
    CHECK(ex != "no error");
    CHECK(ex == cv);
  }
  SolverOptions negative_time = exact_options();
  negative_time.time_after_stop = -1.0;
  CHECK_THROWS_AS(Simulator(negative_time), InvalidArgument);
}

namespace {

// The named cases of the regression table: the paper's robot and variants, every segment type.
struct Named {
  std::string name;
  RobotParams robot;
  Actuation act;
};

std::vector<Named> named_cases() {
  const RobotParams paper;
  const double f0 = paper.natural_frequency();
  RobotParams undamped = paper, critical = paper, over = paper, plastic = paper, elastic = paper, heavy = paper;
  undamped.zeta = 0.0;
  critical.zeta = 1.0;
  over.zeta = 2.5;
  plastic.e = 0.0;
  elastic.e = 1.0;
  heavy.m_p = 0.6;
  heavy.k = 9000.0;
  heavy.g = 9.81;
  return {
      {"paper_stutter_optimum", paper, drive(0.72 * f0, M_PI / 2)},
      {"paper_single_above_f0", paper, drive(1.54 * f0, 1.5 * M_PI)},
      {"paper_phase_zero_low_f", paper, drive(2.0, 0.0)},
      {"paper_phase_pi", paper, drive(9.0, M_PI)},
      {"paper_multi_low_f", paper, drive(3.5, 0.6)},
      {"paper_no_liftoff", paper, drive(2.0, paper_phase(16))},
      {"continuous_driving", paper, drive(f0, 0.3, 0.001, 6.0)},
      {"half_cycle", paper, drive(18.0, 4.0, 0.006, 0.5)},
      {"undamped_resonance", undamped, drive(f0, 0.7, 0.002, 3.0)},
      {"critical_damping", critical, drive(13.0, 4.5, 0.006)},
      {"over_damped", over, drive(14.0, 1.0, 0.007, 2.0)},
      {"plastic_landing", plastic, drive(8.0, 2.2, 0.006, 2.0)},
      {"elastic_landing", elastic, drive(16.0, 5.0, 0.005, 2.0)},
      {"heavy_rod_full_gravity", heavy, drive(20.0, 3.0, 0.008, 3.0)},
  };
}

std::string reference_path() {
  const std::string here = __FILE__;
  return here.substr(0, here.find_last_of('/')) + "/../data/exact_reference.csv";
}

const char* kHeader = "name,h_max,n_flights,mode,t_first_liftoff,t_liftoff,v_takeoff,flight_time,peak_power_lab,work,t_end,status";

std::string row(const std::string& name, const JumpResult& r) {
  std::ostringstream s;
  s.precision(17);
  s << name << ',' << r.h_max << ',' << r.n_flights << ',' << to_string(r.mode) << ',' << r.t_first_liftoff << ','
    << r.t_liftoff << ',' << r.v_takeoff << ',' << r.flight_time << ',' << r.peak_power_lab << ',' << r.work << ','
    << r.t_end << ',' << to_string(r.status);
  return s.str();
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

}  // namespace

TEST_CASE("regenerates tests/data/exact_reference.csv (run by hand only)", "[.generate]") {
  std::ofstream out(reference_path());
  REQUIRE(out.good());
  out << kHeader << '\n';
  for (const Named& c : named_cases()) out << row(c.name, simulate(c.robot, c.act, exact_options())) << '\n';
}

TEST_CASE("the exact results of 14 named cases match the stored regression table to 1e-12", "[exact][regression]") {
  std::ifstream in(reference_path());
  REQUIRE(in.good());
  std::string line;
  std::getline(in, line);
  REQUIRE(line == kHeader);
  std::size_t n = 0;
  for (const Named& c : named_cases()) {
    REQUIRE(std::getline(in, line));
    const std::vector<std::string> want = split(line), got = split(row(c.name, simulate(c.robot, c.act, exact_options())));
    REQUIRE(want.size() == got.size());
    INFO(c.name);
    CHECK(got[0] == want[0]);
    CHECK(got[2] == want[2]);    // n_flights
    CHECK(got[3] == want[3]);    // mode
    CHECK(got[11] == want[11]);  // status
    for (std::size_t k : {1, 4, 5, 6, 7, 8, 9, 10}) {
      const double w = std::stod(want[k]), g = std::stod(got[k]);
      INFO("column " << k << ": stored " << want[k] << ", now " << got[k]);
      if (std::isnan(w)) CHECK(std::isnan(g));
      else CHECK(g == Approx(w).epsilon(1e-12).margin(1e-300));
    }
    ++n;
  }
  CHECK(n == 14);
}
