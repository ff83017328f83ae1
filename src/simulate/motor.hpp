#pragma once
// The motor's force, power and work along one case (MODEL.md, "The motor"), for both solvers.
// A solver hands the meter each smooth stretch of the running phase with the state along it
// (closed forms, or CVODE's interpolant within its last step) and each impulse. Along a stretch
// P_m is integrated by Gauss-Legendre quadrature, with nodes enough for the stretch's fastest
// rate; the nodes also locate the maxima of |F_m| and P_m and the sign changes of P_m, each then
// polished on the state itself.

#include <cmath>
#include <type_traits>

#include "liftoff/derivatives.hpp"
#include "liftoff/result.hpp"
#include "model/model.hpp"

namespace liftoff::detail {

/// F_m, P_m and their time derivatives at one time of the running phase.
struct MotorPoint {
  double t;
  double F, dF;  ///< motor force on the actuator mass [N] and its rate [N/s]
  double P, dP;  ///< motor power F_m x_a' [W] and its rate [W/s]
  double u, du;  ///< x_a' [m/s], P_m's other factor, and x_a'' [m/s^2]
};

/// Accumulates the motor's peaks and work over one case.
class MotorMeter {
 public:
  /// For one case; `rel_tol` is the quadrature's target relative error per stretch, `budget`
  /// the most evaluations it may take (beyond them the works are NaN: never a hang).
  MotorMeter(const Model& M, double rel_tol, long budget);

  /// F_m and P_m at t on the ground or in the air while the actuator runs, given the rod's state
  /// and x_a's derivatives there (the state is not used in the air, where F_m = mu x_a'').
  MotorPoint at(double t, State s, bool ground, const Derivatives& d) const;
  /// x_a's derivatives at t on the pieces [first, last] (clamped: a stretch's end is its last
  /// piece's left limit).
  Derivatives actuator(double t, int first, int last) const;

  /// One smooth stretch [t0, t1] of the running phase, with no event inside, on the pieces
  /// [first, last]; state_at(t) gives the rod's State at any t in [t0, t1], or a pair of it and
  /// x_a's derivatives there when the caller has those at hand.
  template <class StateAt>
  void span(double t0, double t1, bool ground, int first, int last, StateAt&& state_at) {
    const auto point = [&](double t) {
      ++evaluations_;
      if constexpr (std::is_same_v<std::decay_t<decltype(state_at(t))>, State>) {
        return at(t, ground ? state_at(t) : State{}, ground, actuator(t, first, last));
      } else {
        const auto [s, d] = state_at(t);
        return at(t, s, ground, d);
      }
    };
    if (first != chain_piece_) chained_ = false;  // a breakpoint where x_a'' jumps: F_m does too
    chain_piece_ = first;
    integrate(t0, t1, ground, FunctionRef(point));
  }
  /// An event: the next stretch starts from a new state, not from the last one's end.
  void event() { chained_ = false; }
  /// A jump of x_a' from u_before to u_after (at the start, the stop or a breakpoint): the work
  /// mu (u+^2 - u-^2) / 2, leaving the centre of mass's velocity unchanged.
  void impulse(double u_before, double u_after);
  /// Writes peak_force, peak_motor_power, motor_work, positive_work and efficiency into `out`
  /// (its h_max set); the works are NaN unless `complete` (the actuator finished its stroke).
  void write(JumpResult& out, bool complete) const;
  /// Evaluations of F_m and P_m so far.
  long evaluations() const { return evaluations_; }

 private:
  // A non-owning callable t -> MotorPoint: the quadrature itself is compiled once, out of line.
  struct FunctionRef {
    template <class F>
    explicit FunctionRef(const F& f) : obj(&f), call([](const void* o, double t) { return (*static_cast<const F*>(o))(t); }) {}
    MotorPoint operator()(double t) const { return call(obj, t); }
    const void* obj;
    MotorPoint (*call)(const void*, double);
  };
  void integrate(double t0, double t1, bool ground, FunctionRef point);
  void candidate(const MotorPoint& p);
  void interval(const MotorPoint& a, const MotorPoint& b, FunctionRef point);
  void extremum(const MotorPoint& a, const MotorPoint& b, double MotorPoint::*value, double MotorPoint::*rate, FunctionRef point);
  static double factor_root(const MotorPoint& a, const MotorPoint& b, double MotorPoint::*value, double MotorPoint::*rate, FunctionRef point);
  double positive_part(const MotorPoint* pts, int n, double sum, double rate, FunctionRef point);
  double lobatto(double u, double v, double rate, FunctionRef point) const;

  const Model& M_;
  double mu_;
  double rate_ground_, rate_air_;  // the fastest angular rate of P_m on the ground and in the air [1/s]
  double tol_;
  double peak_force_ = 0.0, peak_power_ = -HUGE_VAL;
  double work_ = 0.0, positive_ = 0.0;
  bool any_ = false;
  long evaluations_ = 0, budget_;
  MotorPoint last_{};          // the last stretch's end
  bool last_ground_ = false, chained_ = false;
  int chain_piece_ = 0;
};

}  // namespace liftoff::detail
