// The exact solver's inline kernels (src/exact/exact_math.hpp) against long-double references: e^x
// and cos x + i sin x within about an ulp over the arguments the closed forms use and beyond;
// expi2 (two angles at once) bit for bit against expi.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include "exact/exact_math.hpp"

namespace {

using liftoff::detail::exact::exp_;
using liftoff::detail::exact::expi;

// |a - ref| in units of the last place of ref (as a double).
double ulps(double a, long double ref) {
  const double r = double(ref);
  const double ulp = std::nextafter(std::fabs(r), INFINITY) - std::fabs(r);
  return double(std::fabs((long double)a - ref) / ulp);
}

}  // namespace

TEST_CASE("exp_ is within an ulp of e^x from -700 to 700, and hands the rest to the library", "[exact][math]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-700.0, 700.0), narrow(-2.0, 0.5);
  double worst = 0.0, worst_lib = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 ? wide(rng) : narrow(rng);  // the closed forms mostly take -sigma tau
    const long double ref = std::exp((long double)x);
    worst = std::max(worst, ulps(exp_(x), ref));
    worst_lib = std::max(worst_lib, ulps(std::exp(x), ref));
  }
  INFO("worst " << worst << " ulp (the library's " << worst_lib << ")");
  CHECK(worst <= 1.0);
  CHECK(exp_(0.0) == 1.0);
  CHECK(exp_(-0.0) == 1.0);
  for (const double x : {-1e-300, 1e-300, 5e-324}) CHECK(exp_(x) == 1.0);
  for (const double x : {-800.0, -708.5, 709.5, 1e308, double(INFINITY), -double(INFINITY)}) CHECK(exp_(x) == std::exp(x));
  CHECK(std::isnan(exp_(NAN)));
}

TEST_CASE("expi is within about an ulp of cos x + i sin x up to |x| = 1e5, and the library beyond", "[exact][math]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> wide(-1e5, 1e5), narrow(-10.0, 10.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i % 2 ? wide(rng) : narrow(rng);
    const auto e = expi(x);
    // Absolute error against the unit circle (sin and cos pass through 0).
    const long double c = std::cos((long double)x), s = std::sin((long double)x);
    worst = std::max({worst, double(std::fabs(e.re - c)), double(std::fabs(e.im - s))});
  }
  INFO("worst absolute error " << worst);
  CHECK(worst <= 2.3e-16);  // about an ulp of 1
  CHECK(expi(0.0).re == 1.0);
  CHECK(expi(0.0).im == 0.0);
  for (const double x : {2e5, -3e7, 1e300}) {
    CHECK(expi(x).re == std::cos(x));
    CHECK(expi(x).im == std::sin(x));
  }
  CHECK(std::isnan(expi(NAN).re));
}

TEST_CASE("expi2 gives each of its two angles expi's bits", "[exact][math]") {
  using liftoff::detail::exact::Cx;
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> wide(-1e5, 1e5), narrow(-10.0, 10.0);
  const auto same = [](Cx a, Cx b) {
    return std::memcmp(&a.re, &b.re, sizeof a.re) == 0 && std::memcmp(&a.im, &b.im, sizeof a.im) == 0;
  };
  long differing = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x0 = i % 2 ? wide(rng) : narrow(rng), x1 = i % 3 ? narrow(rng) : wide(rng);
    Cx e0, e1;
    liftoff::detail::exact::expi2(x0, x1, e0, e1);
    differing += !same(e0, expi(x0)) + !same(e1, expi(x1));
  }
  CHECK(differing == 0);
  // Either angle out of the kernels' range sends both to expi, the library for that one.
  for (const double big : {2e5, double(INFINITY), double(NAN)}) {
    Cx e0, e1;
    liftoff::detail::exact::expi2(0.5, big, e0, e1);
    CHECK(same(e0, expi(0.5)));
    CHECK(same(e1, expi(big)));
    liftoff::detail::exact::expi2(big, -0.25, e0, e1);
    CHECK(same(e0, expi(big)));
    CHECK(same(e1, expi(-0.25)));
  }
}
