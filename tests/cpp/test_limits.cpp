// Actuator limits (MODEL.md, "Actuator limits"): the waveform's own peaks against their closed
// forms, the first times they break, the motor's force and power from the simulation, and the
// refusals of bad limits.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "core_support.hpp"
#include "liftoff/error.hpp"
#include "liftoff/limits.hpp"

using namespace liftoff;
using liftoff::test::drive;

TEST_CASE("the waveform's peaks are the sine's closed forms, with the first time each breaks", "[limits]") {
  // x_a = A sin(w t + pi/2) over 1.25 cycles: x_a from A down to -A; |x_a'| = A w |sin(w t)|
  // first exceeds L at asin(L / (A w)) / w; |x_a''| = A w^2 |cos(w t)| starts at its peak.
  const Actuation a = drive(10.0, M_PI / 2, 0.004, 1.25);
  const double A = a.amplitude, w = a.omega();
  ActuatorLimits lim;
  lim.stroke = std::make_pair(-0.003, 0.0045);
  lim.max_speed = 0.5 * A * w;
  lim.max_acceleration = 2.0 * A * w * w;
  const LimitReport r = check_limits(Waveform(a), lim);
  const LimitCheck &lo = *r.find("stroke_min"), &hi = *r.find("stroke_max"), &speed = *r.find("speed"),
                   &acc = *r.find("acceleration");
  CHECK(lo.peak == Approx(-A).epsilon(1e-14));
  CHECK(lo.t_peak == Approx(M_PI / w).epsilon(1e-6));  // w t = pi: x_a = -A
  CHECK(lo.broken);
  CHECK(*lo.limit == -0.003);
  // x_a = A cos(w t) falls below -0.003 first at w t = acos(-0.75).
  CHECK(lo.t_first == Approx(std::acos(-0.75) / w).epsilon(1e-12));
  CHECK(hi.peak == Approx(A).epsilon(1e-14));
  CHECK_FALSE(hi.broken);
  CHECK(std::isnan(hi.t_first));
  CHECK(speed.peak == Approx(A * w).epsilon(1e-14));
  CHECK(speed.broken);
  CHECK(speed.t_first == Approx(std::asin(0.5) / w).epsilon(1e-12));
  CHECK(acc.peak == Approx(A * w * w).epsilon(1e-14));
  CHECK_FALSE(acc.broken);
  CHECK_FALSE(r.ok());
  CHECK(r.find("force") == nullptr);  // the waveform alone has no force
}

TEST_CASE("force and power limits: impulses break them at once, a rest-to-rest drive by its peaks", "[limits]") {
  const RobotParams robot;
  ActuatorLimits lim;
  lim.max_force = 1e6;
  lim.max_power = 1e6;
  // phi = 0: x_a' jumps to A w at the start, an impulse, so the force is unbounded from t = 0.
  const LimitReport jumpy = check_limits(robot, Waveform(drive(15.0, 0.0)), lim);
  CHECK(std::isinf(jumpy.find("force")->peak));
  CHECK(jumpy.find("force")->broken);
  CHECK(jumpy.find("force")->t_first == 0.0);
  CHECK(jumpy.find("power")->broken);
  // phi = 3 pi / 2 starts and stops at rest: the force is the meter's peak_force.
  const Actuation smooth = drive(1.54 * robot.natural_frequency(), 1.5 * M_PI);
  const JumpResult res = simulate(robot, smooth);
  REQUIRE(res.n_impulses == 0);
  const LimitReport free = check_limits(robot, Waveform(smooth), lim);
  CHECK(free.ok());
  CHECK(free.find("force")->peak == Approx(res.peak_force).epsilon(1e-14));
  CHECK(free.find("power")->peak >= res.peak_motor_power);
  // Just under the peak: broken, at a time before the peak's.
  lim.max_force = 0.999 * res.peak_force;
  const LimitReport tight = check_limits(robot, Waveform(smooth), lim);
  const LimitCheck& f = *tight.find("force");
  CHECK(f.broken);
  CHECK(f.t_first >= 0.0);
  CHECK(f.t_first <= f.t_peak);
  CHECK(f.t_peak <= smooth.duration());
  // The rows are T / 20000 apart whatever the options' sample_interval: a 1 ns interval (which
  // once made the fuzzer's case record 3 million rows) gives the same first time and peak time.
  SolverOptions fine;
  fine.sample_interval = 1e-9;
  const LimitReport fine_report = check_limits(robot, Waveform(smooth), lim, fine);
  const LimitCheck& g = *fine_report.find("force");
  CHECK(g.t_first == f.t_first);
  CHECK(g.t_peak == f.t_peak);
}

TEST_CASE("bad limits are refused with their name and value", "[limits][validation]") {
  const auto refusal = [](const ActuatorLimits& l) {
    try {
      l.validate();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  ActuatorLimits swapped;
  swapped.stroke = std::make_pair(0.004, -0.004);
  CHECK_THAT(refusal(swapped), Catch::StartsWith("stroke.min = 0.004") && Catch::Contains("stroke.max = -0.004"));
  ActuatorLimits negative;
  negative.max_force = -1.0;
  CHECK_THAT(refusal(negative), Catch::StartsWith("max_force = -1"));
  ActuatorLimits nan;
  nan.max_speed = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(refusal(nan), Catch::StartsWith("max_speed = nan"));
  ActuatorLimits inf_stroke;
  inf_stroke.stroke = std::make_pair(-INFINITY, 0.0);
  CHECK_THAT(refusal(inf_stroke), Catch::StartsWith("stroke.min = -inf"));
  CHECK(refusal(ActuatorLimits{}) == "(accepted)");
}
