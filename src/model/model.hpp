#pragma once
// Eq. 1 of the paper as plain functions of (t, x, v): the physics both solvers share.

#include <algorithm>
#include <cmath>
#include <limits>

#include "exact/exact_math.hpp"
#include "liftoff/actuation.hpp"
#include "liftoff/result.hpp"
#include "liftoff/robot.hpp"
#include "liftoff/substrate.hpp"
#include "liftoff/waveform.hpp"

namespace liftoff::detail {

/// Where the robot is and whether the actuator runs: this selects the branch of Eq. 1.
struct Phase {
  bool ground = true;   ///< x < 0: the spring touches the ground
  bool running = true;  ///< 0 <= t < T: the actuator moves
};

struct ForcingAngle;

/// Derived constants of one case and the right-hand side of Eq. 1 with its derived quantities.
/// The sine (the paper's drive) is inline, from its forcing angle; any other waveform answers
/// through `wave` (the exact solver's other families evaluate their own closed forms, exact_wave_*).
struct Model {
  // Robot.
  double m, m_a, m_p, k, c, g, e;
  double ma_m, c_m, k_m;  // m_a/m, c/m, k/m
  // Actuation: the sine's parameters (all 0 for another waveform; T is then its duration).
  double A = 0.0, w = 0.0, phi = 0.0, T = 0.0, N = 0.0;
  // The forcing angle's sine and cosine at the start (phi) and at the stop (2 pi N + phi), which
  // every case needs several times.
  double sin_start = 0.0, cos_start = 0.0, sin_stop = 0.0, cos_stop = 0.0;
  // Any waveform but the sine (null for the sine, whose fields above then hold).
  const Waveform* wave = nullptr;
  // A general waveform's x_a'(0+) and x_a'(T-), which every case reads several times.
  double wave_v_start = 0.0, wave_v_stop = 0.0;
  // The substrate (null on rigid ground). The spring's lower end, its base, is at rest at 0 on
  // rigid ground; on a substrate it moves, and the substrate solver keeps base_* (and the
  // substrate's own state for the trajectory's rows, sub_*) at the time it hands the recorder
  // and the motor meter, on its own copy of the model. Every force of the spring reads them.
  const Substrate* substrate = nullptr;
  double base_x = 0.0, base_v = 0.0, base_a = 0.0;  // [m], [m/s], [m/s^2]
  double sub_x = 0.0, sub_v = 0.0;                   // y_s, y_s' (compliant) or z, z' (granular)
  double ground_rate = 0.0;  // the substrate's fastest angular rate on the ground [1/s] (0: rigid)
  // A body hangs on the spring in the air too (a granular bed's massive foot): the spring's force
  // then acts on the robot in every phase, against its base (the foot).
  bool spring_in_air = false;

  /// A case driven by a waveform: the sine's own fields, or `wave` for another family (which
  /// must outlive the model).
  Model(const RobotParams& robot, const Waveform& waveform) : Model(robot) {
    if (const Actuation* sine = waveform.sine()) {
      set_sine(*sine);
    } else {
      wave = &waveform;
      T = waveform.duration();
      wave_v_start = waveform.at(0.0, 0).v;
      wave_v_stop = waveform.at(T, waveform.pieces() - 1).v;
    }
  }
  /// A case driven by the sine.
  Model(const RobotParams& robot, const Actuation& act) : Model(robot) { set_sine(act); }

  /// x_a and its derivatives of a general waveform at t while running (right limits at a
  /// breakpoint), or held once stopped.
  Derivatives wave_at(double t, bool running) const {
    return running ? wave->at(t) : Derivatives{wave->at(T, wave->pieces() - 1).x, 0.0, 0.0, 0.0};
  }
  /// Actuator position x_a(t) relative to the rod [m] (held at its end value once stopped).
  double xa(double t, bool running) const {
    if (wave) return wave_at(t, running).x;
    return A * (running ? std::sin(w * t + phi) : sin_stop);
  }
  /// x_a'(t) [m/s] while running.
  double xa_dot(double t, bool running) const {
    if (wave) return wave_at(t, running).v;
    return running ? A * w * std::cos(w * t + phi) : 0.0;
  }
  /// x_a''(t) [m/s^2] while running.
  double xa_ddot(double t, bool running) const {
    if (wave) return wave_at(t, running).a;
    return running ? -A * w * w * std::sin(w * t + phi) : 0.0;
  }
  /// The sine's x_a and derivatives given the sine and cosine of its forcing angle.
  Derivatives sine_at(double sin_th, double cos_th) const {
    return Derivatives{A * sin_th, A * w * cos_th, -A * w * w * sin_th, -A * w * w * w * cos_th};
  }
  /// The sine's jumps of x_a' (at the start and the stop), above Waveform::n_impulses's
  /// round-off threshold, from the angles the model already has.
  int sine_impulses() const {
    const double v0 = std::fabs(A * w * cos_start), v1 = std::fabs(A * w * cos_stop);
    const double threshold = 1e-9 * std::fmax(v0, v1) + 1e-15;
    return (v0 > threshold) + (v1 > threshold);
  }
  /// x_a'(0+), the velocity the actuator jumps to at the start [m/s].
  double xa_dot_start() const { return wave ? wave_v_start : A * w * cos_start; }
  /// x_a'(T-), the velocity the actuator jumps from at the stop [m/s].
  double xa_dot_stop() const { return wave ? wave_v_stop : A * w * cos_stop; }

  /// True where the spring acts on the robot: on the ground, and in the air with a foot on it.
  bool spring_loaded(bool ground) const { return ground || spring_in_air; }
  /// Total external force on the robot: spring and damper on the ground, and gravity [N].
  double f_ext(double x, double v, bool ground) const {
    return (spring_loaded(ground) ? -(k * (x - base_x) + c * (v - base_v)) : 0.0) - m * g;
  }
  /// The rate of the spring-damper force on the ground over m, given x'' = a [m/s^3]: the jerk's
  /// part from the ground (x''' = -(m_a/m) x_a''' - this).
  double ground_jerk(double v, double a) const { return c_m * (a - base_a) + k_m * (v - base_v); }
  /// x'' from Eq. 1 [m/s^2].
  double accel(double t, double x, double v, Phase p) const {
    if (wave) return accel_of(x, v, p, wave_at(t, p.running).a);
    return accel(x, v, p, p.running ? std::sin(w * t + phi) : 0.0);
  }
  /// x'' given x_a'' (ignored once stopped).
  double accel_of(double x, double v, Phase p, double xa2) const {
    return -ma_m * (p.running ? xa2 : 0.0) + f_ext(x, v, p.ground) / m;
  }
  /// x'' with the actuator's state from a ForcingAngle at the time.
  inline double accel(double x, double v, Phase p, const ForcingAngle& f) const;
  /// x'' given the sine of the forcing angle w t + phi (ignored once stopped).
  double accel(double x, double v, Phase p, double sin_th) const {
    const double xa2 = p.running ? -A * w * w * sin_th : 0.0;
    return -ma_m * xa2 + f_ext(x, v, p.ground) / m;
  }
  /// Centre-of-mass velocity v_cm = v + (m_a/m) x_a' [m/s].
  double v_cm(double t, double v, bool running) const { return v + ma_m * xa_dot(t, running); }
  /// Power of the external forces, F_ext v_cm [W].
  double p_ext(double t, double x, double v, Phase p) const {
    return f_ext(x, v, p.ground) * v_cm(t, v, p.running);
  }
  /// Deformation power with lab-frame velocities, P_def = m_p x'' x' + m_a x_A'' x_A' [W], impulses left out.
  double p_def(double t, double x, double v, Phase p) const {
    if (wave) return p_def_of(x, v, p, wave_at(t, p.running));
    const double th = w * t + phi;
    return p.running ? p_def(x, v, p, std::sin(th), std::cos(th)) : p_def(x, v, p, 0.0, 0.0);
  }
  /// The lab-frame P_def given x_a's derivatives (ignored once stopped).
  double p_def_of(double x, double v, Phase p, const Derivatives& d) const {
    const double xa1 = p.running ? d.v : 0.0, xa2 = p.running ? d.a : 0.0;
    const double a = -ma_m * xa2 + f_ext(x, v, p.ground) / m;
    return m_p * a * v + m_a * (a + xa2) * (v + xa1);
  }
  /// The lab-frame P_def with the actuator's state from a ForcingAngle at the time.
  inline double p_def(double x, double v, Phase p, const ForcingAngle& f) const;
  /// P_def given the sine and cosine of the forcing angle w t + phi (ignored once stopped).
  double p_def(double x, double v, Phase p, double sin_th, double cos_th) const {
    double xa1 = 0.0, xa2 = 0.0;
    if (p.running) {
      xa1 = A * w * cos_th;
      xa2 = -A * w * w * sin_th;
    }
    const double a = -ma_m * xa2 + f_ext(x, v, p.ground) / m;
    return m_p * a * v + m_a * (a + xa2) * (v + xa1);
  }
  /// d P_def / dt [W/s], from x''' = d/dt of Eq. 1; its downward zeros are the maxima of P_def.
  double p_def_rate(double t, double x, double v, Phase p) const {
    if (wave) return p_def_rate_of(x, v, p, wave_at(t, p.running));
    return p.running ? p_def_rate(x, v, p, std::sin(w * t + phi), std::cos(w * t + phi)) : p_def_rate(x, v, p, 0.0, 0.0);
  }
  /// d P_def / dt given x_a's derivatives (ignored once stopped).
  double p_def_rate_of(double x, double v, Phase p, const Derivatives& d) const {
    const double xa1 = p.running ? d.v : 0.0, xa2 = p.running ? d.a : 0.0, xa3 = p.running ? d.j : 0.0;
    const double a = -ma_m * xa2 + f_ext(x, v, p.ground) / m;
    const double j = -ma_m * xa3 - (spring_loaded(p.ground) ? ground_jerk(v, a) : 0.0);
    const double vA = v + xa1, aA = a + xa2, jA = j + xa3;
    return m_p * (j * v + a * a) + m_a * (jA * vA + aA * aA);
  }
  /// d P_def / dt with the actuator's state from a ForcingAngle at the time.
  inline double p_def_rate(double x, double v, Phase p, const ForcingAngle& f) const;
  /// x_a from a ForcingAngle at the time [m].
  inline double xa(const ForcingAngle& f) const;
  /// x_a' from a ForcingAngle at the time [m/s].
  inline double xa_dot(const ForcingAngle& f) const;
  /// d P_def / dt given the sine and cosine of the forcing angle (ignored once stopped).
  double p_def_rate(double x, double v, Phase p, double sin_th, double cos_th) const {
    const double s = p.running ? sin_th : 0.0, co = p.running ? cos_th : 0.0;
    const double xa1 = A * w * co, xa2 = -A * w * w * s, xa3 = -A * w * w * w * co;
    const double a = -ma_m * xa2 + f_ext(x, v, p.ground) / m;
    const double j = -ma_m * xa3 - (spring_loaded(p.ground) ? ground_jerk(v, a) : 0.0);
    const double vA = v + xa1, aA = a + xa2, jA = j + xa3;
    return m_p * (j * v + a * a) + m_a * (jA * vA + aA * aA);
  }
  /// Deformation power in the centre-of-mass frame, P_def = mu x_a' x_a'', mu = m_a m_p / m [W]:
  /// with the velocities and accelerations of both masses taken relative to the centre of mass,
  /// x'' drops out, so it is the actuator's alone (0 once stopped).
  double p_def_com(double t, bool running) const {
    if (wave) {
      const Derivatives d = wave_at(t, running);
      return m_a * m_p / m * d.v * d.a;
    }
    return m_a * m_p / m * xa_dot(t, running) * xa_ddot(t, running);
  }
  /// The supremum of p_def_com over 0 < t < T (its one-sided limits at the ends included), or 0
  /// where it is nowhere positive, as for the lab frame's peak. For the sine P_def = -(mu A^2 w^3
  /// / 2) sin(2 theta), whose maxima lie at theta = 3 pi / 4 + j pi: any theta interval of a
  /// half-turn holds one, so one sine cycle peaks at exactly 4 pi^3 mu A^2 f^3 (the paper's form).
  double peak_p_def_com() const {
    if (wave) return peak_p_def_com_wave();
    const double top = 0.5 * m_a * m_p / m * A * A * w * w * w;
    const double span = w * T;  // the forcing angle's travel, 2 pi N
    double best = top;
    if (span < M_PI) {
      double th = 0.75 * M_PI + std::ceil((phi - 0.75 * M_PI) / M_PI) * M_PI;  // the first maximum at or after phi
      if (!(th > phi)) th += M_PI;
      if (!(th < phi + span)) {
        // No interior maximum: P_def is monotone over the interval, so its supremum is an end's.
        const double p0 = -2.0 * top * sin_start * cos_start, p1 = -2.0 * top * sin_stop * cos_stop;
        best = std::fmax(p0, p1);
      }
    }
    return std::fmax(best, 0.0);
  }
  /// peak_p_def_com for a general waveform: a branch and bound on the waveform's closed forms
  /// (exact_wave_power.hpp), to round-off.
  double peak_p_def_com_wave() const;
  /// Mechanical energy on the ground, E = m v^2/2 + k x^2/2 + m g x [J]; E <= 0 cannot reach x = 0.
  double energy(double x, double v) const { return 0.5 * m * v * v + 0.5 * k * x * x + m * g * x; }
  /// Contact state of a state at the start of a case: on the ground unless above 0 or rising at 0.
  static bool starts_on_ground(State s) { return s.x < 0.0 || (s.x == 0.0 && s.v <= 0.0); }

 private:
  explicit Model(const RobotParams& robot)
      : m(robot.mass()), m_a(robot.m_a), m_p(robot.m_p), k(robot.k), c(robot.damping()), g(robot.g), e(robot.e),
        ma_m(m_a / m), c_m(c / m), k_m(k / m), substrate(robot.substrate.rigid() ? nullptr : &robot.substrate),
        spring_in_air(robot.substrate.granular() && robot.substrate.granular()->m_f > 0.0) {}
  void set_sine(const Actuation& act) {
    A = act.amplitude;
    w = act.omega();
    phi = act.phase;
    T = act.duration();
    N = act.cycles;
    // By the exact solver's inline e^{i x} (within an ulp of the library's sin and cos, and two
    // library calls fewer per case), once for each angle.
    const exact::Cx start = exact::expi(phi), stop = exact::expi(2.0 * M_PI * N + phi);
    sin_start = start.im;
    cos_start = start.re;
    sin_stop = stop.im;
    cos_stop = stop.re;
  }
};

/// The forcing angle's sine and cosine at one time (NaN: none yet), so that the several uses at
/// one time (a solver's calls, an event's rows) share one evaluation; for a general waveform its
/// derivatives there, on piece `piece` (the caller keeps it current, and resets the time when it
/// changes: at a breakpoint the two pieces differ).
struct ForcingAngle {
  double t = std::numeric_limits<double>::quiet_NaN(), sin = 0.0, cos = 0.0;
  Derivatives d;
  int piece = 0, last = 0;  // the pieces the caller's time may fall in (a C2 spline's run of them)
  /// Takes the values at `time` from a caller that already has them.
  void set(double time, double sin_th, double cos_th) {
    t = time;
    sin = sin_th;
    cos = cos_th;
  }
  /// Makes the values those at `time`, evaluating them unless they already are.
  void at(const Model& M, double time) {
    if (time == t) return;
    if (M.wave) {
      t = time;
      const int p = last > piece ? std::clamp(M.wave->piece_at(time), piece, last) : piece;
      d = M.wave->at(time, p);
      return;
    }
    const double th = M.w * time + M.phi;
    set(time, std::sin(th), std::cos(th));
  }
  /// Forgets the cached time (a new piece, or a new case).
  void reset() { t = std::numeric_limits<double>::quiet_NaN(); }
};

inline double Model::accel(double x, double v, Phase p, const ForcingAngle& f) const {
  return wave ? accel_of(x, v, p, f.d.a) : accel(x, v, p, f.sin);
}
inline double Model::p_def(double x, double v, Phase p, const ForcingAngle& f) const {
  return wave ? p_def_of(x, v, p, f.d) : p_def(x, v, p, f.sin, f.cos);
}
inline double Model::p_def_rate(double x, double v, Phase p, const ForcingAngle& f) const {
  return wave ? p_def_rate_of(x, v, p, f.d) : p_def_rate(x, v, p, f.sin, f.cos);
}
inline double Model::xa(const ForcingAngle& f) const { return wave ? f.d.x : A * f.sin; }
inline double Model::xa_dot(const ForcingAngle& f) const { return wave ? f.d.v : A * w * f.cos; }

}  // namespace liftoff::detail
