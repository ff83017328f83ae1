#pragma once
// Simulating one case: options, the one-shot simulate() and the reusable Simulator.

#include <memory>
#include <optional>

#include "liftoff/actuation.hpp"
#include "liftoff/result.hpp"
#include "liftoff/robot.hpp"
#include "liftoff/waveform.hpp"

namespace liftoff {

/// CVODE's linear multistep method and nonlinear solver.
enum class CvodeScheme : std::uint8_t {
  adams_fixed_point,  ///< Adams-Moulton with fixed-point iteration: fastest here (non-stiff, 2 states)
  bdf_newton_dense,   ///< BDF with Newton iteration and the dense direct solver
};

/// The integrator of a substrate's non-stiff phases (its stiff ones run on CVODE's BDF).
enum class NonstiffScheme : std::uint8_t {
  automatic,           ///< the faster at equal accuracy, per substrate (docs/arkode.md): ERK, but Adams under a foot with mass
  erk_dormand_prince,  ///< ARKODE's explicit Runge-Kutta, Dormand-Prince 5(4), at 10x the tolerances
  cvode_adams,         ///< CVODE's Adams-Moulton with fixed-point iteration
};

/// Integration settings for one case.
struct SolverOptions {
  Method method = Method::automatic;                     ///< which solver; auto: exact where it has closed forms, else CVODE
  CvodeScheme scheme = CvodeScheme::adams_fixed_point;   ///< CVODE on rigid ground: method and nonlinear solver
  NonstiffScheme nonstiff = NonstiffScheme::automatic;    ///< on a substrate: the non-stiff phases' integrator
  double rtol = 3e-10;                                   ///< CVODE relative tolerance [-]; see README "Accuracy"
  double atol = 1e-12;                                   ///< CVODE absolute tolerance [m, m/s]
  double time_after_stop = 5.0;                          ///< time limit after the actuator stops [s]
  long max_steps = 200000;                               ///< most integrator steps per case
  int max_events = 10000;                                ///< most hybrid events per case
  bool trajectory = false;                               ///< record the sampled trajectory (uniform samples up to T + time_after_stop, event rows always)
  double sample_interval = 1e-4;                         ///< trajectory sampling interval [s]
  std::optional<State> initial_state;                    ///< overrides the rest state x = -m g/k, v = 0 at t = 0-
  bool motor = true;                                     ///< compute the motor's peaks and work (peak_force ... efficiency; NaN when off)

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
};

/// Simulates one case from rest through the actuation to its end (MODEL.md, "When a case ends").
JumpResult simulate(const RobotParams& robot, const Actuation& actuation, const SolverOptions& options = {});
/// The same for any waveform (MODEL.md, "Waveforms").
JumpResult simulate(const RobotParams& robot, const Waveform& waveform, const SolverOptions& options = {});

/// A reusable simulator: it owns one SUNDIALS context and integrator, reused across cases
/// without reallocation. Not thread-safe: use one per thread.
class Simulator {
 public:
  /// Allocates the integrator for these options; throws InvalidArgument or SolverError.
  explicit Simulator(const SolverOptions& options = {});
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Simulates one case into `out`, reusing its buffers; validates the parameters first.
  void run(const RobotParams& robot, const Actuation& actuation, JumpResult& out);
  /// Simulates one case and returns its result.
  JumpResult run(const RobotParams& robot, const Actuation& actuation);
  /// Simulates one case driven by any waveform into `out`; validates the parameters first.
  void run(const RobotParams& robot, const Waveform& waveform, JumpResult& out);
  /// Simulates one case driven by any waveform and returns its result.
  JumpResult run(const RobotParams& robot, const Waveform& waveform);
  /// The options this simulator was built with.
  const SolverOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace liftoff
