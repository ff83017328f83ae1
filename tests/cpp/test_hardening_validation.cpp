// Hardening, bad input: every parameter of RobotParams, Actuation, SolverOptions, Grid,
// SweepOptions and min_amplitude tried with NaN, +/-inf, zero, negative and out-of-range
// values, for both methods; each is refused with InvalidArgument naming it and its value.
// And valid extremes (A = 0, e = 0 and 1, zeta = 0, f from 0.01 Hz to 10 kHz, N = 200) run.
#include <catch2/catch.hpp>

#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "core_support.hpp"
#include "liftoff/error.hpp"
#include "liftoff/sweep.hpp"

using namespace liftoff;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
const Method kMethods[] = {Method::cvode, Method::exact};

const char* method_name(Method m) { return m == Method::cvode ? "cvode" : "exact"; }

// The value as the messages print it ("%.17g": nan, inf, -inf, -1, 1.5, ...).
std::string printed(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

// The InvalidArgument message of `call`; "" if it returned, "<other: ...>" for another exception.
std::string refusal(const std::function<void()>& call) {
  try {
    call();
  } catch (const InvalidArgument& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<other exception: ") + e.what() + ">";
  }
  return "";
}

// The message names the parameter and its value, as "name = value".
void check_names(const std::string& message, const std::string& name, double value) {
  INFO("expected '" << name << " = " << printed(value) << "' in '" << message << "'");
  CHECK(message.find(name + " = " + printed(value)) != std::string::npos);
}

using Mutation = std::function<void(RobotParams&, Actuation&, SolverOptions&)>;

// One case at 8 Hz with a mutation applied, run by `method`: the refusal message.
std::string case_refusal(Method method, const Mutation& mutate) {
  RobotParams robot;
  Actuation act = test::drive(8.0, 1.0);
  SolverOptions options;
  options.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  options.method = method;
  mutate(robot, act, options);
  return refusal([&] { simulate(robot, act, options); });
}

struct DoubleRow {
  const char* name;
  std::function<double&(RobotParams&, Actuation&, SolverOptions&)> field;
  std::vector<double> bad;
};

#define FIELD(expr) [](RobotParams & r, Actuation & a, SolverOptions & o) -> double& { (void)r, (void)a, (void)o; return expr; }

const std::vector<DoubleRow>& double_table() {
  static const std::vector<DoubleRow> table = {
      // RobotParams.
      {"m_a", FIELD(r.m_a), {kNaN, kInf, -kInf, 0.0, -1.0, -1e300}},
      {"m_p", FIELD(r.m_p), {kNaN, kInf, -kInf, 0.0, -0.175}},
      {"k", FIELD(r.k), {kNaN, kInf, -kInf, 0.0, -5800.0}},
      {"zeta", FIELD(*r.zeta), {kNaN, kInf, -kInf, -0.01, -1e-300}},
      {"g", FIELD(r.g), {kNaN, kInf, -kInf, 0.0, -9.81}},
      {"e", FIELD(r.e), {kNaN, kInf, -kInf, -0.1, -1e-300, 1.0000000000000002, 1.5, 1e300}},
      // Actuation.
      {"amplitude", FIELD(a.amplitude), {kNaN, kInf, -kInf, -1e-3, -1e-300}},
      {"frequency", FIELD(a.frequency), {kNaN, kInf, -kInf, 0.0, -2.0}},
      {"phase", FIELD(a.phase), {kNaN, kInf, -kInf}},
      {"cycles", FIELD(a.cycles), {kNaN, kInf, -kInf, 0.0, -1.0}},
      // SolverOptions.
      {"rtol", FIELD(o.rtol), {kNaN, kInf, -kInf, 0.0, -1e-6, 1.0, 2.0}},
      {"atol", FIELD(o.atol), {kNaN, kInf, -kInf, 0.0, -1e-9}},
      {"time_after_stop", FIELD(o.time_after_stop), {kNaN, kInf, -kInf, 0.0, -1.0}},
      {"sample_interval", FIELD(o.sample_interval), {kNaN, kInf, -kInf, 0.0, -1e-3}},
  };
  return table;
}

}  // namespace

TEST_CASE("hardening: every double of RobotParams, Actuation and SolverOptions is refused by name and value",
          "[hardening][validation]") {
  for (const Method method : kMethods) {
    for (const DoubleRow& row : double_table()) {
      for (const double value : row.bad) {
        INFO(method_name(method) << ": " << row.name << " = " << value);
        const std::string message =
            case_refusal(method, [&](RobotParams& r, Actuation& a, SolverOptions& o) { row.field(r, a, o) = value; });
        CHECK(message.rfind(row.name, 0) == 0);  // starts with the parameter's name
        check_names(message, row.name, value);
      }
    }
  }
}

TEST_CASE("hardening: damping c, integer limits, enums and the initial state are refused by name and value",
          "[hardening][validation]") {
  struct Row {
    const char* name;
    double value;  // as it appears in the message
    Mutation mutate;
  };
  const std::vector<Row> table = {
      {"c", kNaN, [](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(), r.c = kNaN; }},
      {"c", kInf, [](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(), r.c = kInf; }},
      {"c", -kInf, [](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(), r.c = -kInf; }},
      {"c", -2.5, [](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(), r.c = -2.5; }},
      {"max_steps", 0, [](RobotParams&, Actuation&, SolverOptions& o) { o.max_steps = 0; }},
      {"max_steps", -1, [](RobotParams&, Actuation&, SolverOptions& o) { o.max_steps = -1; }},
      {"max_steps", double(LONG_MIN), [](RobotParams&, Actuation&, SolverOptions& o) { o.max_steps = LONG_MIN; }},
      {"max_events", 0, [](RobotParams&, Actuation&, SolverOptions& o) { o.max_events = 0; }},
      {"max_events", -3, [](RobotParams&, Actuation&, SolverOptions& o) { o.max_events = -3; }},
      {"max_events", double(INT_MIN), [](RobotParams&, Actuation&, SolverOptions& o) { o.max_events = INT_MIN; }},
      {"method", 7, [](RobotParams&, Actuation&, SolverOptions& o) { o.method = static_cast<Method>(7); }},
      {"method", 255, [](RobotParams&, Actuation&, SolverOptions& o) { o.method = static_cast<Method>(255); }},
      {"scheme", 9, [](RobotParams&, Actuation&, SolverOptions& o) { o.scheme = static_cast<CvodeScheme>(9); }},
      {"initial_state.x", kNaN, [](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{kNaN, 0.0}; }},
      {"initial_state.x", kInf, [](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{kInf, 0.0}; }},
      {"initial_state.x", -kInf, [](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{-kInf, 0.0}; }},
      {"initial_state.v", kNaN, [](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{0.0, kNaN}; }},
      {"initial_state.v", kInf, [](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{0.0, kInf}; }},
      {"initial_state.v", -kInf, [](RobotParams&, Actuation&, SolverOptions& o) { o.initial_state = State{0.0, -kInf}; }},
      // Derived values that overflow or underflow although each field is finite.
      {"cycles / frequency", kInf, [](RobotParams&, Actuation& a, SolverOptions&) { a.cycles = 1e300, a.frequency = 1e-300; }},
      {"cycles / frequency", 0.0, [](RobotParams&, Actuation& a, SolverOptions&) { a.cycles = 1e-300, a.frequency = 1e100; }},
      {"amplitude * (2 pi frequency)^3", kInf,
       [](RobotParams&, Actuation& a, SolverOptions&) { a.amplitude = 1.0, a.frequency = 1e103; }},
      {"f0 (derived from k and m)", kInf,
       [](RobotParams& r, Actuation&, SolverOptions&) { r.k = 1e300, r.m_a = 1e-300, r.m_p = 1e-300; }},
      {"c (derived from zeta)", kInf, [](RobotParams& r, Actuation&, SolverOptions&) { r.k = 1e300, r.m_a = 1e300, r.zeta = 1e10; }},
  };
  for (const Method method : kMethods) {
    for (const Row& row : table) {
      INFO(method_name(method) << ": " << row.name << " = " << row.value);
      check_names(case_refusal(method, row.mutate), row.name, row.value);
    }
  }
  // Damping given twice or not at all.
  CHECK_THAT(case_refusal(Method::exact, [](RobotParams& r, Actuation&, SolverOptions&) { r.c = 1.0; }),
             Catch::Contains("zeta and c are both given"));
  CHECK_THAT(case_refusal(Method::exact, [](RobotParams& r, Actuation&, SolverOptions&) { r.zeta.reset(); }),
             Catch::Contains("neither zeta nor c"));
  // A trajectory too long to store names sample_interval.
  for (const Method method : kMethods) {
    const std::string message = case_refusal(method, [](RobotParams&, Actuation&, SolverOptions& o) {
      o.trajectory = true;
      o.sample_interval = 1e-300;
    });
    check_names(message, "sample_interval", 1e-300);
  }
}

TEST_CASE("hardening: the Simulator constructor and Simulator::run refuse like simulate", "[hardening][validation]") {
  SolverOptions bad;
  bad.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  bad.atol = -1.0;
  check_names(refusal([&] { Simulator sim(bad); }), "atol", -1.0);
  Simulator sim;
  RobotParams robot;
  robot.g = kNaN;
  JumpResult out;
  check_names(refusal([&] { sim.run(robot, test::drive(8.0, 0.0), out); }), "g", kNaN);
  // The simulator is still usable after a refusal.
  CHECK(sim.run(RobotParams{}, test::drive(8.0, 0.0)).status == Status::ok);
}

namespace {

Grid small_grid() {
  Grid g;
  g.frequency = {6.0, 8.0, 10.0, 12.0};
  g.phase = {0.0, 1.0, 2.0, 3.0};
  g.amplitude = {0.002, 0.003, 0.004, 0.005};
  g.cycles = {1.0, 2.0, 3.0, 4.0};
  return g;
}

std::vector<double>& grid_list(Grid& g, const std::string& name) {
  if (name == "frequency") return g.frequency;
  if (name == "phase") return g.phase;
  if (name == "amplitude") return g.amplitude;
  return g.cycles;
}

}  // namespace

TEST_CASE("hardening: a Grid list that is empty or bad at index k names the list and k", "[hardening][validation]") {
  struct Row {
    const char* list;
    std::vector<double> bad;
  };
  const std::vector<Row> table = {
      {"frequency", {kNaN, kInf, -kInf, 0.0, -1.0}},
      {"phase", {kNaN, kInf, -kInf}},
      {"amplitude", {kNaN, kInf, -kInf, -1e-3}},
      {"cycles", {kNaN, kInf, -kInf, 0.0, -2.0}},
  };
  for (const Row& row : table) {
    Grid empty = small_grid();
    grid_list(empty, row.list).clear();
    const std::string message = refusal([&] { run_sweep(empty); });
    INFO("empty " << row.list << ": " << message);
    CHECK(message.rfind(std::string(row.list) + ": empty list", 0) == 0);
    for (const std::size_t k : {std::size_t(0), std::size_t(2), std::size_t(3)}) {
      for (const double value : row.bad) {
        Grid g = small_grid();
        grid_list(g, row.list)[k] = value;
        const std::string name = std::string(row.list) + "[" + std::to_string(k) + "]";
        INFO(name << " = " << value);
        check_names(refusal([&] { g.validate(); }), name, value);
        for (const Method method : kMethods) {
          SweepOptions s;
          s.method = method;
          s.threads = 2;
          check_names(refusal([&] { run_sweep(g, {}, {}, s); }), name, value);
        }
      }
    }
  }
  // A bad robot in the robot list names its index and field.
  Grid g = small_grid();
  g.robots.resize(3);
  g.robots[1].k = -1.0;
  check_names(refusal([&] { run_sweep(g); }), "robots[1].k", -1.0);
  g.robots[1] = RobotParams{};
  g.robots[2].e = kNaN;
  check_names(refusal([&] { run_sweep(g); }), "robots[2].e", kNaN);
  // The robot given to run_sweep, when the grid has none.
  RobotParams bad;
  bad.m_p = 0.0;
  check_names(refusal([&] { run_sweep(small_grid(), bad); }), "m_p", 0.0);
  // Bad solver options, through the sweep.
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.max_events = -1;
  check_names(refusal([&] { run_sweep(small_grid(), {}, o); }), "max_events", -1);
}

TEST_CASE("hardening: a Grid whose worst combination is refused fails up front, not half-way", "[hardening][validation]") {
  Grid g;
  g.frequency = {8.0, 1e100};  // each valid; only A = 1e10 at 1e100 Hz overflows A w^3
  g.amplitude = {0.004, 1e10};
  CHECK_THAT(refusal([&] { g.validate(); }), Catch::StartsWith("amplitude * (2 pi frequency)^3"));
  std::size_t calls = 0;
  SweepOptions s;
  s.threads = 1;
  s.progress = [&](std::size_t, std::size_t) { ++calls; };
  CHECK_THAT(refusal([&] { run_sweep(g, {}, {}, s); }), Catch::Contains("inf: must be finite"));
  CHECK(calls == 0);  // refused before any case ran
  Grid h;
  h.frequency = {1e-300, 8.0};
  h.cycles = {1.0, 1e300};
  CHECK_THAT(refusal([&] { h.validate(); }), Catch::StartsWith("cycles / frequency"));
  Grid u;
  u.frequency = {8.0, 1e100};
  u.cycles = {1e-300, 1.0};
  CHECK_THAT(refusal([&] { u.validate(); }), Catch::Contains("underflow"));
  // The same lists without the extreme pairing are fine.
  Grid ok;
  ok.frequency = {8.0, 1e100};
  ok.amplitude = {0.0, 1e-100};
  CHECK(refusal([&] { ok.validate(); }).empty());
}

TEST_CASE("hardening: SweepOptions, ranges and chunk arguments are refused by name and value", "[hardening][validation]") {
  const Grid g = small_grid();
  for (const int threads : {-1, -64, INT_MIN}) {
    SweepOptions s;
    s.threads = threads;
    check_names(refusal([&] { run_sweep(g, {}, {}, s); }), "threads", threads);
    check_names(refusal([&] { min_amplitude({8.0}, 0.0, 1.0, {}, {}, {}, s); }), "threads", threads);
  }
  for (const double interval : {kNaN, kInf, -kInf, 0.0, -0.1}) {
    SweepOptions s;
    s.progress_interval = interval;
    check_names(refusal([&] { run_sweep(g, {}, {}, s); }), "progress_interval", interval);
  }
  {
    SweepOptions s;
    s.method = static_cast<Method>(5);
    check_names(refusal([&] { run_sweep(g, {}, {}, s); }), "method", 5);
  }
  {
    SweepOptions s;
    s.max_result_bytes = 1;
    CHECK_THAT(refusal([&] { run_sweep(g, {}, {}, s); }), Catch::StartsWith("cases = 256"));
  }
  SweepResult out;
  CHECK_THAT(refusal([&] { run_sweep_range(g, 200, 100, out); }), Catch::StartsWith("range [200, 200 + 100)"));
  CHECK_THAT(refusal([&] { run_sweep_range(g, SIZE_MAX, 1, out); }), Catch::StartsWith("range ["));
  const ChunkConsumer sink = [](const SweepResult&) {};
  check_names(refusal([&] { sweep_chunks(g, 0, sink); }), "cases_per_chunk", 0);
  CHECK_THAT(refusal([&] { sweep_chunks(g, 10, ChunkConsumer{}); }), Catch::StartsWith("consume"));
}

TEST_CASE("hardening: min_amplitude's arguments are refused by name and value", "[hardening][validation]") {
  const auto amin = [](std::vector<double> f, double phase, double cycles, MinAmplitudeOptions b = {},
                       RobotParams r = {}, SolverOptions o = {}) {
    return refusal([&] { min_amplitude(f, phase, cycles, r, b, o); });
  };
  for (const double v : {kNaN, kInf, -kInf, 0.0, -1e-6}) {
    MinAmplitudeOptions b;
    b.resolution = v;
    check_names(amin({8.0}, 0.0, 1.0, b), "resolution", v);
    b = {};
    b.amplitude_max = v;
    check_names(amin({8.0}, 0.0, 1.0, b), "amplitude_max", v);
  }
  CHECK_THAT(amin({}, 0.0, 1.0), Catch::StartsWith("frequency: empty list"));
  for (const double v : {kNaN, kInf, -kInf, 0.0, -3.0}) check_names(amin({8.0, 9.0, v}, 0.0, 1.0), "frequency[2]", v);
  for (const double v : {kNaN, kInf, -kInf}) check_names(amin({8.0}, v, 1.0), "phase[0]", v);
  for (const double v : {kNaN, kInf, -kInf, 0.0, -1.0}) check_names(amin({8.0}, 0.0, v), "cycles[0]", v);
  RobotParams r;
  r.k = kNaN;
  check_names(amin({8.0}, 0.0, 1.0, {}, r), "k", kNaN);
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.rtol = 2.0;
  check_names(amin({8.0}, 0.0, 1.0, {}, {}, o), "rtol", 2.0);
}

// ---------------------------------------------------------------------------------------------
// Valid extremes work for both methods.

namespace {

JumpResult run_with(Method method, const RobotParams& robot, const Actuation& act, SolverOptions o = {}) {
  o.method = method;
  return simulate(robot, act, o);
}

// The two methods agree on a non-chaotic case (CVODE at its default tolerance).
void check_agree(const JumpResult& cv, const JumpResult& ex) {
  CHECK(cv.status == ex.status);
  CHECK(cv.n_flights == ex.n_flights);
  CHECK(cv.mode == ex.mode);
  CHECK(cv.h_max == Approx(ex.h_max).epsilon(1e-6).margin(1e-12));
  CHECK(cv.t_end == Approx(ex.t_end).epsilon(1e-6));
}

}  // namespace

TEST_CASE("hardening: valid extremes run with both methods and agree", "[hardening][extremes]") {
  const RobotParams paper;
  const double f0 = paper.natural_frequency();
  struct Row {
    const char* name;
    RobotParams robot;
    Actuation act;
    SolverOptions options;
    bool lifts;  // expected to lift off
  };
  RobotParams e0 = paper, e1 = paper, z0 = paper, c0 = paper, heavy_damping = paper;
  e0.e = 0.0;
  e1.e = 1.0;
  z0.zeta = 0.0;
  c0.zeta.reset();
  c0.c = 0.0;
  heavy_damping.zeta = 2.0;  // overdamped
  SolverOptions short_wait;
  short_wait.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  short_wait.time_after_stop = 0.5;
  SolverOptions endless_wait;
  endless_wait.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  endless_wait.time_after_stop = 1e20;  // once failed CVODE's first step (now bounded)
  SolverOptions huge_limits;
  huge_limits.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  huge_limits.max_steps = LONG_MAX;
  huge_limits.max_events = INT_MAX;
  SolverOptions coarse_trajectory;
  coarse_trajectory.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  coarse_trajectory.trajectory = true;
  coarse_trajectory.sample_interval = 1e3;  // only the event rows
  const std::vector<Row> table = {
      {"amplitude 0", paper, test::drive(8.0, 1.0, 0.0), {}, false},
      {"amplitude 0 at 1 kHz", paper, test::drive(1e3, 1.0, 0.0), {}, false},
      {"e = 0", e0, test::drive(8.0, M_PI / 2, 0.004, 3.0), {}, true},
      {"e = 1", e1, test::drive(8.0, M_PI / 2, 0.004, 3.0), {}, true},
      {"zeta = 0", z0, test::drive(12.0, 0.0, 0.004, 4.0), {}, true},
      {"c = 0", c0, test::drive(12.0, 0.0, 0.004, 4.0), {}, true},
      {"zeta = 2 (overdamped)", heavy_damping, test::drive(8.0, 1.0, 0.004, 2.0), {}, true},
      {"0.01 Hz, short time_after_stop", paper, test::drive(0.01, 0.0), short_wait, false},
      {"1e4 Hz", paper, test::drive(1e4, 0.0), {}, true},
      {"1e4 Hz, 1 mm", paper, test::drive(1e4, 1.0, 1e-3), {}, true},
      {"N = 1e-3", paper, test::drive(8.0, 1.0, 0.004, 1e-3), {}, false},
      {"N = 2.37 (not an integer)", paper, test::drive(8.0, 1.0, 0.004, 2.37), {}, true},
      {"phase 1e6", paper, test::drive(8.0, 1e6), {}, true},
      {"time_after_stop 1e20", paper, test::drive(8.0, 1.0), endless_wait, true},
      {"max_steps LONG_MAX, max_events INT_MAX", paper, test::drive(8.0, 1.0), huge_limits, true},
      {"sample_interval 1e3", paper, test::drive(8.0, 1.0), coarse_trajectory, true},
  };
  for (const Row& row : table) {
    INFO(row.name);
    const JumpResult cv = run_with(Method::cvode, row.robot, row.act, row.options);
    const JumpResult ex = run_with(Method::exact, row.robot, row.act, row.options);
    CHECK(cv.status == Status::ok);
    CHECK(ex.status == Status::ok);
    CHECK((ex.n_flights > 0) == row.lifts);
    CHECK(std::isfinite(cv.t_end));
    CHECK(std::isfinite(ex.t_end));
    CHECK(cv.t_end >= row.act.duration() * (1.0 - 1e-15));
    check_agree(cv, ex);
    if (row.act.amplitude == 0.0) {
      CHECK(cv.h_max == 0.0);
      CHECK(ex.h_max == 0.0);
      CHECK(ex.t_end == Approx(row.act.duration()));  // at rest, E < 0 at T ends it
    }
  }
  // A huge time limit changes nothing for a case that ends by itself.
  CHECK(run_with(Method::cvode, paper, test::drive(8.0, 1.0), endless_wait).h_max ==
        Approx(run_with(Method::cvode, paper, test::drive(8.0, 1.0)).h_max).epsilon(1e-9));
  (void)f0;
}

TEST_CASE("hardening: many cycles (N = 200 at f0) run to the end with both methods", "[hardening][extremes]") {
  const RobotParams paper;
  const double f0 = paper.natural_frequency();
  for (const double phase : {0.0, M_PI / 2}) {
    const Actuation act = test::drive(f0, phase, 0.004, 200.0);
    const JumpResult cv = run_with(Method::cvode, paper, act);
    const JumpResult ex = run_with(Method::exact, paper, act);
    for (const JumpResult* r : {&cv, &ex}) {
      CHECK(r->status == Status::ok);
      CHECK(r->n_flights > 20);
      CHECK(r->t_end > act.duration());
      CHECK(std::isfinite(r->h_max));
      const EventKind last = r->events.back().kind;
      CHECK((last == EventKind::touchdown || last == EventKind::energy_exhausted));
    }
    // Resonant bouncing over 200 cycles is chaotic: the methods agree on the early events only.
    REQUIRE(cv.events.size() > 8);
    REQUIRE(ex.events.size() > 8);
    for (std::size_t i = 0; i < 8; ++i) {
      CHECK(cv.events[i].kind == ex.events[i].kind);
      CHECK(cv.events[i].t == Approx(ex.events[i].t).epsilon(1e-6));
    }
  }
}
