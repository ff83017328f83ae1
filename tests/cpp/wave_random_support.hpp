#pragma once
// Random waveforms and robots for the exact-vs-CVODE tests of the harmonics and ppoly families,
// and the independent closed form of a flight they are checked against.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "liftoff/robot.hpp"
#include "liftoff/simulate.hpp"
#include "liftoff/waveform.hpp"

namespace liftoff::test {

inline double uniform(std::mt19937_64& rng) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }

/// A robot: the paper's half of the time, else drawn around it with damping in every regime of
/// the ground closed form (zeta = 0 included) and restitution 0 to 1.
inline RobotParams random_wave_robot(std::mt19937_64& rng) {
  RobotParams r;
  if (uniform(rng) < 0.5) return r;
  r.m_a = 0.5 + 1.5 * uniform(rng);
  r.m_p = 0.05 + 0.45 * uniform(rng);
  r.k = 2000.0 + 10000.0 * uniform(rng);
  const double zetas[] = {0.0, 0.002, 0.01, 0.05, 0.2, 0.49, 0.5, 0.8, 1.0, 1.3, 3.0};
  r.zeta = zetas[std::size_t(uniform(rng) * 11) % 11];
  r.g = 0.5 + 9.31 * uniform(rng);
  const double es[] = {0.0, 0.3, 0.8, 1.0};
  r.e = es[std::size_t(uniform(rng) * 4) % 4];
  return r;
}

/// Harmonics around the robot's f0: base f in [0.25, 2.5] f0, N in {0.5, 1, 1.5, 2, 3}, K = 1..6
/// mostly and up to 32 a fifth of the time, A_1 in [0.5, 6] mm, the others smaller (A_1 u / k^1.5,
/// either sign), any phases, sometimes an offset.
inline Harmonics random_harmonics(std::mt19937_64& rng, double f0) {
  Harmonics h;
  h.frequency = f0 * (0.25 + 2.25 * uniform(rng));
  const double cycles[] = {0.5, 1.0, 1.5, 2.0, 3.0};
  h.cycles = cycles[std::size_t(uniform(rng) * 5) % 5];
  const int K = uniform(rng) < 0.8 ? 1 + int(uniform(rng) * 6) : 1 + int(uniform(rng) * 32);
  const double A1 = 0.0005 + 0.0055 * uniform(rng);
  for (int k = 1; k <= K; ++k) {
    const double size = k == 1 ? A1 : A1 * uniform(rng) / (k * std::sqrt(double(k)));
    h.amplitudes.push_back(uniform(rng) < 0.5 ? size : -size);
    h.phases.push_back(2.0 * M_PI * uniform(rng));
  }
  if (uniform(rng) < 0.3) h.offset = 0.003 * (uniform(rng) - 0.5);
  return h;
}

/// The C2 cubic spline through (t_i, y_i): clamped to end slopes v0, vn, or natural.
inline PiecewisePolynomial cubic_spline(const std::vector<double>& t, const std::vector<double>& y, bool clamped,
                                        double v0, double vn) {
  const std::size_t n = t.size() - 1;
  std::vector<double> h(n), a(n + 1), b(n + 1), c(n + 1), d(n + 1), M(n + 1);
  for (std::size_t i = 0; i < n; ++i) h[i] = t[i + 1] - t[i];
  // The second derivatives M_i: the tridiagonal system, by Thomas' algorithm.
  for (std::size_t i = 1; i < n; ++i) {
    a[i] = h[i - 1];
    b[i] = 2.0 * (h[i - 1] + h[i]);
    c[i] = h[i];
    d[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
  }
  if (clamped) {
    b[0] = 2.0 * h[0];
    c[0] = h[0];
    d[0] = 6.0 * ((y[1] - y[0]) / h[0] - v0);
    a[n] = h[n - 1];
    b[n] = 2.0 * h[n - 1];
    d[n] = 6.0 * (vn - (y[n] - y[n - 1]) / h[n - 1]);
  } else {
    b[0] = b[n] = 1.0;
    c[0] = a[n] = d[0] = d[n] = 0.0;
  }
  for (std::size_t i = 1; i <= n; ++i) {
    const double m = a[i] / b[i - 1];
    b[i] -= m * c[i - 1];
    d[i] -= m * d[i - 1];
  }
  M[n] = d[n] / b[n];
  for (std::size_t i = n; i-- > 0;) M[i] = (d[i] - c[i] * M[i + 1]) / b[i];
  PiecewisePolynomial p;
  p.breakpoints = t;
  p.coefficients.assign(4, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    p.coefficients[0][i] = (M[i + 1] - M[i]) / (6.0 * h[i]);
    p.coefficients[1][i] = 0.5 * M[i];
    p.coefficients[2][i] = (y[i + 1] - y[i]) / h[i] - h[i] * (2.0 * M[i] + M[i + 1]) / 6.0;
    p.coefficients[3][i] = y[i];
  }
  return p;
}

/// The kinds of random ppoly.
enum class PolyKind { spline_of_samples, spline_of_sine, kinks, pieces };

/// A ppoly over T in [0.3, 3] / f0 with 1 to 24 pieces (even or uneven): a C2 cubic spline
/// (clamped, sometimes to non-zero end slopes, or natural) through random samples (at most 8 a
/// period of f0) or through a sine; a continuous piecewise linear or quadratic x_a (its x_a' jumps at every breakpoint); or
/// continuous pieces of degree 1 to 5 with random coefficients (x_a' and x_a'' jump). Amplitudes
/// A of 1 to 10 mm, accelerations of order A / T^2.
inline PiecewisePolynomial random_ppoly(std::mt19937_64& rng, double f0, PolyKind* kind_out = nullptr) {
  const PolyKind kind = PolyKind(int(uniform(rng) * 4) % 4);
  if (kind_out) *kind_out = kind;
  const double T = (0.3 + 2.7 * uniform(rng)) / f0, A = 0.001 + 0.009 * uniform(rng);
  // Random samples at least 1 / (8 f0) apart (x_a'' of order A (8 f0)^2 at most, as a sine's at a
  // few times f0); the other kinds 1 to 24 pieces.
  const double most = kind == PolyKind::spline_of_samples ? std::min(24.0, std::max(1.0, 8.0 * T * f0)) : 24.0;
  const int n = 1 + int(uniform(rng) * most);
  std::vector<double> t(std::size_t(n) + 1);
  const bool uneven = uniform(rng) < 0.5;
  for (int i = 0; i <= n; ++i) t[std::size_t(i)] = T * (i + (uneven && i > 0 && i < n ? 0.8 * (uniform(rng) - 0.5) : 0.0)) / n;
  if (kind == PolyKind::spline_of_samples || kind == PolyKind::spline_of_sine) {
    std::vector<double> y(t.size());
    const double f = f0 * (0.3 + 2.2 * uniform(rng)), phi = 2.0 * M_PI * uniform(rng);
    for (std::size_t i = 0; i < t.size(); ++i)
      y[i] = kind == PolyKind::spline_of_samples ? A * (2.0 * uniform(rng) - 1.0) : A * std::sin(2.0 * M_PI * f * t[i] + phi);
    const bool clamped = uniform(rng) < 0.7;
    const double v0 = uniform(rng) < 0.5 ? 0.0 : A * 2.0 * M_PI * f * (2.0 * uniform(rng) - 1.0);
    return cubic_spline(t, y, clamped, v0, uniform(rng) < 0.5 ? 0.0 : -v0);
  }
  PiecewisePolynomial p;
  p.breakpoints = t;
  const int deg = kind == PolyKind::kinks ? 1 + int(uniform(rng) * 2) : 1 + int(uniform(rng) * 5);
  p.coefficients.assign(std::size_t(deg) + 1, std::vector<double>(std::size_t(n), 0.0));
  double x = 0.5 * A * (2.0 * uniform(rng) - 1.0);
  for (int i = 0; i < n; ++i) {
    const double h = t[std::size_t(i) + 1] - t[std::size_t(i)];
    for (int j = 0; j < deg; ++j)  // the s^(deg - j) term moves x_a by about 4 A (h / T)^2 over the piece
      p.coefficients[std::size_t(j)][std::size_t(i)] = 4.0 * A * (2.0 * uniform(rng) - 1.0) * (h / T) * (h / T) / std::pow(h, deg - j);
    p.coefficients[std::size_t(deg)][std::size_t(i)] = x;  // continuous: the previous piece's end value
    double end = 0.0;
    for (int j = 0; j <= deg; ++j) end = end * h + p.coefficients[std::size_t(j)][std::size_t(i)];
    x = end;
  }
  return p;
}

/// x at t during a flight that lifted off at (t0, v0) with x(t0) = 0 and did not touch down before
/// t, independently of either solver's stepping: the centre of mass x + (m_a/m) x_a is ballistic
/// in the air (impulses leave it unchanged, also the stop's), and x_a is held after T.
inline double ballistic_x(const RobotParams& r, const Waveform& w, double t0, double v0, double t) {
  const double ma_m = r.m_a / r.mass(), T = w.duration();
  const double vcm0 = v0 + ma_m * (t0 < T ? w.velocity(t0) : 0.0), tau = t - t0;
  const double xcm = ma_m * w.position(std::min(t0, T)) + vcm0 * tau - 0.5 * r.g * tau * tau;
  return xcm - ma_m * w.position(std::min(t, T));
}

}  // namespace liftoff::test
