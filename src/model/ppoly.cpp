#include "liftoff/ppoly.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "liftoff/error.hpp"
#include "model/check.hpp"

namespace liftoff {

namespace {
std::string indexed(const char* name, std::size_t i) { return std::string(name) + "[" + std::to_string(i) + "]"; }
std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}
}  // namespace

void PiecewisePolynomial::validate() const {
  using namespace detail;
  const std::size_t nb = breakpoints.size();
  if (nb < 2) fail_parameter("len(breakpoints)", double(nb), "must be at least 2 (one piece)");
  // The names are built only for a value that fails (a string per value would cost more than the
  // simulation of a 16-piece spline).
  for (std::size_t i = 0; i < nb; ++i)
    if (!std::isfinite(breakpoints[i])) require_finite(indexed("breakpoints", i).c_str(), breakpoints[i]);
  if (breakpoints[0] != 0.0) fail_parameter("breakpoints[0]", breakpoints[0], "must be 0 (the actuator starts at t = 0)");
  for (std::size_t i = 1; i < nb; ++i) {
    if (breakpoints[i] == breakpoints[i - 1])
      fail_parameter(indexed("breakpoints", i).c_str(), breakpoints[i], "equals the previous breakpoint: a zero-length piece");
    if (!(breakpoints[i] > breakpoints[i - 1]))
      fail_parameter(indexed("breakpoints", i).c_str(), breakpoints[i],
                     ("must be above breakpoints[" + std::to_string(i - 1) + "] = " + number(breakpoints[i - 1]) +
                      " (strictly increasing)").c_str());
  }
  const std::size_t rows = coefficients.size(), n = nb - 1;
  if (rows == 0) fail_parameter("len(coefficients)", 0.0, "must be 1 to 6 rows (degree 0 to 5)");
  if (rows > std::size_t(max_degree) + 1)
    fail_parameter("len(coefficients)", double(rows),
                   ("is degree " + std::to_string(rows - 1) + ": the degree must be at most 5").c_str());
  for (std::size_t j = 0; j < rows; ++j) {
    if (coefficients[j].size() != n)
      throw InvalidArgument("len(coefficients[" + std::to_string(j) + "]) = " + std::to_string(coefficients[j].size()) +
                            ": must equal the number of pieces, len(breakpoints) - 1 = " + std::to_string(n));
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(coefficients[j][i]))
        require_finite(("coefficients[" + std::to_string(j) + "][" + std::to_string(i) + "]").c_str(), coefficients[j][i]);
  }
  // x_a must be continuous (a jump of position needs infinite speed). The test allows the
  // round-off of a fitted spline: 1e-9 of the largest |x_a| at the breakpoints, plus 1e-15 m.
  double scale = 0.0;
  for (int i = 0; i < pieces(); ++i)
    scale = std::max({scale, std::fabs(at(breakpoints[i], i).x), std::fabs(at(breakpoints[i + 1], i).x)});
  for (int i = 1; i < pieces(); ++i) {
    const double left = at(breakpoints[i], i - 1).x, right = at(breakpoints[i], i).x, jump = right - left;
    if (!(std::fabs(jump) <= 1e-9 * scale + 1e-15))
      throw InvalidArgument("x_a jumps by " + number(jump) + " m at breakpoints[" + std::to_string(i) + "] = " +
                            number(breakpoints[i]) + " s (from " + number(left) + " to " + number(right) +
                            "): a waveform must be continuous");
  }
}

Derivatives PiecewisePolynomial::at(double t, int piece) const {
  // Horner's scheme carried to the third derivative: after the loop d1 = p', d2 = p'' / 2 and
  // d3 = p''' / 6 at tau.
  const double tau = t - breakpoints[std::size_t(piece)];
  double p = 0.0, d1 = 0.0, d2 = 0.0, d3 = 0.0;
  for (const auto& row : coefficients) {
    d3 = d3 * tau + d2;
    d2 = d2 * tau + d1;
    d1 = d1 * tau + p;
    p = p * tau + row[std::size_t(piece)];
  }
  return Derivatives{p, d1, 2.0 * d2, 6.0 * d3};
}

int PiecewisePolynomial::piece_at(double t) const {
  const auto it = std::upper_bound(breakpoints.begin(), breakpoints.end(), t);
  const int i = int(it - breakpoints.begin()) - 1;
  return std::clamp(i, 0, pieces() - 1);
}

double PiecewisePolynomial::guard_interval(int piece) const {
  // On one polynomial piece v is a polynomial of degree <= 4 plus the flight's linear term, so a
  // few checks a piece see its sign changes; a piece shorter than T / 16 is one step of a fine
  // spline, whose pieces each hold about one of the motion's features.
  const double length = breakpoints[std::size_t(piece) + 1] - breakpoints[std::size_t(piece)];
  return std::max(0.25 * length, duration() / 16.0);
}

double PiecewisePolynomial::time_scale() const {
  double shortest = breakpoints.back() - breakpoints.front();
  for (std::size_t i = 1; i < breakpoints.size(); ++i) shortest = std::min(shortest, breakpoints[i] - breakpoints[i - 1]);
  return shortest;
}

}  // namespace liftoff
