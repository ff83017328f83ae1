#pragma once
// One case of the exact solver: its event loop (exact_solver.cpp) and its peak-power search
// (exact_power.cpp) share this state.

#include <cmath>
#include <vector>

#include "exact/exact_math.hpp"
#include "exact/exact_segments.hpp"
#include "liftoff/simulate.hpp"
#include "model/model.hpp"
#include "simulate/recorder.hpp"

namespace liftoff::detail::exact {

// How a segment ended.
enum class End { liftoff, touchdown, stop, energy, time_limit, event_limit, step_limit, nonfinite };

// The end of a segment: when, and the state there (before any jump).
struct Outcome {
  End end;
  double t;
  State s;
};

// P_def and its derivatives P[n] = P_def^(n), n < kPower, at one time of a running ground segment.
struct PowerEnd {
  double t, P[kPower];
};

// A node of the power search: P_def's jet at t, and a bound B >= |P_def^(kPower)| up to the next
// node of the same segment (seg indexes Case::segs_).
struct PowerNode {
  PowerEnd e;
  double B;
  int seg;
};

// A tracked function of the air (x, or v with its sign), its first three derivatives at a point,
// and whether the point is past its root.
struct AirTrack {
  double f, d1, d2, d3;
  bool past;
};

// One case: the event loop of CvodeSolver::run, on closed-form segments.
class Case {
 public:
  Case(const Model& M, const SolverOptions& o, JumpResult& out)
      : M_(M), o_(o), out_(out), rec_(M, o, out, 1e-17),  // the motor's quadrature to round-off
        C_(M), t_limit_(M.T + o.time_after_stop),
        // A quarter of the faster period: about the reach of the degree-5 Taylor models (and
        // Gronwall's bounds, where used, grow with the horizon). 0.2 and 0.35 were slower.
        h_cap_(0.25 * kTwoPi / fmax_(M.w, std::sqrt(M.k_m))) {}

  /// Runs the case from the start impulse to its end.
  void run();
  /// Completes peak_power_lab with the maxima of the lab-frame P_def on the running ground segments.
  void power_search();
  /// Closed-form evaluations so far (the exact method's counterpart of integrator steps).
  long evaluations() const { return evals_; }

 protected:
  // Protected, not private: the other waveform families' cases (exact_wave_case.hpp) reuse the
  // free ground segment after the stop, the polishing and the bookkeeping.
  Outcome ground_running(double t0, State s0);
  [[gnu::cold, gnu::noinline]] Outcome ground_nonfinite(const Point& p, double D_taylor, double B);
  Outcome air_running(double t0, State s0);
  Outcome ground_stopped(double t0, State s0);
  void air_power_maxima(const AirSegment& seg, double ta, double tb);
  PowerEnd power_at(const GroundSegment& seg, double t, double H, double& B);
  void refine(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B, int depth);
  void open_interval(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B, int depth);
  void polish_power_max(const GroundSegment& seg, const PowerEnd& a, const PowerEnd& b, double B);
  bool lift_off(double t, State s, Phase& phase);
  template <class G>
  bool air_root(const AirSegment& seg, Point lo, Point hi, G&& g, Point& out);
  template <class F>
  double polish_increasing(double lo, double hi, F&& f);
  template <class F>
  Point polish_flat(double lo, double hi, double fhi, double p, double guess, F&& f);
  // Closed-form evaluations are the unit of work, bounded by max_steps like CVODE's steps.
  bool over_steps() { return ++evals_ > o_.max_steps; }
  // False, with what_ naming it, where a value the stepping relies on is not finite: an overflow
  // (or NaN) leaves no bound to step by, so the case ends there instead of creeping on at the
  // step floor until max_steps.
  bool finite(double value, const char* what) {
    if (std::isfinite(value)) return true;
    nonfinite_ = what;
    return false;
  }

  const Model& M_;
  const SolverOptions& o_;
  JumpResult& out_;
  Recorder rec_;
  GroundConstants C_;
  double t_limit_, h_cap_;
  long evals_ = 0;
  bool search_stopped_ = false;  // the power search ran out of max_steps
  const char* nonfinite_ = "";   // what was not finite, for End::nonfinite
  // The running ground segments and the nodes their event stepping evaluated, for the power
  // search after the case (thread-local buffers, reused from case to case).
  std::vector<GroundSegment>& segs_ = tl_segments();
  std::vector<PowerNode>& nodes_ = tl_nodes();
  static std::vector<GroundSegment>& tl_segments() {
    thread_local std::vector<GroundSegment> v;
    v.clear();
    return v;
  }
  static std::vector<PowerNode>& tl_nodes() {
    thread_local std::vector<PowerNode> v;
    v.clear();
    return v;
  }
};

}  // namespace liftoff::detail::exact
