#pragma once
// Turns a solver's events and samples into a JumpResult: flights, summary, trajectory rows.
// Both solvers drive it, so every result field has one definition (MODEL.md's results table).

#include "liftoff/result.hpp"
#include "liftoff/simulate.hpp"
#include "model/model.hpp"
#include "simulate/motor.hpp"

namespace liftoff::detail {

/// Accumulates one case into a JumpResult; the solver reports what happened, in time order.
class Recorder {
 public:
  /// Clears `out` (keeping its capacity) and prepares to record one case; `motor_tol` is the
  /// motor quadrature's relative error per stretch (MotorMeter), which may take up to 64
  /// evaluations per allowed step.
  Recorder(const Model& model, const SolverOptions& options, JumpResult& out, double motor_tol);

  /// True when trajectory rows are recorded.
  bool sampling() const { return sampling_; }
  /// Time of the next trajectory sample [s].
  double next_sample_time() const { return double(next_sample_) * dt_; }
  /// Records the sample row due at next_sample_time() and advances to the next (a general
  /// waveform's x_a on `piece`, or on the piece holding t if negative).
  void sample(double t, State s, Phase p, int piece = -1);
  /// Records the rows due up to and including t_end along a closed-form state(t). Uniform
  /// samples stop at the time limit T + time_after_stop, the span whose row count
  /// Simulator::run bounds: a last ballistic flight can outlast it by far (a 1e300 m jump).
  template <class StateAt>
  void sample_until(double t_end, Phase p, StateAt&& state_at) {
    if (!sampling_) return;
    const double last = t_end < sample_end_ ? t_end : sample_end_;
    for (double ts = next_sample_time(); ts <= last; ts = next_sample_time()) sample(ts, state_at(ts), p);
  }

  /// One smooth stretch [t0, t1] of the running phase with no event inside, on the waveform's
  /// pieces [first, last], with the rod's State at any t there from state_at(t): its share of the
  /// motor's peaks and work (nothing when SolverOptions::motor is off).
  template <class StateAt>
  void motor_span(double t0, double t1, bool ground, int first, int last, StateAt&& state_at) {
    if (motor_on_) motor_.span(t0, t1, ground, first, last, state_at);
  }

  /// Gives the forcing angle's sine and cosine at t, for the events at t, when the solver already
  /// has them (the exact solver's closed forms do): the recorder then needs no sin or cos of its
  /// own there. Kept per time, so that it can never stand in for another time.
  void forcing_angle(double t, double sin_th, double cos_th) { angle_.set(t, sin_th, cos_th); }
  /// The same for a general waveform: x_a's derivatives at t (on the piece holding t, or at the
  /// end of the piece an event ends).
  void actuator(double t, const Derivatives& d) {
    angle_.t = t;
    angle_.d = d;
  }

  /// Number of hybrid events so far (lift-offs, touchdowns, apexes, stops).
  int events() const { return int(out_.events.size()); }

  /// t = 0: the actuator starts; `before` is the state at 0-, `after` the state at 0+.
  void start(State before, State after, Phase p);
  /// A lift-off at t: opens a flight.
  void liftoff(double t, State s);
  /// A local maximum of x in the air at t (an apex candidate of the current flight).
  void apex(double t, State s, Phase p);
  /// A touchdown at t: closes the flight; `after` has v <- e v.
  void touchdown(double t, State before, State after, bool running);
  /// t = T: the actuator stops; `before` in the running phase, `after` with the stop jump.
  void actuator_stop(State before, State after, bool ground);
  /// A jump of x_a' at the start of a general waveform's piece `piece` (t a breakpoint): v jumps
  /// from `before` to `after`.
  void impulse(double t, State before, State after, Phase p, int piece);
  /// A local maximum of P_def while the actuator runs.
  void power_max(double t, State s, Phase p);
  /// Airborne with the actuator stopped: the flight is ballistic, so its apex and touchdown are
  /// closed forms. Records them and ends the case (MODEL.md rule 1).
  void finish_ballistic(double t, State s);
  /// Adds the event that ends a case (energy_exhausted or time_limit) at t.
  void closing_event(EventKind kind, double t, State s, Phase p);
  /// Ends the case at t_end with `status` and fills the summary fields.
  void finish(Status status, double t_end, std::string message = {});

 private:
  // Inlined at each call (all in recorder.cpp), where the phases are known: a call and its
  // spills cost about as much as the work.
  [[gnu::always_inline]] inline void add_event(EventKind kind, double t, State before, Phase pb, State after, Phase pa);
  [[gnu::always_inline]] inline void power_candidate(double t, State s, Phase p);
  // The two trajectory rows of an event (out of line: they are only written when sampling); a
  // general waveform's x_a on the given pieces (negative: the piece holding t).
  void event_rows(double t, State before, Phase pb, State after, Phase pa, int piece_before = -1,
                  int piece_after = -1);
  void open_flight(double t, State s);
  void summarise();

  // F_m = m_a (x'' + x_a'' + g) given x_a's derivatives (none once stopped), for the rows.
  double motor_force(State s, Phase p, const Derivatives& d) const;

  const Model& model_;
  JumpResult& out_;
  MotorMeter motor_;
  bool motor_on_;
  bool sampling_;
  double dt_;
  double sample_end_;     // T + time_after_stop: no uniform samples after it
  long next_sample_ = 1;  // t = 0 is covered by the start event's rows
  bool stopped_ = false;  // the actuator-stop event has been recorded
  double work_ = 0.0;     // running sum for JumpResult::work
  ForcingAngle angle_;  // shared by the rows of the events at its time
};

}  // namespace liftoff::detail
