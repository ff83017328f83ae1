// libFuzzer target: arbitrary bytes become RobotParams, Actuation and SolverOptions (raw double
// bit patterns, NaN, +/-inf, huge, tiny, zero, negative, near the paper's values), simulated
// with both methods, and a small run_sweep; and waveforms of the harmonics and ppoly families
// (any number of terms or pieces, any degree, any values, sometimes with a trajectory or without
// the motor's meter) simulated with every method (the exact method's closed forms for every
// family) and in a small run_batch. InvalidArgument is an accepted outcome; anything
// else (another exception, a crash, a sanitizer report, a hang past -timeout) is a failure.
//
//   cmake -S . -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DLIFTOFF_BUILD_FUZZ=ON \
//         -DLIFTOFF_SANITIZE=address,undefined && cmake --build build/fuzz --target fuzz_simulate
//   build/fuzz/fuzz/fuzz_simulate -max_total_time=60 -timeout=10 CORPUS_DIR
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <vector>

#include "liftoff/batch.hpp"
#include "liftoff/limits.hpp"
#include "liftoff/error.hpp"
#include "liftoff/simulate.hpp"
#include "liftoff/sweep.hpp"

using namespace liftoff;

namespace {

// A double from the input: raw bits, an edge value, or a value near `typical` (log-scale
// factor 2^[-16, 16), sign flipped sometimes), so that many inputs pass validation and run.
double next_double(FuzzedDataProvider& in, double typical) {
  static constexpr double kEdges[] = {0.0,
                                      -0.0,
                                      1.0,
                                      -1.0,
                                      std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::infinity(),
                                      -std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::min(),
                                      std::numeric_limits<double>::denorm_min(),
                                      1e300,
                                      1e-300,
                                      1e30,
                                      1e-30,
                                      1.0000000000000002,
                                      0.9999999999999999};
  const std::uint8_t selector = in.ConsumeIntegral<std::uint8_t>();
  if (selector < 48) {
    const std::uint64_t bits = in.ConsumeIntegral<std::uint64_t>();
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  if (selector < 96) return kEdges[selector % (sizeof kEdges / sizeof kEdges[0])];
  const double factor = std::ldexp(1.0, int(in.ConsumeIntegral<std::uint8_t>() % 32) - 16);
  return (selector < 104 ? -1.0 : 1.0) * typical * factor;
}

RobotParams make_robot(FuzzedDataProvider& in) {
  RobotParams r;
  r.m_a = next_double(in, 1.003);
  r.m_p = next_double(in, 0.175);
  r.k = next_double(in, 5800.0);
  switch (in.ConsumeIntegral<std::uint8_t>() % 4) {
    case 0: r.zeta = next_double(in, 0.01); break;
    case 1: r.zeta.reset(), r.c = next_double(in, 1.0); break;
    case 2: r.c = next_double(in, 1.0); break;  // both: refused
    default: r.zeta.reset(); break;              // neither: refused
  }
  r.g = next_double(in, 2.7);
  r.e = next_double(in, 0.8);
  return r;
}

Actuation make_actuation(FuzzedDataProvider& in) {
  Actuation a;
  a.amplitude = next_double(in, 0.004);
  a.frequency = next_double(in, 11.0);
  a.phase = next_double(in, 1.0);
  a.cycles = next_double(in, 1.0);
  return a;
}

SolverOptions make_options(FuzzedDataProvider& in) {
  SolverOptions o;
  o.scheme = in.ConsumeBool() ? CvodeScheme::adams_fixed_point : CvodeScheme::bdf_newton_dense;
  if (in.ConsumeBool()) o.rtol = next_double(in, 1e-8);
  if (in.ConsumeBool()) o.atol = next_double(in, 1e-10);
  // Bounded work per case: at most 20000 steps (CVODE) or closed-form evaluations (exact),
  // and sometimes an invalid limit.
  o.max_steps = in.ConsumeIntegralInRange<long>(-2, 20000);
  o.max_events = in.ConsumeIntegralInRange<int>(-2, 2000);
  o.time_after_stop = in.ConsumeBool() ? next_double(in, 1.0) : 1.0;
  if (in.ConsumeBool()) o.initial_state = State{next_double(in, -1e-3), next_double(in, 0.1)};
  if (in.ConsumeBool()) {
    o.trajectory = true;
    o.sample_interval = next_double(in, 1e-3);
  }
  return o;
}

// A trajectory's rows are bounded by validation at 1e8; keep the fuzzer's to 1e5.
void bound_trajectory(const Actuation& a, SolverOptions& o) {
  if (!o.trajectory) return;
  const double rows = (a.cycles / a.frequency + o.time_after_stop) / o.sample_interval;
  if (!(rows < 1e5)) o.trajectory = false;
}

void check_result(const JumpResult& r) {
  // A result always says how it ended; a failed case always says why.
  const int s = static_cast<int>(r.status);
  if (s < 0 || s > static_cast<int>(Status::solver_failure)) std::abort();
  if (r.status != Status::ok && r.message.empty()) std::abort();
  if (r.n_flights != int(r.flights.size())) std::abort();
  if (r.events.empty() || r.events.front().kind != EventKind::start) std::abort();
  // The motor: a peak is never negative, and the positive work never below zero (NaN allowed).
  if (r.peak_force < 0.0 || r.positive_work < 0.0) std::abort();
}

// With LIFTOFF_FUZZ_VERBOSE set, prints each case (to read a reproducer: fuzz_simulate FILE).
void describe(const RobotParams& r, const Actuation& a, const SolverOptions& o) {
  if (std::getenv("LIFTOFF_FUZZ_VERBOSE") == nullptr) return;
  std::fprintf(stderr,
               "m_a=%.17g m_p=%.17g k=%.17g zeta=%s%.17g c=%s%.17g g=%.17g e=%.17g\n"
               "A=%.17g f=%.17g phase=%.17g N=%.17g\n"
               "scheme=%d rtol=%.17g atol=%.17g max_steps=%ld max_events=%d time_after_stop=%.17g "
               "initial_state=%s(%.17g, %.17g) trajectory=%d sample_interval=%.17g\n",
               r.m_a, r.m_p, r.k, r.zeta ? "" : "none:", r.zeta.value_or(0.0), r.c ? "" : "none:", r.c.value_or(0.0),
               r.g, r.e, a.amplitude, a.frequency, a.phase, a.cycles, int(o.scheme), o.rtol, o.atol, o.max_steps,
               o.max_events, o.time_after_stop, o.initial_state ? "" : "none:",
               o.initial_state ? o.initial_state->x : 0.0, o.initial_state ? o.initial_state->v : 0.0,
               int(o.trajectory), o.sample_interval);
  if (const CompliantPlatform* p = r.substrate.compliant())
    std::fprintf(stderr, "platform m_s=%.17g k_s=%.17g zeta_s=%s%.17g c_s=%s%.17g\n", p->m_s, p->k_s,
                 p->zeta_s ? "" : "none:", p->zeta_s.value_or(0.0), p->c_s ? "" : "none:", p->c_s.value_or(0.0));
  if (const GranularBed* b = r.substrate.granular())
    std::fprintf(stderr, "bed k_g=%.17g b_g=%.17g m_f=%.17g alpha=%.17g m_add_max=%.17g\n", b->k_g, b->b_g, b->m_f,
                 b->alpha, b->m_add_max);
  if (!r.substrate.rigid()) std::fprintf(stderr, "nonstiff=%d\n", int(o.nonstiff));
}

void simulate_both(const RobotParams& robot, const Actuation& act, SolverOptions o) {
  bound_trajectory(act, o);
  describe(robot, act, o);
  for (const Method m : {Method::cvode, Method::exact}) {
    o.method = m;
    try {
      check_result(simulate(robot, act, o));
    } catch (const InvalidArgument&) {
      // refused input: accepted
    }
  }
}

void small_sweep(FuzzedDataProvider& in, const RobotParams& robot, SolverOptions o) {
  Grid g;
  const auto list = [&](std::vector<double>& v, double typical) {
    v.clear();
    const int n = in.ConsumeIntegralInRange<int>(0, 2);  // 0: an empty list, refused
    for (int i = 0; i < n; ++i) v.push_back(next_double(in, typical));
  };
  list(g.frequency, 11.0);
  list(g.phase, 1.0);
  list(g.amplitude, 0.004);
  list(g.cycles, 1.0);
  SweepOptions s;
  s.threads = in.ConsumeIntegralInRange<int>(-1, 3);
  s.chunk = in.ConsumeBool() ? 0 : in.ConsumeIntegral<std::size_t>();
  s.progress_interval = in.ConsumeBool() ? 0.1 : next_double(in, 0.01);
  std::size_t progress_calls = 0;
  s.progress = [&](std::size_t done, std::size_t total) {
    ++progress_calls;
    if (done > total) std::abort();
  };
  const Method method = in.ConsumeBool() ? Method::cvode : Method::exact;
  o.trajectory = false;
  o.max_steps = std::min(o.max_steps, 2000L);  // at most 16 cases
  s.method = method;
  try {
    const SweepResult r = run_sweep(g, robot, o, s);
    if (r.size() != g.size() || r.n_done != g.size() || r.cancelled) std::abort();
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (r.done[i] != 1) std::abort();
      // Exactly the failed rows carry a message.
      if ((r.status[i] != Status::ok) != (r.messages.count(i) == 1)) std::abort();
    }
  } catch (const InvalidArgument&) {
  }
}

// A harmonics or ppoly waveform from the input: sizes around and past the limits (K up to 34,
// degree up to 6, up to 6 pieces), breakpoints as running sums (sometimes decreasing or equal),
// and values from next_double.
Waveform make_waveform(FuzzedDataProvider& in) {
  if (in.ConsumeBool()) {
    Harmonics h;
    h.frequency = next_double(in, 11.0);
    h.cycles = next_double(in, 1.0);
    h.offset = in.ConsumeBool() ? next_double(in, 0.001) : 0.0;
    const int k = in.ConsumeIntegralInRange<int>(0, 34);
    for (int i = 0; i < k; ++i) h.amplitudes.push_back(next_double(in, 0.004 / (i + 1)));
    const int kp = in.ConsumeBool() ? k : in.ConsumeIntegralInRange<int>(0, 34);  // sometimes a mismatch
    for (int i = 0; i < kp; ++i) h.phases.push_back(next_double(in, 1.0));
    return Waveform(h);
  }
  PiecewisePolynomial p;
  const int pieces = in.ConsumeIntegralInRange<int>(0, 6), rows = in.ConsumeIntegralInRange<int>(0, 7);
  double t = in.ConsumeBool() ? 0.0 : next_double(in, 0.0);
  p.breakpoints.push_back(t);
  for (int i = 0; i < pieces; ++i) p.breakpoints.push_back(t += next_double(in, 0.02));
  // Mostly continuous pieces, so that many pass validation: each piece's constant term is the
  // previous piece's end value unless the input says otherwise.
  p.coefficients.assign(std::size_t(rows), std::vector<double>(std::size_t(pieces), 0.0));
  for (int i = 0; i < pieces; ++i)
    for (int j = 0; j < rows; ++j) p.coefficients[std::size_t(j)][std::size_t(i)] = next_double(in, 0.004);
  if (rows > 0 && pieces > 1 && in.ConsumeBool()) {
    for (int i = 1; i < pieces; ++i) {
      double end = 0.0;
      const double h = p.breakpoints[std::size_t(i)] - p.breakpoints[std::size_t(i) - 1];
      for (int j = 0; j < rows; ++j) end = end * h + p.coefficients[std::size_t(j)][std::size_t(i) - 1];
      p.coefficients[std::size_t(rows) - 1][std::size_t(i)] = end;
    }
  }
  return Waveform(p);
}

void simulate_waveform(FuzzedDataProvider& in, const RobotParams& robot, SolverOptions o) {
  const Waveform w = make_waveform(in);
  // A trajectory sometimes (at most 1e5 rows), the motor's meter sometimes off.
  bool valid = true;
  try {
    w.validate();  // before duration(), which reads the breakpoints
  } catch (const InvalidArgument&) {
    valid = false;
  }
  if (o.trajectory && !(valid && (w.duration() + o.time_after_stop) / o.sample_interval < 1e5)) o.trajectory = false;
  o.motor = in.ConsumeBool();
  o.max_steps = std::min(o.max_steps, 5000L);
  // Every family has the exact method's closed forms now: exact and auto run them (auto as exact).
  for (const Method m : {Method::cvode, Method::exact, Method::automatic}) {
    o.method = m;
    try {
      const JumpResult r = simulate(robot, w, o);
      check_result(r);
      if (r.method != (m == Method::cvode ? Method::cvode : Method::exact)) std::abort();
    } catch (const InvalidArgument&) {
    }
  }
  SweepOptions s;
  s.threads = in.ConsumeIntegralInRange<int>(1, 2);
  o.method = Method::automatic;
  try {
    const SweepResult r = run_batch(robot, {w, Waveform(make_actuation(in))}, o, s);
    if (r.size() != 2 || r.n_done != 2 || r.cancelled) std::abort();
  } catch (const InvalidArgument&) {
  }
  // Actuator limits of any values (lo > hi, negative, NaN: refused by name), on the waveform alone
  // and with the simulated motor.
  ActuatorLimits limits;
  if (in.ConsumeBool()) limits.stroke = std::make_pair(next_double(in, -0.004), next_double(in, 0.004));
  if (in.ConsumeBool()) limits.max_speed = next_double(in, 1.0);
  if (in.ConsumeBool()) limits.max_acceleration = next_double(in, 100.0);
  if (in.ConsumeBool()) limits.max_force = next_double(in, 20.0);
  if (in.ConsumeBool()) limits.max_power = next_double(in, 5.0);
  try {
    const LimitReport report = in.ConsumeBool() ? check_limits(w, limits) : check_limits(robot, w, limits, o);
    if (report.checks.size() < 4) std::abort();
    for (const LimitCheck& c : report.checks)
      if (c.broken != (c.limit.has_value() && !std::isnan(c.t_first))) std::abort();
  } catch (const InvalidArgument&) {
  }
}

// A compliant platform or a granular bed of any values (bad ones refused by name: masses and
// stiffnesses <= 0, both or neither platform damping, negative m_f or alpha), run on CVODE and
// auto (which must pick CVODE), refused by exact, and in a batch with rigid ground.
void simulate_on_substrate(FuzzedDataProvider& in, RobotParams robot, SolverOptions o) {
  if (in.ConsumeBool()) {
    CompliantPlatform p;
    p.m_s = next_double(in, 1.178);
    p.k_s = next_double(in, 5800.0);
    switch (in.ConsumeIntegral<std::uint8_t>() % 4) {
      case 0: p.zeta_s = next_double(in, 0.05); break;
      case 1: p.zeta_s.reset(), p.c_s = next_double(in, 5.0); break;
      case 2: p.c_s = next_double(in, 5.0); break;  // both: refused
      default: p.zeta_s.reset(); break;              // neither: refused
    }
    robot.substrate = p;
  } else {
    GranularBed b;
    b.k_g = next_double(in, 2000.0);
    b.b_g = next_double(in, 200.0);
    if (in.ConsumeBool()) b.m_f = next_double(in, 0.02);  // a foot with mass, or a bad one
    b.alpha = next_double(in, 2.0);
    b.m_add_max = next_double(in, 0.05);
    robot.substrate = b;
  }
  const Actuation act = make_actuation(in);
  o.nonstiff = static_cast<NonstiffScheme>(in.ConsumeIntegralInRange<int>(0, 2));  // every non-stiff integrator
  o.max_steps = std::min(o.max_steps, 5000L);
  // A trajectory of at most 1e5 rows, as for the waveforms (more is work, not a fault).
  if (o.trajectory && !((act.duration() + o.time_after_stop) / o.sample_interval < 1e5)) o.trajectory = false;
  describe(robot, act, o);
  for (const Method m : {Method::cvode, Method::automatic, Method::exact}) {
    o.method = m;
    try {
      const JumpResult r = simulate(robot, act, o);
      if (m == Method::exact || r.method != Method::cvode) std::abort();  // exact has no closed forms here
      check_result(r);
      if (r.z_max < 0.0 && std::isfinite(r.z_max) && robot.substrate.granular()) std::abort();
    } catch (const InvalidArgument&) {
    }
  }
  try {
    SweepOptions s;
    s.threads = in.ConsumeIntegralInRange<int>(1, 2);
    o.method = Method::automatic;
    const SweepResult r = run_batch({robot, RobotParams{}}, {Waveform(act)}, o, s);
    if (r.size() != 2 || r.n_done != 2) std::abort();
  } catch (const InvalidArgument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const RobotParams robot = make_robot(in);
  const Actuation act = make_actuation(in);
  const SolverOptions options = make_options(in);
  simulate_both(robot, act, options);
  if (in.ConsumeBool()) small_sweep(in, robot, options);
  if (in.ConsumeBool()) simulate_waveform(in, robot, options);
  if (in.ConsumeBool()) simulate_on_substrate(in, robot, options);
  return 0;
}
