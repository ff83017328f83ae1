// Bad input: every parameter refused with liftoff::InvalidArgument naming it and its value.
#include <catch2/catch.hpp>

#include <functional>
#include <limits>
#include <string>

#include "core_support.hpp"
#include "liftoff/error.hpp"

using namespace liftoff;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// Runs one case with a mutation applied and returns the error message ("" if accepted).
std::string error_of(const std::function<void(RobotParams&, Actuation&, SolverOptions&)>& mutate) {
  RobotParams robot;
  Actuation act = test::drive(8.0, 1.0);
  SolverOptions options;
  options.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  mutate(robot, act, options);
  try {
    simulate(robot, act, options);
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "";
}

struct BadDouble {
  const char* name;
  std::function<double&(RobotParams&, Actuation&, SolverOptions&)> field;
  std::vector<double> bad;
};

}  // namespace

TEST_CASE("every invalid double parameter is refused, naming the parameter and the value", "[validation]") {
  const std::vector<BadDouble> table = {
      {"m_a", [](RobotParams& r, Actuation&, SolverOptions&) -> double& { return r.m_a; }, {kNaN, kInf, -kInf, 0.0, -1.0}},
      {"m_p", [](RobotParams& r, Actuation&, SolverOptions&) -> double& { return r.m_p; }, {kNaN, kInf, 0.0, -0.1}},
      {"k", [](RobotParams& r, Actuation&, SolverOptions&) -> double& { return r.k; }, {kNaN, kInf, 0.0, -5.0}},
      {"zeta", [](RobotParams& r, Actuation&, SolverOptions&) -> double& { return *r.zeta; }, {kNaN, kInf, -0.01}},
      {"g", [](RobotParams& r, Actuation&, SolverOptions&) -> double& { return r.g; }, {kNaN, kInf, 0.0, -9.81}},
      {"e", [](RobotParams& r, Actuation&, SolverOptions&) -> double& { return r.e; }, {kNaN, kInf, -0.1, 1.5}},
      {"amplitude", [](RobotParams&, Actuation& a, SolverOptions&) -> double& { return a.amplitude; }, {kNaN, kInf, -1e-3}},
      {"frequency", [](RobotParams&, Actuation& a, SolverOptions&) -> double& { return a.frequency; }, {kNaN, kInf, 0.0, -2.0}},
      {"phase", [](RobotParams&, Actuation& a, SolverOptions&) -> double& { return a.phase; }, {kNaN, kInf, -kInf}},
      {"cycles", [](RobotParams&, Actuation& a, SolverOptions&) -> double& { return a.cycles; }, {kNaN, kInf, 0.0, -1.0}},
      {"rtol", [](RobotParams&, Actuation&, SolverOptions& o) -> double& { return o.rtol; }, {kNaN, kInf, 0.0, -1e-6, 2.0}},
      {"atol", [](RobotParams&, Actuation&, SolverOptions& o) -> double& { return o.atol; }, {kNaN, kInf, 0.0, -1e-9}},
      {"time_after_stop", [](RobotParams&, Actuation&, SolverOptions& o) -> double& { return o.time_after_stop; }, {kNaN, kInf, 0.0, -1.0}},
      {"sample_interval", [](RobotParams&, Actuation&, SolverOptions& o) -> double& { return o.sample_interval; }, {kNaN, 0.0, -1e-3}},
  };
  for (const BadDouble& row : table) {
    for (const double value : row.bad) {
      const std::string message =
          error_of([&](RobotParams& r, Actuation& a, SolverOptions& o) { row.field(r, a, o) = value; });
      INFO(row.name << " = " << value << " -> '" << message << "'");
      CHECK(message.rfind(row.name, 0) == 0);  // the message starts with the parameter's name
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.17g", value);
      CHECK(message.find(buffer) != std::string::npos);
    }
  }
}

TEST_CASE("damping is given exactly once", "[validation]") {
  CHECK_THAT(error_of([](RobotParams& r, Actuation&, SolverOptions&) { r.c = 2.0; }),
             Catch::Contains("zeta and c are both given"));
  CHECK_THAT(error_of([](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(); }),
             Catch::Contains("neither zeta nor c"));
  CHECK_THAT(error_of([](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(); r.c = -1.0; }),
             Catch::StartsWith("c = -1"));
  CHECK(error_of([](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(); r.c = 3.0; }).empty());
}

TEST_CASE("integer limits and an unknown method are refused", "[validation]") {
  CHECK_THAT(error_of([](RobotParams&, Actuation&, SolverOptions& o) { o.max_steps = 0; }), Catch::StartsWith("max_steps = 0"));
  CHECK_THAT(error_of([](RobotParams&, Actuation&, SolverOptions& o) { o.max_events = -3; }), Catch::StartsWith("max_events = -3"));
  CHECK_THAT(error_of([](RobotParams&, Actuation&, SolverOptions& o) { o.method = static_cast<Method>(7); }),
             Catch::StartsWith("method = 7"));
  CHECK_THAT(error_of([](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{kNaN, 0.0}; }),
             Catch::StartsWith("initial_state.x = nan"));
}

TEST_CASE("valid extremes still run", "[validation]") {
  const RobotParams robot;
  // Amplitude 0: the robot stays at rest on the ground, E < 0 at T ends the case.
  const JumpResult still = simulate(robot, test::drive(8.0, 1.0, 0.0));
  CHECK(still.status == Status::ok);
  CHECK(still.n_flights == 0);
  CHECK(still.mode == Mode::none);
  CHECK(still.h_max == 0.0);
  CHECK(still.t_end == Approx(1.0 / 8.0));
  for (const double e : {0.0, 1.0}) {
    RobotParams r;
    r.e = e;
    const JumpResult res = simulate(r, test::drive(8.0, M_PI / 2, 0.004, 3.0));
    CHECK(res.status == Status::ok);
    CHECK(res.n_flights >= 1);
  }
  RobotParams undamped;
  undamped.zeta = 0.0;
  CHECK(simulate(undamped, test::drive(12.0, 4.0)).status == Status::ok);
  CHECK(simulate(robot, test::drive(0.05, 1.0)).status == Status::ok);   // T = 20 s
  CHECK(simulate(robot, test::drive(500.0, 1.0)).status == Status::ok);  // far above f0
}

TEST_CASE("a step limit ends the case with its status, not an exception", "[validation]") {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.max_steps = 10;
  const JumpResult r = simulate(RobotParams{}, test::drive(8.0, 1.0), o);
  CHECK(r.status == Status::step_limit);
  CHECK_THAT(r.message, Catch::Contains("max_steps"));
}
