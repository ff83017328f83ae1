#pragma once
// The hybrid event loop on closed-form segments (MODEL.md, "Events" and "When a case ends"):
// between events Eq. 1 is linear with sinusoidal or no forcing, so each segment is evaluated
// exactly and every event time is isolated by steps that provably contain no crossing.

#include "liftoff/simulate.hpp"
#include "model/model.hpp"

namespace liftoff::detail {

/// The closed-form solver: same events, same Recorder calls and so the same JumpResult as CvodeSolver.
class ExactSolver {
 public:
  /// Keeps the options (event limit, time limit, trajectory sampling); allocates nothing.
  explicit ExactSolver(const SolverOptions& options) : options_(options) {}

  /// Simulates one case of `model` into `out`. Never throws on a valid model.
  void run(const Model& model, JumpResult& out) const;

 private:
  SolverOptions options_;
};

}  // namespace liftoff::detail
