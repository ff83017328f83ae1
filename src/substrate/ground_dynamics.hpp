#pragma once
// One substrate's hybrid dynamics for the numerical path (MODEL.md, "Substrates"): its states
// beyond the robot's (x, v), the spring's force on the robot, and every switch as a root
// function. The event loop that drives any of them is SubstrateSolver (substrate_solver.cpp); a
// new substrate is one file implementing this, plus its entry in make_ground_dynamics.

#include <memory>

#include "model/model.hpp"

namespace liftoff::detail {

/// The state vector's layout, shared by every substrate: the robot's x and v first, then the
/// substrate's own states, then the work the robot's spring has done on the substrate.
enum Slot { kX = 0, kV = 1, kSub = 2 };

/// One substrate's dynamics; the solver owns one per kind, reused across cases.
class GroundDynamics {
 public:
  virtual ~GroundDynamics() = default;

  /// States: x, v, the substrate's own, and the work integral last (size() - 1).
  virtual int size() const = 0;
  /// Root functions of its own, switches inside the contact (the solver's come first).
  virtual int extra_roots() const { return 0; }
  /// True when the robot flies free off the substrate: ballistic, while the substrate's state
  /// moves on its own (in_air()). False where a body hangs on the robot's spring in the air (a
  /// granular bed's massive foot): then the air is integrated as the contact is, with rhs().
  virtual bool free_flight() const { return true; }
  /// True where Dormand-Prince beats Adams on the non-stiff phases at equal accuracy (measured
  /// per substrate, docs/arkode.md): NonstiffScheme::automatic's choice.
  virtual bool explicit_rk_faster() const { return false; }
  /// True when some phase is stiff (then the solver also keeps a BDF integrator).
  virtual bool stiff() const { return false; }
  /// True when the current phase needs CVODE's BDF with Newton iterations; else it runs on the
  /// non-stiff integrator, Dormand-Prince (`explicit_rk`) or Adams.
  virtual bool stiff_now(bool contact, bool explicit_rk) const { (void)contact, (void)explicit_rk; return false; }
  /// The largest step in the current phase [s]: a fraction of its fastest period, so that no
  /// contact or switch is stepped over.
  virtual double max_step(const Model& M, bool contact) const = 0;
  /// The fastest angular rate of the coupled motion on the ground [1/s]: the motor meter's
  /// quadrature and the step cap read it.
  virtual double ground_rate(const Model& M) const = 0;

  /// Takes the case's robot and substrate, and writes the rest state under gravity at 0- (the
  /// robot's x and v there are `rest`, relative to the spring's base at rest).
  virtual void start(const Model& M, State rest, double* y) = 0;
  /// The contact's gap: < 0 in contact, lift-off where it crosses 0 upward, touchdown downward.
  virtual double gap(const double* y) const = 0;
  /// The gap's rate at the physical state y (a local extreme of the gap is a zero of it).
  virtual double gap_rate(const Model& M, const double* y, bool contact) const = 0;
  /// The contact opens at the current state (nothing to change by default).
  virtual void lift_off(double* /*y*/) {}
  /// The contact closes: applies the touchdown rule to the velocities in y.
  virtual void touch_down(const Model& M, double* y) = 0;
  /// Chooses the contact's inner mode at the current state (after the start or a touchdown),
  /// with the actuator's x_a'' there (0 once stopped) for a state on a switch's boundary.
  virtual void enter_contact(const Model& M, const double* y, double xa2) { (void)M, (void)y, (void)xa2; }

  /// The derivatives of every state but the robot's v, in contact or not, and the spring-damper's
  /// force on the robot F_s [N] (0 in a free flight). `work` is whether the work
  /// integral accumulates (while the actuator runs).
  virtual double rhs(const Model& M, const double* y, bool contact, bool work, double* ydot) const = 0;
  /// The substrate's own states a time tau after a lift-off, from their values then (the robot
  /// is off it, so they move freely; by default they stay).
  virtual void in_air(const Model& M, double tau, const double* at_liftoff, double* now) const {
    (void)M, (void)tau;
    for (int i = kSub; i < size() - 1; ++i) now[i - kSub] = at_liftoff[i - kSub];
  }
  /// Its extra root functions (1 where one cannot fire).
  virtual void roots(const Model& M, const double* y, bool contact, double* g) const {
    (void)M, (void)y, (void)contact, (void)g;
  }
  /// Each extra root's direction for the current contact and inner mode (0: both ways).
  virtual void directions(bool contact, int* dir) const { (void)contact, (void)dir; }
  /// Extra root `i` fired (x_a'' there is xa2): chooses the inner mode and returns true (the
  /// integrator restarts), or only observes the state there and returns false.
  virtual bool on_root(const Model& M, int i, const double* y, bool contact, double xa2) {
    (void)M, (void)i, (void)y, (void)contact, (void)xa2;
    return false;
  }
  /// After the actuator stops, on the ground: a bound that falls below 0 once the robot can never
  /// lift off again (a Lyapunov function of the unforced motion, 0 at the lowest lift-off).
  virtual double lift_margin(const Model& M, const double* y) const = 0;

  /// True where place() reads the robot's acceleration (else the solver passes 0 and spares the
  /// right-hand side it would take: place() runs at every root and meter evaluation).
  virtual bool place_reads_accel() const { return false; }
  /// Moves the model's spring base (base_x, base_v, base_a) and substrate state (sub_x, sub_v) to
  /// the state y, whose robot acceleration is `a` [m/s^2] (in contact; ignored in the air).
  virtual void place(Model& M, const double* y, bool contact, double a) const = 0;
  /// The case's summary: the deepest point (z_max) and the platform's peak displacement, read
  /// along the way by observe(), and written into out at the end.
  virtual void observe(const double* y) = 0;
  /// Writes the summary fields of the case into out.
  virtual void write(JumpResult& out) const = 0;
};

/// The dynamics of a substrate (null for rigid ground, which the solvers handle themselves).
std::unique_ptr<GroundDynamics> make_ground_dynamics(const Substrate& substrate);
/// Which of the registered dynamics a substrate runs on (a granular bed's massless and massive
/// feet are two, with different states), an index below kDynamicsKinds; 0 for rigid ground.
int dynamics_index(const Substrate& substrate);
/// The number of registered dynamics, rigid ground's slot included.
inline constexpr int kDynamicsKinds = 4;

}  // namespace liftoff::detail
