#pragma once
// Any actuation the motor can follow: x_a(t) on [0, T], held at its end values outside, with an
// impulse on the robot at every jump of x_a' (MODEL.md, "Waveforms").

#include <variant>
#include <vector>

#include "liftoff/actuation.hpp"
#include "liftoff/derivatives.hpp"
#include "liftoff/harmonics.hpp"
#include "liftoff/ppoly.hpp"

namespace liftoff {

/// One waveform of any family. A family is a struct with `family` (its name), validate(),
/// duration(), at(t, piece) and time_scale(); a new family is its own header and source plus one
/// entry in Family below (and piece_at / breakpoints if it has pieces, as PiecewisePolynomial).
class Waveform {
 public:
  /// The registered families.
  using Family = std::variant<Actuation, Harmonics, PiecewisePolynomial>;

  /// The paper's sine, A = 4 mm, f = 10 Hz, phi = 0, N = 1 (so that a Waveform always holds one).
  Waveform();
  /// A waveform of one family (validated by validate(), not here).
  Waveform(Actuation sine);
  /// A harmonics waveform.
  Waveform(Harmonics harmonics);
  /// A piecewise-polynomial waveform.
  Waveform(PiecewisePolynomial ppoly);

  /// Throws InvalidArgument naming the first bad field and its value.
  void validate() const;
  /// The family's name: "sine", "harmonics" or "ppoly".
  const char* family() const;
  /// The time the actuator stops, T [s].
  double duration() const;
  /// x_a and its derivatives at t, on the piece starting at or before t (right limits at a
  /// breakpoint); outside [0, T] the position held at its end value and no motion.
  Derivatives at(double t) const;
  /// The same on a given piece (its polynomial also at its ends: the left limit at its end).
  Derivatives at(double t, int piece) const;
  /// Position x_a(t) [m] (held outside [0, T]).
  double position(double t) const { return at(t).x; }
  /// Velocity x_a'(t) [m/s]: right limit at breakpoints, 0 outside [0, T].
  double velocity(double t) const { return at(t).v; }
  /// Acceleration x_a''(t) [m/s^2] (impulses left out): right limit at breakpoints, 0 outside [0, T].
  double acceleration(double t) const { return at(t).a; }
  /// Jerk x_a'''(t) [m/s^3]: right limit at breakpoints, 0 outside [0, T].
  double jerk(double t) const { return at(t).j; }
  /// The number of pieces (1 for families without breakpoints).
  int pieces() const;
  /// The piece holding t in [0, T] (the last piece starting at or before t).
  int piece_at(double t) const;
  /// Start of piece i (0 for i = 0), and T for i = pieces() [s].
  double piece_start(int i) const;
  /// The jump of x_a' at the start of piece i > 0 (right minus left limit), snapped to 0 below
  /// round-off: |jump| <= 1e-9 of the largest |x_a'| at the breakpoints, plus 1e-15 m/s [m/s].
  double velocity_jump(int i) const;
  /// A breakpoint where a solver must stop and restart: the piece starting there, and the jump of
  /// x_a' there (0 if only x_a'' jumps).
  struct Stop {
    int piece;             ///< the piece that starts at the breakpoint (pieces() for T)
    double velocity_jump;  ///< velocity_jump(piece) [m/s]
  };
  /// The breakpoints where x_a' or x_a'' jumps above round-off (1e-9 of the largest |x_a''| at
  /// the breakpoints, plus 1e-12 m/s^2, for x_a''), then {pieces(), 0}: across the other
  /// breakpoints, a C2 spline's, the motion is smooth enough to step through.
  std::vector<Stop> stops() const;
  /// The number of jumps of x_a', at the start and the stop (x_a' there against rest) and at
  /// breakpoints, counted above the same round-off threshold as velocity_jump.
  int n_impulses() const;
  /// The times of those jumps, in order (0 for the start, T for the stop) [s].
  std::vector<double> impulse_times() const;
  /// The time after which the waveform repeats (1 / f for the sine and harmonics), or infinity [s].
  double period() const;
  /// The shortest time scale: a period of the fastest term, or the shortest piece [s].
  double time_scale() const;
  /// The longest time the flight's guards x and v may go unchecked on piece `piece` (a solver's
  /// step cap where it integrates the centre of mass exactly) [s].
  double guard_interval(int piece) const;
  /// The sine, or null for another family.
  const Actuation* sine() const { return std::get_if<Actuation>(&family_); }
  /// The family's own parameters.
  const Family& parameters() const { return family_; }

 private:
  // The round-off thresholds of jumps of x_a' and x_a'' (see velocity_jump and stops).
  struct RoundOff {
    double v, a;
  };
  // Each piece's values at its two ends (waveform.cpp), which the thresholds and jumps read.
  struct Ends;
  Ends ends() const;
  RoundOff round_off(const Ends& e) const;
  // The jumps of x_a' (v) and x_a'' (a) at the start of piece i > 0, each 0 below its threshold.
  Derivatives jumps(const Ends& e, int i, RoundOff threshold) const;
  Family family_;
};

}  // namespace liftoff
