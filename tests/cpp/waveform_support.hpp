#pragma once
// Shared helpers for the waveform tests: the sine as other families, and a few fixed shapes.

#include <cmath>
#include <vector>

#include "liftoff/waveform.hpp"

namespace liftoff::test {

/// The sine as a one-term harmonics waveform.
inline Harmonics one_term(const Actuation& a) {
  Harmonics h;
  h.frequency = a.frequency;
  h.cycles = a.cycles;
  h.amplitudes = {a.amplitude};
  h.phases = {a.phase};
  return h;
}

// The cubic Hermite interpolant of a sine on n equal pieces, from its exact values and slopes at
// the knots: C1, so no impulse inside, and converging as n^-4.
inline PiecewisePolynomial hermite_of(const Actuation& a, int n) {
  PiecewisePolynomial p;
  const double T = a.duration();
  p.coefficients.assign(4, std::vector<double>(std::size_t(n)));
  for (int i = 0; i <= n; ++i) p.breakpoints.push_back(T * i / n);
  for (int i = 0; i < n; ++i) {
    const double t0 = p.breakpoints[std::size_t(i)], t1 = p.breakpoints[std::size_t(i) + 1], h = t1 - t0;
    const Derivatives d0 = a.at(t0), d1 = a.at(t1);
    p.coefficients[0][std::size_t(i)] = (2.0 * (d0.x - d1.x) + h * (d0.v + d1.v)) / (h * h * h);
    p.coefficients[1][std::size_t(i)] = (3.0 * (d1.x - d0.x) - h * (2.0 * d0.v + d1.v)) / (h * h);
    p.coefficients[2][std::size_t(i)] = d0.v;
    p.coefficients[3][std::size_t(i)] = d0.x;
  }
  return p;
}

// A triangle wave: x_a' jumps at every interior breakpoint, an impulse each time.
inline PiecewisePolynomial triangle(double amplitude, double period, int teeth) {
  PiecewisePolynomial p;
  p.coefficients.assign(2, {});
  for (int i = 0; i <= 2 * teeth; ++i) p.breakpoints.push_back(0.5 * period * i);
  for (int i = 0; i < 2 * teeth; ++i) {
    const bool up = i % 2 == 0;
    p.coefficients[0].push_back((up ? 2.0 : -2.0) * amplitude / (0.5 * period));
    p.coefficients[1].push_back(up ? -amplitude : amplitude);
  }
  return p;
}

}  // namespace liftoff::test
