// The exact solver's root-isolation kernel (src/exact/exact_steps.hpp) on functions whose roots are
// known: a step never passes the first root, and the final step lands just past it.

#include <catch2/catch.hpp>

#include <cmath>

#include "exact/exact_steps.hpp"

namespace {

using liftoff::detail::exact::kInvFactorial;
using liftoff::detail::exact::kStepFloor;
using liftoff::detail::exact::kTaylor;
using liftoff::detail::exact::Step;
using liftoff::detail::exact::taylor_step;

// f(s) = sin(theta - omega s): its Taylor coefficients at s and the bound R = omega^6 / 6! on
// |f^(6)| / 6!. Its first root ahead of s = 0 is theta / omega for 0 < theta < pi.
struct Sine {
  double theta, omega;
  void coefficients(double s, double c[kTaylor]) const {
    const long double x = (long double)theta - (long double)omega * s;
    double wk = 1.0;
    for (int k = 0; k < kTaylor; ++k) {
      // d^k/ds^k sin(x) = (-omega)^k sin(x + k pi / 2)
      const long double d = k % 4 == 0 ? std::sin(x) : k % 4 == 1 ? std::cos(x) : k % 4 == 2 ? -std::sin(x) : -std::cos(x);
      c[k] = double(wk * d) * kInvFactorial[k];
      wk *= -omega;
    }
  }
  double R() const { return std::pow(omega, kTaylor) * kInvFactorial[kTaylor]; }
  double root() const { return theta / omega; }
};

// March from s = 0 over [0, H] as the solver does: a floor under steps that are not final, and
// a crossing wherever f is found negative (c[0] < 0, as the solver tests the sign it evaluates).
// Returns where, or NaN if none came within max_steps. Checks that no step before it ends past
// root + tol, tol the root's own uncertainty (f's round-off over its slope).
template <class Coefficients>
double march(const Coefficients& coefficients, double R, double H, double root, double tol, int max_steps,
             int& steps) {
  double s = 0.0;
  for (steps = 1; steps <= max_steps && s < H; ++steps) {
    double c[kTaylor];
    coefficients(s, c);
    if (c[0] < 0.0) return s;
    REQUIRE(s <= root + tol);  // no step but the last ends past the root
    const Step st = taylor_step(s, c, R, H - s);
    s += st.newton ? st.h : std::fmax(st.h, kStepFloor);
  }
  return std::nan("");
}

}  // namespace

TEST_CASE("taylor_step crosses the first root of a sine to within 1e-15, and never before it", "[exact][steps]") {
  int worst_steps = 0;
  double worst_late = 0.0;
  for (double omega : {1.0, 70.0, 190.0}) {
    for (int i = 1; i < 60; ++i) {
      const Sine f{M_PI * i / 60.0, omega};
      int steps = 0;
      const double cross = march([&](double s, double c[kTaylor]) { f.coefficients(s, c); }, f.R(),
                                 4.0 * M_PI / omega, f.root(), 1e-16, 40, steps);
      INFO("omega " << omega << " theta " << f.theta);
      REQUIRE(std::isfinite(cross));
      // Just past the root, late by a few ulps at most.
      CHECK(cross > f.root());
      CHECK(cross - f.root() <= 1e-15 * std::fmax(1.0, f.root()));
      worst_steps = std::max(worst_steps, steps);
      worst_late = std::max(worst_late, cross - f.root());
    }
  }
  CHECK(worst_steps <= 8);
  CHECK(worst_late > 0.0);
}

TEST_CASE("taylor_step stops at the first of two close roots", "[exact][steps]") {
  // f = (s - a)(s - b), exact as a polynomial (R = 0): near-monotone before a, so a shortcut that
  // trusts the slope alone could step past a. The dip between, (a gap / 2)^2 deep, is kept above
  // the round-off of f itself (~1e-22 here), below which no method sees it; that round-off over
  // the slope b - a is how far the computed root of a may move.
  for (double gap : {1e-3, 1e-5, 1e-7}) {
    const double a = 1e-3, b = a * (1.0 + gap);
    const auto coefficients = [&](double s, double c[kTaylor]) {
      c[0] = (s - a) * (s - b);
      c[1] = 2.0 * s - (a + b);
      c[2] = 1.0;
      for (int k = 3; k < kTaylor; ++k) c[k] = 0.0;
    };
    int steps = 0;
    const double tol = 1e-21 / (b - a);
    const double cross = march(coefficients, 0.0, 1.0, a, tol, 60, steps);
    INFO("gap " << gap);
    REQUIRE(std::isfinite(cross));
    CHECK(cross > a - tol);
    CHECK(cross < b);
  }
}

TEST_CASE("taylor_step refuses a Newton shortcut that lands on a later root", "[exact][steps]") {
  // f = (r1 - s)(r2 - s)(r3 - s)(1 + K s), K chosen so that f's linear root c0 / -c1 falls within
  // 1e-9 of r3: Newton from there converges to r3 at once, past r1 and r2. Only a proof that f is
  // monotone up to there (it is not) may accept it.
  const double r[3] = {0.1, 0.2, 0.3};
  const double s0 = r[2] * (1.0 + 1e-9);
  const double K = 1.0 / r[0] + 1.0 / r[1] + 1.0 / r[2] - 1.0 / s0;
  const auto coefficients = [&](double s, double c[kTaylor]) {
    // The product expanded about s: factors (r_i - s - u) and (1 + K s + K u) in u.
    double p[kTaylor] = {1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    const auto times = [&](double a0, double a1) {  // p *= a0 + a1 u
      for (int k = kTaylor - 1; k >= 0; --k) p[k] = p[k] * a0 + (k > 0 ? p[k - 1] * a1 : 0.0);
    };
    for (double ri : r) times(ri - s, -1.0);
    times(1.0 + K * s, K);
    for (int k = 0; k < kTaylor; ++k) c[k] = p[k];
  };
  double c[kTaylor];
  coefficients(0.0, c);
  REQUIRE(c[0] / -c[1] == Approx(s0).epsilon(1e-12));
  int steps = 0;
  const double cross = march(coefficients, 0.0, 1.0, r[0], 1e-15, 60, steps);
  REQUIRE(std::isfinite(cross));
  CHECK(cross == Approx(r[0]).epsilon(1e-14));
}

TEST_CASE("taylor_step reports no crossing for a tangency that stays positive", "[exact][steps]") {
  // f = (s - a)^2 + eps touches down towards 0 and turns back without crossing.
  const double a = 0.01, eps = 1e-22;
  const auto coefficients = [&](double s, double c[kTaylor]) {
    c[0] = (s - a) * (s - a) + eps;
    c[1] = 2.0 * (s - a);
    c[2] = 1.0;
    for (int k = 3; k < kTaylor; ++k) c[k] = 0.0;
  };
  int steps = 0;
  const double cross = march(coefficients, 0.0, 0.02, 1.0, 0.0, 10000, steps);
  CHECK(std::isnan(cross));  // the march ends at H with no crossing
  CHECK(steps < 10000);
}

TEST_CASE("taylor_step at an exact root heading across crosses at once, and with nothing proven it stops",
          "[exact][steps]") {
  double c[kTaylor] = {0.0, -1.0, 0.5, 0.0, 0.0, 0.0};
  const Step across = taylor_step(0.25, c, 1.0, 1.0);
  CHECK(across.newton);
  CHECK(across.h == Approx(4.5e-16).epsilon(1e-12));
  c[1] = 1.0;  // a root behind, heading away: the deflated model proves a positive extent
  const Step away = taylor_step(0.25, c, 1.0, 1.0);
  CHECK_FALSE(away.newton);
  CHECK(away.h > 0.1);
  c[0] = -1e-3;  // already on the wrong side: nothing is proven
  const Step wrong = taylor_step(0.25, c, 1.0, 1.0);
  CHECK_FALSE(wrong.newton);
  CHECK(wrong.h == 0.0);
  c[0] = std::nan("");
  CHECK(taylor_step(0.25, c, 1.0, 1.0).h == 0.0);
}
