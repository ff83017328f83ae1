#include "liftoff/limits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "liftoff/error.hpp"
#include "model/check.hpp"

namespace liftoff {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The extreme of g over [t0, t1] (g's values at the ends included) and the first time g exceeds
// `limit`: samples `n` apart in time, each discrete local maximum polished by golden-section
// search (to 1e-10 of the spacing, the value to about 1e-20 of its scale), and the first sample
// above the limit bisected back to the crossing.
struct Extreme {
  double peak = -kInf, t_peak = kNaN, t_first = kNaN;
};

void scan(const std::function<double(double)>& g, double t0, double t1, int n, std::optional<double> limit,
          Extreme& out) {
  const double h = (t1 - t0) / n;
  double prev2 = kNaN, prev = g(t0), t_prev = t0;
  const auto take = [&](double t, double v) {
    if (v > out.peak) {
      out.peak = v;
      out.t_peak = t;
    }
  };
  const auto first_above = [&](double lo, double hi) {
    // g(lo) <= limit < g(hi): bisect to the crossing.
    for (int i = 0; i < 200 && hi - lo > 1e-15 * std::fmax(1.0, std::fabs(hi)); ++i) {
      const double mid = 0.5 * (lo + hi);
      (g(mid) > *limit ? hi : lo) = mid;
    }
    return hi;
  };
  take(t0, prev);
  if (limit && std::isnan(out.t_first) && prev > *limit) out.t_first = t0;
  for (int i = 1; i <= n; ++i) {
    const double t = i == n ? t1 : t0 + i * h, v = g(t);
    take(t, v);
    if (limit && std::isnan(out.t_first) && v > *limit) out.t_first = first_above(t_prev, t);
    if (i >= 2 && prev >= prev2 && prev >= v) {
      // A maximum in (t - 2h, t): golden-section search.
      double a = t - 2.0 * h, b = t;
      const double r = 0.5 * (std::sqrt(5.0) - 1.0);
      double c = b - r * (b - a), d = a + r * (b - a), gc = g(c), gd = g(d);
      for (int k = 0; k < 60 && b - a > 1e-10 * h; ++k) {
        if (gc > gd) {
          b = d, d = c, gd = gc, c = b - r * (b - a), gc = g(c);
        } else {
          a = c, c = d, gc = gd, d = a + r * (b - a), gd = g(d);
        }
      }
      take(c, gc);
      take(d, gd);
      // A narrow excursion above the limit between two samples: its crossing lies before the peak.
      if (limit && std::isnan(out.t_first) && std::fmax(gc, gd) > *limit) out.t_first = first_above(t - 2.0 * h, gc > gd ? c : d);
    }
    prev2 = prev;
    prev = v;
    t_prev = t;
  }
}

// The extreme of g over the waveform's pieces, each sampled from its own polynomial (the
// one-sided limits at breakpoints).
Extreme waveform_extreme(const Waveform& w, std::optional<double> limit, const std::function<double(const Derivatives&)>& f) {
  Extreme out;
  const double scale = w.time_scale();
  // A periodic waveform takes all its values within its first period: its extremes and first
  // crossings lie there, however many cycles it runs.
  const double end = std::fmin(w.duration(), w.period());
  for (int i = 0; i < w.pieces() && w.piece_start(i) < end; ++i) {
    const double t0 = w.piece_start(i), t1 = std::fmin(w.piece_start(i + 1), end);
    // A polynomial piece (degree <= 5) has at most four extrema of each quantity: 64 samples
    // separate them. A periodic family's one period holds 64 per period of its fastest term.
    const double samples = std::isfinite(w.period()) ? std::ceil(64.0 * (t1 - t0) / scale) : 64.0;
    const int n = int(std::clamp(samples, 64.0, 1e5));
    scan([&](double t) { return f(w.at(t, i)); }, t0, t1, n, limit, out);
  }
  return out;
}

LimitCheck make_check(const char* name, const Extreme& e, std::optional<double> limit, double sign = 1.0) {
  LimitCheck c;
  c.name = name;
  c.peak = sign * e.peak;
  c.t_peak = e.t_peak;
  c.limit = limit;
  c.broken = limit.has_value() && !std::isnan(e.t_first);
  c.t_first = c.broken ? e.t_first : kNaN;
  return c;
}

// F_m and P_m of a waveform with impulses are unbounded: the check breaks at the first one.
void unbounded_at_impulses(const Waveform& w, LimitCheck& c) {
  const std::vector<double> times = w.impulse_times();
  if (times.empty()) return;
  c.peak = kInf;
  c.t_peak = times.front();
  c.broken = c.limit.has_value();
  c.t_first = c.broken ? times.front() : kNaN;
}

}  // namespace

void ActuatorLimits::validate() const {
  if (stroke) {
    detail::require_finite("stroke.min", stroke->first);
    detail::require_finite("stroke.max", stroke->second);
    if (stroke->first > stroke->second) {
      char requirement[80];
      std::snprintf(requirement, sizeof requirement, "must not be above stroke.max = %.17g", stroke->second);
      detail::fail_parameter("stroke.min", stroke->first, requirement);
    }
  }
  const std::pair<const char*, const std::optional<double>*> maxima[] = {
      {"max_speed", &max_speed}, {"max_acceleration", &max_acceleration}, {"max_force", &max_force}, {"max_power", &max_power}};
  for (const auto& [name, value] : maxima) {
    if (!*value) continue;
    detail::require_nonnegative(name, **value);
  }
}

bool LimitReport::ok() const {
  return std::none_of(checks.begin(), checks.end(), [](const LimitCheck& c) { return c.broken; });
}

const LimitCheck* LimitReport::find(const std::string& name) const {
  for (const LimitCheck& c : checks)
    if (c.name == name) return &c;
  return nullptr;
}

LimitReport check_limits(const Waveform& waveform, const ActuatorLimits& limits) {
  waveform.validate();
  limits.validate();
  LimitReport r;
  const std::optional<double> lo = limits.stroke ? std::optional<double>(-limits.stroke->first) : std::nullopt;
  const std::optional<double> hi = limits.stroke ? std::optional<double>(limits.stroke->second) : std::nullopt;
  // The lowest x_a as the highest -x_a, against -x_min.
  r.checks.push_back(make_check("stroke_min", waveform_extreme(waveform, lo, [](const Derivatives& d) { return -d.x; }), lo, -1.0));
  if (r.checks.back().limit) r.checks.back().limit = limits.stroke->first;
  r.checks.push_back(make_check("stroke_max", waveform_extreme(waveform, hi, [](const Derivatives& d) { return d.x; }), hi));
  r.checks.push_back(make_check("speed", waveform_extreme(waveform, limits.max_speed, [](const Derivatives& d) { return std::fabs(d.v); }), limits.max_speed));
  r.checks.push_back(make_check("acceleration", waveform_extreme(waveform, limits.max_acceleration, [](const Derivatives& d) { return std::fabs(d.a); }), limits.max_acceleration));
  return r;
}

LimitReport check_limits(const RobotParams& robot, const Waveform& waveform, const ActuatorLimits& limits,
                         const SolverOptions& options) {
  LimitReport r = check_limits(waveform, limits);
  robot.validate();
  // The case to the stop, with its motor and rows T / 20000 apart for the first times: that
  // spacing whatever options.sample_interval says, so the rows (and the cost) stay bounded.
  SolverOptions o = options;
  o.motor = true;
  o.trajectory = true;
  o.sample_interval = waveform.duration() / 20000.0;
  o.time_after_stop = std::min(options.time_after_stop, o.sample_interval);
  const JumpResult res = simulate(robot, waveform, o);
  const Trajectory& tr = res.trajectory;
  const double T = waveform.duration();
  // The rows over (0, T): row 0 is the rest at 0-, and the stop's first row is T-.
  const auto rows = [&](const std::function<double(std::size_t)>& g, std::optional<double> limit, Extreme& e) {
    for (std::size_t i = 1; i < tr.size() && tr.t[i] <= T; ++i) {
      const double v = g(i);
      if (v > e.peak) {
        e.peak = v;
        e.t_peak = tr.t[i];
      }
      if (limit && std::isnan(e.t_first) && v > *limit) e.t_first = tr.t[i];
      if (tr.t[i] == T) break;
    }
  };
  // Each from the rows (its time and first crossing), its supremum from the meter where the
  // rows can only approach it (|F_m|; P_m's positive side, the rows giving the regenerating one).
  const auto motor_check = [&](const char* name, const std::vector<double>& column, double meter_peak,
                               std::optional<double> limit) {
    Extreme e;
    rows([&](std::size_t i) { return std::fabs(column[i]); }, limit, e);
    if (meter_peak > e.peak) e.peak = meter_peak;
    if (limit && std::isnan(e.t_first) && e.peak > *limit) e.t_first = e.t_peak;
    LimitCheck c = make_check(name, e, limit);
    unbounded_at_impulses(waveform, c);
    r.checks.push_back(c);
  };
  motor_check("force", tr.f_motor, res.peak_force, limits.max_force);
  motor_check("power", tr.p_motor, res.peak_motor_power, limits.max_power);
  return r;
}

}  // namespace liftoff
