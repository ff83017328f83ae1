#include "liftoff/harmonics.hpp"

#include <cmath>
#include <string>

#include "exact/exact_math.hpp"
#include "liftoff/error.hpp"
#include "model/check.hpp"

namespace liftoff {

void Harmonics::validate() const {
  using namespace detail;
  require_positive("frequency", frequency);
  require_positive("cycles", cycles);
  require_finite("offset", offset);
  const std::size_t K = amplitudes.size();
  if (K == 0 || K > max_terms)
    fail_parameter("len(amplitudes)", double(K), "must be 1 to 32 (the number of harmonics K)");
  if (phases.size() != K)
    throw InvalidArgument("len(phases) = " + std::to_string(phases.size()) + ": must equal len(amplitudes) = " +
                          std::to_string(K));
  double speed = 0.0;  // sum |A_k| (k w)^3, the largest |x_a'''|: it must be a usable number
  for (std::size_t k = 0; k < K; ++k) {
    // The names are built only for a value that fails.
    if (!std::isfinite(amplitudes[k])) require_finite(("amplitudes[" + std::to_string(k) + "]").c_str(), amplitudes[k]);
    if (!std::isfinite(phases[k])) require_finite(("phases[" + std::to_string(k) + "]").c_str(), phases[k]);
    const double kw = 2.0 * M_PI * double(k + 1) * frequency;
    speed += std::fabs(amplitudes[k]) * kw * kw * kw;
  }
  if (!std::isfinite(duration())) fail_parameter("cycles / frequency", duration(), "must be finite");
  if (!(duration() > 0.0)) fail_parameter("cycles / frequency", duration(), "must not underflow to 0");
  require_finite("sum |amplitudes[k]| (2 pi k frequency)^3", speed);
}

Derivatives Harmonics::at(double t, int) const {
  // Term by term: each angle from t directly (no recurrence between the harmonics' sines, whose
  // rounding would grow with k), by the exact solver's inline e^{i x} (within an ulp of the
  // library's sin and cos, at a third of their cost).
  Derivatives d{offset, 0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < amplitudes.size(); ++k) {
    const double kw = 2.0 * M_PI * double(k + 1) * frequency, angle = kw * t + phases[k];
    const detail::exact::Cx e = detail::exact::expi(angle);
    const double s = e.im, c = e.re, A = amplitudes[k];
    d.x += A * s;
    d.v += A * kw * c;
    d.a -= A * kw * kw * s;
    d.j -= A * kw * kw * kw * c;
  }
  return d;
}

double Harmonics::time_scale() const { return 1.0 / (double(amplitudes.size()) * frequency); }

double Harmonics::guard_interval(int) const {
  // x_a' = sum A_k k w cos(...): its zeros, and so the guards', are spaced by the frequency of the
  // terms that carry the velocity, not by the fastest term's (a small harmonic adds ripples of
  // its own size only).
  double num = 0.0, den = 0.0;
  for (std::size_t k = 0; k < amplitudes.size(); ++k) {
    const double kk = double(k + 1), a = std::fabs(amplitudes[k]);
    num += a * kk * kk;
    den += a * kk;
  }
  const double f = den > 0.0 ? frequency * num / den : frequency;
  return 1.0 / (16.0 * f);
}

}  // namespace liftoff
