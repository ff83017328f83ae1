#include "liftoff/actuation.hpp"

#include <cmath>

#include "model/check.hpp"

namespace liftoff {

void Actuation::validate() const {
  using namespace detail;
  require_nonnegative("amplitude", amplitude);
  require_positive("frequency", frequency);
  require_finite("phase", phase);
  require_positive("cycles", cycles);
  // T = N / f must be a usable time: finite, and not so small that t = T is t = 0.
  if (!std::isfinite(duration()))
    fail_parameter("cycles / frequency", duration(), "must be finite");
  if (!(duration() > 0.0)) fail_parameter("cycles / frequency", duration(), "must not underflow to 0");
  const double w = omega();
  require_finite("amplitude * (2 pi frequency)^3", amplitude * w * w * w);
}

double Actuation::omega() const { return 2.0 * M_PI * frequency; }

double Actuation::position(double t) const {
  const double tc = std::fmin(std::fmax(t, 0.0), duration());
  // The end of the burst is at angle 2 pi N + phi, computed as such rather than as omega*T
  // so that an integer N ends exactly where it started.
  const double angle = tc >= duration() ? 2.0 * M_PI * cycles + phase : omega() * tc + phase;
  return amplitude * std::sin(angle);
}

double Actuation::velocity(double t) const {
  if (t < 0.0 || t > duration()) return 0.0;
  const double angle = t >= duration() ? 2.0 * M_PI * cycles + phase : omega() * t + phase;
  return amplitude * omega() * std::cos(angle);
}

double Actuation::acceleration(double t) const {
  if (t < 0.0 || t > duration()) return 0.0;
  const double w = omega();
  return -amplitude * w * w * std::sin(w * t + phase);
}

double Actuation::jerk(double t) const {
  if (t < 0.0 || t > duration()) return 0.0;
  const double w = omega();
  return -amplitude * w * w * w * std::cos(w * t + phase);
}

Derivatives Actuation::at(double t, int) const {
  const double w = omega(), angle = w * t + phase, s = std::sin(angle), c = std::cos(angle);
  return Derivatives{amplitude * s, amplitude * w * c, -amplitude * w * w * s, -amplitude * w * w * w * c};
}

}  // namespace liftoff
