// A_min(f, phi, N): the bisection on A, against MODEL.md's claims for continuous and single-cycle driving.
#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "liftoff/error.hpp"
#include "liftoff/sweep.hpp"

using Catch::Contains;

namespace {

const std::vector<double> kPhases = {0.0, 0.5 * M_PI, M_PI, 1.5 * M_PI};

std::vector<double> linspace(double lo, double hi, int n) {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(lo + (hi - lo) * i / (n - 1));
  return v;
}

// Index of the smallest finite value (NaN means "no lift-off" and never wins).
std::size_t argmin(const double* v, std::size_t n) {
  std::size_t best = n;
  for (std::size_t i = 0; i < n; ++i)
    if (std::isfinite(v[i]) && (best == n || v[i] < v[best])) best = i;
  REQUIRE(best < n);
  return best;
}

liftoff::SweepOptions two_threads() {
  liftoff::SweepOptions options;
  options.threads = 2;
  return options;
}

}  // namespace

TEST_CASE("continuous driving: A_min is lowest at f0 and the same for every phase", "[min_amplitude]") {
  const liftoff::RobotParams robot;
  const double f0 = robot.natural_frequency();  // 11.17 Hz, between grid points on purpose
  const std::vector<double> f = linspace(10.0, 12.5, 11);
  const liftoff::MinAmplitudeResult r =
      liftoff::min_amplitude_grid(f, kPhases, {40.0}, robot, {}, {}, two_threads());
  REQUIRE_FALSE(r.cancelled);
  double lowest = std::numeric_limits<double>::infinity();
  double highest = 0.0;
  for (std::size_t p = 0; p < kPhases.size(); ++p) {
    const double* curve = r.amplitude_min.data() + p * f.size();
    const std::size_t i = argmin(curve, f.size());
    INFO("phase " << kPhases[p] << ": A_min " << curve[i] << " m at f = " << f[i] << " Hz");
    CHECK(std::abs(f[i] / f0 - 1.0) < 0.02);
    lowest = std::min(lowest, curve[i]);
    highest = std::max(highest, curve[i]);
  }
  CHECK(highest <= 1.10 * lowest);
  // On the encoder's grid: a multiple of 6.25 um.
  CHECK(std::fmod(lowest / 6.25e-6, 1.0) == Approx(0.0).margin(1e-9));
}

TEST_CASE("single-cycle driving: A_min is not lowest at f0 and depends on the phase", "[min_amplitude]") {
  const liftoff::RobotParams robot;
  const double f0 = robot.natural_frequency();
  const std::vector<double> f = linspace(0.5 * f0, 2.0 * f0, 31);  // 5% steps, f0 on the grid
  liftoff::MinAmplitudeOptions fine;
  fine.resolution = 1e-6;  // finer than the encoder, so neighbouring frequencies do not tie
  const liftoff::MinAmplitudeResult r = liftoff::min_amplitude_grid(f, kPhases, {1.0}, robot, fine, {}, two_threads());
  const std::size_t at_f0 = 10;
  REQUIRE(f[at_f0] == Approx(f0));
  std::vector<double> argmin_ratio;
  for (std::size_t p = 0; p < kPhases.size(); ++p) {
    const double* curve = r.amplitude_min.data() + p * f.size();
    const std::size_t i = argmin(curve, f.size());
    argmin_ratio.push_back(f[i] / f0);
    INFO("phase " << kPhases[p] << ": A_min " << curve[i] << " m at f / f0 = " << f[i] / f0);
    CHECK(curve[at_f0] > curve[i]);
    // At phi = pi the minimum sits one step (5%) below f0; the other phases are 10-20% away.
    if (p != 2) CHECK(std::abs(f[i] / f0 - 1.0) > 0.08);
  }
  // The curves differ between phases: where the minimum is, and how high they are.
  const auto [lo, hi] = std::minmax_element(argmin_ratio.begin(), argmin_ratio.end());
  CHECK(*hi - *lo > 0.2);
  double largest_spread = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    double low = std::numeric_limits<double>::infinity(), high = 0.0;
    for (std::size_t p = 0; p < kPhases.size(); ++p) {
      const double a = r.amplitude_min[p * f.size() + i];
      if (!std::isfinite(a)) continue;
      low = std::min(low, a);
      high = std::max(high, a);
    }
    if (high > 0.0) largest_spread = std::max(largest_spread, high / low);
  }
  CHECK(largest_spread > 1.5);
}

TEST_CASE("A_min is NaN where amplitude_max does not lift off, and matches the scalar overload", "[min_amplitude]") {
  const std::vector<double> f = {2.0, 11.0, 14.0};
  liftoff::MinAmplitudeOptions bisection;
  bisection.amplitude_max = 0.0005;  // lifts off only near resonance
  const std::vector<double> a = liftoff::min_amplitude(f, 0.5 * M_PI, 1.0, {}, bisection, {}, two_threads());
  REQUIRE(a.size() == 3);
  CHECK(std::isnan(a[0]));
  CHECK(a[1] > 0.0);
  CHECK(a[1] <= bisection.amplitude_max);
  // The answer lifts off, and one resolution less does not.
  liftoff::Actuation act;
  act.frequency = 11.0;
  act.phase = 0.5 * M_PI;
  act.amplitude = a[1];
  CHECK(liftoff::simulate({}, act).n_flights >= 1);
  act.amplitude = a[1] - bisection.resolution;
  CHECK(liftoff::simulate({}, act).n_flights == 0);
  // Thread count does not change it.
  liftoff::SweepOptions one;
  one.threads = 1;
  const std::vector<double> b = liftoff::min_amplitude(f, 0.5 * M_PI, 1.0, {}, bisection, {}, one);
  CHECK(std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0);
}

TEST_CASE("min_amplitude validates its input and can be cancelled", "[min_amplitude][validation]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(liftoff::min_amplitude({}, 0.0, 1.0), Contains("frequency") && Contains("empty"));
  CHECK_THROWS_WITH(liftoff::min_amplitude({5.0, nan}, 0.0, 1.0), Contains("frequency[1]"));
  CHECK_THROWS_WITH(liftoff::min_amplitude({5.0}, nan, 1.0), Contains("phase"));
  liftoff::MinAmplitudeOptions bad;
  bad.resolution = 0.0;
  CHECK_THROWS_WITH(liftoff::min_amplitude({5.0}, 0.0, 1.0, {}, bad), Contains("resolution"));
  bad = {};
  bad.amplitude_max = -1.0;
  CHECK_THROWS_WITH(liftoff::min_amplitude({5.0}, 0.0, 1.0, {}, bad), Contains("amplitude_max"));

  std::atomic<bool> cancel{true};
  liftoff::SweepOptions options;
  options.cancel = &cancel;
  const liftoff::MinAmplitudeResult r = liftoff::min_amplitude_grid({5.0, 6.0}, {0.0}, {1.0}, {}, {}, {}, options);
  CHECK(r.cancelled);
  CHECK(r.done == std::vector<std::uint8_t>{0, 0});
}
