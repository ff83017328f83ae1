#pragma once
// Shared helpers for the core tests: the paper grid and frequency scans.

#include <cmath>
#include <vector>

#include "liftoff/simulate.hpp"

namespace liftoff::test {

/// Frequency i of the paper grid: 112 values in [2, 30] Hz.
inline double paper_frequency(int i) { return 2.0 + 28.0 * i / 111.0; }
/// Phase j of the paper grid: 60 values in [0, 2 pi).
inline double paper_phase(int j) { return 2.0 * M_PI * j / 60.0; }

/// An actuation at frequency f [Hz] and phase phi [rad] with the paper's A = 4 mm, N = 1.
inline Actuation drive(double f, double phi, double amplitude = 0.004, double cycles = 1.0) {
  Actuation a;
  a.frequency = f;
  a.phase = phi;
  a.amplitude = amplitude;
  a.cycles = cycles;
  return a;
}

/// CVODE at rtol 1e-11, atol 1e-14: the substrate tests' setting (tight, and quicker than
/// reference_options() on the stiff beds).
inline SolverOptions tight() {
  SolverOptions o;
  o.method = liftoff::Method::cvode;
  o.rtol = 1e-11;
  o.atol = 1e-14;
  return o;
}

/// Tight CVODE settings used as the reference where the exact solver is not the subject.
inline SolverOptions reference_options() {
  SolverOptions o;
  o.method = liftoff::Method::cvode;  // these tests were written for CVODE, the default before auto
  o.rtol = 1e-13;
  o.atol = 1e-16;
  return o;
}

/// The best jump over f/f0 in [lo, hi] at one phase, scanned with step `step` in f/f0.
struct Best {
  double ratio = 0.0;  ///< f/f0 of the highest jump
  JumpResult result;   ///< that jump
};

inline Best best_over_frequency(double phase, double lo, double hi, double step) {
  const RobotParams robot;
  const double f0 = robot.natural_frequency();
  Simulator sim;
  Best best;
  for (double r = lo; r <= hi + 1e-12; r += step) {
    JumpResult res = sim.run(robot, drive(r * f0, phase));
    if (res.h_max > best.result.h_max) best = Best{r, std::move(res)};
  }
  return best;
}

}  // namespace liftoff::test
