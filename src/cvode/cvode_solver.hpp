#pragma once
// The hybrid event loop on SUNDIALS CVODE (MODEL.md, "Events" and "When a case ends").

#include <string>

#include "liftoff/simulate.hpp"
#include "model/model.hpp"
#include "cvode/sundials.hpp"

namespace liftoff::detail {

/// One CVODE integrator with its context, reused across cases without reallocation.
class CvodeSolver {
 public:
  /// Allocates and configures the integrator; throws SolverError on a failed setup call.
  explicit CvodeSolver(const SolverOptions& options);
  CvodeSolver(const CvodeSolver&) = delete;
  CvodeSolver& operator=(const CvodeSolver&) = delete;

  /// Simulates one case of `model` into `out`. Integration failures become out.status.
  void run(const Model& model, JumpResult& out);

 private:
  // Fixed root-function slots; a slot that does not apply to the current phase returns a
  // constant, so CVodeRootInit runs once and only the directions change per segment.
  enum Root { kContact = 0, kVelocity = 1, kPower = 2, kEnergy = 3, kRoots = 4 };

  static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* self) noexcept;
  static int roots(sunrealtype t, N_Vector y, sunrealtype* g, void* self) noexcept;
  static int jacobian(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* self, N_Vector,
                      N_Vector, N_Vector) noexcept;
  static void on_error(int code, const char* module, const char* function, char* msg, void* self) noexcept;

  void restart(double t, State s);
  State to_physical(double t, const sunrealtype* y) const;
  State current(double t) const;
  State interpolate(double t);
  double locate_crossing(double t_root, bool upward);
  // The end of the current run of the waveform's pieces, the next breakpoint where x_a' or x_a''
  // jumps (T for the sine) [s].
  double piece_end() const { return model_->wave ? model_->wave->piece_start(stops_[stop_].piece) : model_->T; }
  void harvest_stats(SolverStats& stats);

  SolverOptions options_;
  // Declaration order is destruction order reversed: the context outlives every handle.
  sundials::Context ctx_;
  sundials::Vector y_;
  sundials::Vector dky_;
  sundials::Matrix jac_;
  sundials::LinearSolver ls_;
  sundials::NonlinearSolver nls_;
  sundials::CvodeMemory mem_;
  // The case being integrated, read by the callbacks.
  const Model* model_ = nullptr;
  Phase phase_;
  bool cm_frame_ = false;  // the state vector holds (x_cm - x_cm0, v_cm): airborne while running
  double t_limit_ = 0.0;
  double segment_start_ = 0.0;
  int piece_ = 0;  // the first of the waveform's pieces the integration is in (0 for the sine)
  std::vector<Waveform::Stop> stops_;  // Waveform::stops() of the case's waveform
  std::size_t stop_ = 0;  // the next of them: the integration is in pieces piece_ .. stops_[stop_].piece - 1
  std::string error_;
  // CVODE calls rhs and roots at one time several times over (the fixed-point iterations, the
  // root check after a step), and one sine and cosine of the forcing angle serve them all.
  mutable ForcingAngle angle_;
  long root_calls_ = 0;           // root evaluations in the current CVode call (one root search)
  bool root_search_cut_ = false;  // a root search ran past kMaxRootSearch and failed the step
};

}  // namespace liftoff::detail
