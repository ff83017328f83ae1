#pragma once
// The hybrid event loop on CVODE for a robot on a substrate (MODEL.md, "Substrates"): any
// GroundDynamics, with a state vector whose size is the substrate's.

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cvode/sundials.hpp"
#include "liftoff/simulate.hpp"
#include "model/model.hpp"
#include "substrate/ground_dynamics.hpp"
#include "substrate/stepper.hpp"

namespace liftoff::detail {

/// CVODE on the substrates: one integrator per substrate kind, allocated at its first case and
/// reused (its size is the kind's), so a warm solver allocates nothing per case.
class SubstrateSolver {
 public:
  /// Takes the options; integrators are made on first use.
  explicit SubstrateSolver(const SolverOptions& options);
  ~SubstrateSolver();
  SubstrateSolver(const SubstrateSolver&) = delete;
  SubstrateSolver& operator=(const SubstrateSolver&) = delete;

  /// Simulates one case of `model` (model.substrate set) into `out`. Integration failures
  /// become out.status.
  void run(const Model& model, JumpResult& out);

 private:
  // The solver's own root slots; a substrate's extra ones follow. A slot that does not apply to
  // the phase returns a constant.
  enum Root { kContact = 0, kVelocity = 1, kPower = 2, kEnergy = 3, kGapRate = 4, kOwnRoots = 5 };
  // ERKStep's tolerances against the options' (rtol, atol): at one tolerance Dormand-Prince is
  // several times more accurate than CVODE's Adams; at 10x it has about Adams' median error on
  // the paper grid (platform: 2.0e-10 against 3.7e-10; bed: 1.4e-8 against 1.7e-8; docs/arkode.md).
  static constexpr double kErkTolerance = 10.0;
  // One substrate kind's integrator and dynamics.
  struct Integrator {
    std::unique_ptr<GroundDynamics> dynamics;
    int n = 0, roots = 0;
    sundials::Vector y, dky, scratch;
    sundials::Matrix jac;
    sundials::LinearSolver ls;
    sundials::NonlinearSolver nls;
    sundials::CvodeMemory adams, bdf;  // bdf only for a substrate with stiff phases
    ErkMemory erk;                     // with NonstiffScheme::erk_dormand_prince: the non-stiff phases'
  };

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) noexcept;
  static int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self) noexcept;
  static void on_error(int code, const char* module, const char* function, char* msg, void* self) noexcept;

  Integrator& integrator_for(const Substrate& substrate);
  // x_a'' at t while the actuator runs, else 0; leaves the forcing angle at t.
  double actuator_accel(double t);
  // x'' and the other derivatives at (t, y) in the current phase; leaves the forcing angle at t.
  double derivatives(double t, const double* y, double* ydot);
  // x_a and x_a' at t (held once stopped); leaves the forcing angle at t.
  void actuator(double t, double& xa, double& ua);
  // The physical state at t from the integrated one: the same on the ground and in a flight that
  // is not free; in a free flight the robot's from its centre of mass, the substrate's from its
  // state at lift-off by in_air().
  const double* physical(double t, const double* y);
  // At a lift-off: the integrated state becomes the centre of mass's (the substrate's stays).
  void to_air_frame(double t, double* y);
  // Moves the model copy's spring base to the integrated state y at t (for the recorder and the
  // meter); returns the robot's physical state.
  State place(double t, const double* y);
  // The same from the physical state p at t (physical()'s result).
  State place_physical(double t, const double* p);
  State interpolate(double t);
  // A contact that opened and closed (or closed and opened) inside the last step, which its
  // gap-rate root at t flagged: the gap's crossing between the step's start and t, by bisection
  // on the step's interpolant.
  double locate_crossing(double t);
  void restart(double t);
  double piece_end() const { return model_->wave ? model_->wave->piece_start(stops_[stop_].piece) : model_->T; }
  void harvest_stats(SolverStats& stats);

  SolverOptions options_;
  sundials::Context ctx_;
  std::array<Integrator, kDynamicsKinds> integrators_;  // by dynamics_index (rigid's stays empty)
  Integrator* it_ = nullptr;               // the case's
  Stepper stepper_;                        // the memory the current phase runs on
  std::optional<Model> model_;             // a copy of the case's model, whose spring base moves along it
  Phase phase_;
  bool free_flight_ = true;  // the case's dynamics flies the robot free (GroundDynamics::free_flight)
  double t_limit_ = 0.0;
  double t_air_ = 0.0;                 // the last lift-off's time
  double segment_start_ = 0.0;         // the last restart's time
  std::array<double, 8> phys_{};       // physical()'s result in the air
  int piece_ = 0;
  std::vector<Waveform::Stop> stops_;
  std::size_t stop_ = 0;
  std::string error_;
  mutable ForcingAngle angle_;
  long root_calls_ = 0;            // root evaluations in the current call of the integrator (one search)
  bool root_search_cut_ = false;   // a root search ran past kMaxRootSearch and failed the step
};

}  // namespace liftoff::detail
