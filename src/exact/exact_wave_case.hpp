#pragma once
// The exact method for the waveform families beyond the sine (MODEL.md, "Waveforms"): the event
// loop of Case (exact_solver.cpp) on closed-form segments driven by a general x_a(t). What a family
// contributes -- its forced response on the ground, its increments in the air, x_a's derivatives
// at a point and bounds on them over an interval -- sits behind a Form (below); the events, the
// safe steps and the peak-power search here are the same for every family. A new family is a
// Form in its own file plus one registration in exact_wave.cpp.
//
// Between events Eq. 1 is linear. On the ground x = x_eq + u, u'' + 2 sigma u' + w0^2 u = f(t),
// f = -(m_a/m) x_a'': u is the free oscillation that matches the start state plus the family's
// forced response (a sum of steady-state terms for harmonics, a polynomial particular solution on
// each piece of a ppoly). In the air the centre of mass is ballistic, so x = x_cm(t) - (m_a/m)
// x_a(t): x0 + v0 tau - g tau^2 / 2 - (m_a/m) (x_a(t) - x_a(t0) - x_a'(t0) tau), the family giving
// the bracket without cancellation at small tau.
//
// A Form (one per case, built from the Model and the GroundConstants) provides:
//   struct Seg;                                 the family's data of one segment (start angles,
//                                               the piece's coefficients)
//   int pieces(); double piece_end(int i);      the stretches where x_a is one smooth function
//                                               (x_a' or x_a'' may jump between them)
//   double ground_cap(int i), air_cap(int i);   the longest step on piece i, ground and air
//   void ground_start(Seg&, int piece, double t0, double& uf0, double& vf0)
//                                               the forced response u_f, u_f' at t0
//   double drive_rate()                         an angular rate r whose e^{i r tau} ground_forced reads
//                                               (0 if none), formed with the free oscillation's angle
//   template <int N> void ground_forced(const Seg&, double t, double tau, Cx el, Cx ew, double& uf, double& vf,
//                                       double* xa)
//                                               u_f, u_f' at t = t0 + tau (el = e^{lambda tau} in the
//                                               light and under-damped regimes, ew = e^{i r tau}), and
//                                               x_a^(k)(t), k < N
//   bool forced_bounds(const Seg&, double t0, double t1, double* F, double* FA)
//                                               bounds on |u_f^(k)| and |(u_f + x_a)^(k)| over
//                                               [t0, t1], k < kJet; false where there are none
//                                               (a term near resonance: Gronwall's bounds then)
//   void air_start(Seg&, int piece, double t0)
//   template <int N> void air_increments(const Seg&, double t, double tau, double& dx, double& dv, double* xa)
//                                               dx = x_a(t) - x_a(t0) - x_a'(t0) tau, dv = x_a'(t) -
//                                               x_a'(t0), and x_a^(k)(t), k < N (N even, <= kJet)
//   void xa_start(const Seg&, double* xa)       x_a^(k)(t0), k < kJet
//   template <int N> void xa_at(const Seg&, double t, double tau, double* xa)
//                                               x_a^(k)(t), k < N, after either start (peak_power,
//                                               the motor in the air)
//   double piece_start(int i), period()         for peak_power (exact_wave_power.hpp): P_def repeats
//                                               with the period (infinite for none)
//   void xa_bounds(const Seg&, double t0, double t1, double* B)
//                                               bounds on |x_a^(k)| over [t0, t1], k < kXaBound
//
// Safety (docs/exact.md). On the ground the tracked function is -x, with the bound on |x^(6)|
// over the step from the modal form (|transient^(k)| <= amp w0^k, since |lambda| = w0 and the
// transient never grows, plus the family's bound on the forced response) or from Gronwall's
// inequality with the family's bound on the forcing's derivatives: taylor_step then proves -x > 0
// up to the end of each step, or crosses the root. In the air the tracked function is v (with the
// sign of its current direction), its sixth derivative being -(m_a/m) x_a^(7), bounded by the
// family: between two consecutive roots of v x is monotone, so a touchdown is the one root of x
// on the bracket whose end is the first evaluated point with x < 0, and every apex is a root of v
// where it turns negative. No step ends beyond a piece, within which the bounds hold.

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "exact/exact_case.hpp"
#include "exact/exact_power_search.hpp"
#include "exact/exact_steps.hpp"

namespace liftoff::detail::exact {

// Orders of x_a the generic code bounds: |x_a^(k)| for k < kXaBound. Gronwall's bound on x^(k)
// reads the forcing's k-th derivative -(m_a/m) x_a^(k+2) for k < kNorms.
constexpr int kXaBound = kNorms + 2;

// The state at one time of a general waveform's segment.
struct WavePoint {
  double t, x, v;
  State state() const { return State{x, v}; }
};

// One segment: the family's data and the start state; on the ground the free oscillation's
// initial values a0 = u0 - u_f(t0), b0 = v0 - u_f'(t0).
template <class Form>
struct WaveSeg {
  typename Form::Seg f;
  double t0, x0, v0, a0 = 0.0, b0 = 0.0;
  int piece;
  bool ground;
  bool modal = false;  // ground: the modal bounds hold over all of it
};

template <class Form>
class WaveCase : public Case {
 public:
  WaveCase(const Model& M, const SolverOptions& o, JumpResult& out)
      : Case(M, o, out), F_(M, C_), wsegs_(tl_wave_segments()), jumps_(tl_jumps()) {
    // The velocity jump at the start of each piece (0 where there is none), from the waveform's
    // stops: the impulses CVODE applies, above the same round-off threshold.
    jumps_.assign(std::size_t(F_.pieces()) + 1, 0.0);
    if (F_.pieces() > 1)
      for (const Waveform::Stop& s : M.wave->stops()) jumps_[std::size_t(s.piece)] = s.velocity_jump;
  }

  /// Runs the case from the start impulse to its end.
  void run();
  /// Completes peak_power_lab with the maxima of the lab-frame P_def between the running segments' nodes.
  void power_search();

 private:
  using Seg = WaveSeg<Form>;

  Outcome ground_running(double t0, State s0);
  Outcome air_running(double t0, State s0);
  [[gnu::cold, gnu::noinline]] Outcome nonfinite_at(double t, State s, const char* what) {
    nonfinite_ = what;
    return Outcome{End::nonfinite, t, s};
  }

  // A new segment on the current piece, from (t0, s0): its index in wsegs_.
  int begin(bool ground, double t0, State s0) {
    Seg& s = wsegs_.emplace_back();
    s.t0 = t0;
    s.x0 = s0.x;
    s.v0 = s0.v;
    s.piece = piece_;
    s.ground = ground;
    if (ground) {
      double uf0, vf0;
      F_.ground_start(s.f, piece_, t0, uf0, vf0);
      s.a0 = s0.x - C_.x_eq - uf0;
      s.b0 = s0.v - vf0;
    } else {
      F_.air_start(s.f, piece_, t0);
    }
    return int(wsegs_.size()) - 1;
  }

  // The closed form at t, with x_a^(k)(t), k < N.
  template <int N = kJet>
  WavePoint at(const Seg& s, double t, double xa[]) const {
    LIFTOFF_COUNT_EVAL();
    const GroundConstants& C = C_;
    const double tau = t - s.t0;
    if (s.ground) {
      // e^{lambda tau} for the free oscillation and e^{i r tau} for the forcing (r = F_.drive_rate(),
      // 0 for a polynomial), two angles in one expi2.
      Cx el{0.0, 0.0}, ed, ew{1.0, 0.0};
      const double r = F_.drive_rate();
      if (C.regime == Regime::light || C.regime == Regime::under) {
        if (r != 0.0) expi2(C.wd * tau, r * tau, ed, ew);
        else ed = expi(C.wd * tau);
        el = exp_(-C.sigma * tau) * ed;
      } else if (r != 0.0) {
        ew = expi(r * tau);
      }
      double EC = 0.0, ES = 0.0, uf, vf;  // (homogeneous sets both in every regime)
      C.homogeneous(tau, el, EC, ES);
      F_.template ground_forced<N>(s.f, t, tau, el, ew, uf, vf, xa);
      const double x = C.x_eq + (EC * s.a0 + ES * (s.b0 + C.sigma * s.a0)) + uf;
      const double v = (EC * s.b0 - ES * (C.sigma * s.b0 + C.w0sq * s.a0)) + vf;
      return WavePoint{t, x, v};
    }
    double dx, dv;
    F_.template air_increments<N>(s.f, t, tau, dx, dv, xa);
    const Model& M = M_;
    return WavePoint{t, s.x0 + s.v0 * tau - 0.5 * M.g * tau * tau - M.ma_m * dx, s.v0 - M.g * tau - M.ma_m * dv};
  }

  // x's derivatives at a point from Eq. 1 differentiated (d[0] = x - x_eq on the ground, x in the
  // air), and x_a's.
  void jet(const Seg& s, const WavePoint& p, const double xa[kJet], Jet& j) const {
    const double ma_m = M_.ma_m;
    if (s.ground) {
      j.d[0] = p.x - C_.x_eq;
      j.d[1] = p.v;
      for (int k = 0; k + 2 < kJet; ++k) j.d[k + 2] = -ma_m * xa[k + 2] - 2.0 * C_.sigma * j.d[k + 1] - C_.w0sq * j.d[k];
    } else {
      j.d[0] = p.x;
      j.d[1] = p.v;
      j.d[2] = -M_.g - ma_m * xa[2];
      for (int k = 3; k < kJet; ++k) j.d[k] = -ma_m * xa[k];
    }
    for (int k = 0; k < kJet; ++k) j.xa[k] = xa[k];
  }

  // The modal bounds of a ground segment over [t0, t1] (light or under-damped): |x^(k)| <= amp w0^k +
  // F[k] and |x_A^(k)| <= amp w0^k + FA[k], amp the free oscillation's amplitude, which never grows.
  bool modal_bounds(const Seg& s, double t1, double D[kJet], double DA[kJet]) const {
    const GroundConstants& C = C_;
    if (C.regime != Regime::light && C.regime != Regime::under) return false;
    double F[kJet], FA[kJet];
    if (!F_.forced_bounds(s.f, s.t0, t1, F, FA)) return false;
    const double T1s = (s.b0 + C.sigma * s.a0) / C.wd, amp = std::sqrt(s.a0 * s.a0 + T1s * T1s);
    for (int k = 0; k < kJet; ++k) {
      D[k] = amp * C.w0k[k] + F[k];
      DA[k] = amp * C.w0k[k] + FA[k];
      if (!(D[k] < kInf)) D[k] = kInf;  // NaN proves nothing
      if (!(DA[k] < kInf)) DA[k] = kInf;
    }
    return true;
  }

  // Gronwall's bounds over [t, t + H] (any damping, resonance included): Y_k = (w0 x^(k), x^(k+1))
  // obeys Y_k' = S Y_k + (0, f^(k)) with S dissipative, so |Y_k| <= |Y_k(t)| + sup |f^(k)| H, and
  // |f^(k)| <= (m_a/m) XB[k + 2]; x_A = x + x_a adds XB[k].
  void norms(const Jet& j, double Y[kNorms]) const {
    for (int k = 0; k < kNorms; ++k) Y[k] = std::sqrt(C_.w0sq * j.d[k] * j.d[k] + j.d[k + 1] * j.d[k + 1]);
  }
  void gronwall(const double Y[kNorms], const double XB[kXaBound], double H, double D[kJet], double DA[kJet]) const {
    double N[kNorms];
    for (int k = 0; k < kNorms; ++k) N[k] = Y[k] + M_.ma_m * XB[k + 2] * H;
    D[0] = N[0] * C_.inv_w0;
    for (int k = 1; k < kNorms; ++k) D[k] = fmin_(N[k - 1], N[k] * C_.inv_w0);
    D[kNorms] = N[kNorms - 1];
    for (int k = 0; k < kJet; ++k) {
      if (!(D[k] < kInf)) D[k] = kInf;
      DA[k] = D[k] + XB[k];
    }
  }

  // A bound on |P_def^(kPower)| in the air, where P_def = -m g v_cm + mu x_a' x_a'' and v_cm is
  // linear: mu times Leibniz's bound on (x_a' x_a'')^(5) from XB.
  double air_power_bound(const double XB[kXaBound]) const {
    const Model& M = M_;
    return M.m_a * M.m_p / M.m * (XB[1] * XB[7] + 6.0 * XB[2] * XB[6] + 15.0 * XB[3] * XB[5] + 10.0 * XB[4] * XB[4]);
  }

  void add_node(double t, const Jet& j, int si) {
    PowerNode& n = nodes_.emplace_back();
    n.e.t = t;
    n.seg = si;
    n.B = 0.0;
    j.power(M_, n.e.P);
  }

  // Samples the trajectory rows due strictly before t_end along a segment.
  void sample_rows(double t_end, Phase p, const Seg& s) {
    if (!rec_.sampling()) return;
    double xa[2];
    for (double ts = rec_.next_sample_time(); ts < t_end; ts = rec_.next_sample_time())
      rec_.sample(ts, at<2>(s, ts, xa).state(), p, s.piece);
  }

  // The motor over a sub-segment [seg.t0, t1] (smooth, with no event inside, on one piece), along
  // its closed form with x_a's derivatives from the same evaluation (Recorder::motor_span).
  // In the air F_m = mu x_a'' is the actuator's alone: x_a's derivatives without the rod's state.
  void motor(const Seg& s, double t1) {
    rec_.motor_span(s.t0, t1, s.ground, s.piece, s.piece, [&](double ts) {
      double xa[4];
      State q{};
      if (s.ground) q = at<4>(s, ts, xa).state();
      else F_.template xa_at<4>(s.f, ts, ts - s.t0, xa);
      return std::pair{q, Derivatives{xa[0], xa[1], xa[2], xa[3]}};
    });
  }

  // Gives the recorder x_a's derivatives at an event on the current piece (at its end, the left
  // limit: the event ends the piece's stretch), so that it evaluates the waveform no more.
  void actuator(double t, const double xa[kJet]) { rec_.actuator(t, Derivatives{xa[0], xa[1], xa[2], xa[3]}); }

  // The end of a piece before T: the next piece, after the impulse of a jump of x_a' there.
  State next_piece(double t, State s, Phase p) {
    ++piece_;
    const double jump = jumps_[std::size_t(piece_)];
    if (jump == 0.0) return s;
    const State after{s.x, s.v - M_.ma_m * jump};
    rec_.impulse(t, s, after, p, piece_);
    return after;
  }

  bool air_touchdown(const Seg& s, WavePoint lo, WavePoint hi, double xa_hi[kJet], WavePoint& out);
  PowerEnd power_at(const Seg& s, double t, double H, double& B);

  static std::vector<Seg>& tl_wave_segments() {
    thread_local std::vector<Seg> v;
    v.clear();
    return v;
  }
  static std::vector<double>& tl_jumps() {
    thread_local std::vector<double> v;
    v.clear();
    return v;
  }

  Form F_;
  std::vector<Seg>& wsegs_;
  std::vector<double>& jumps_;
  int piece_ = 0;  // the piece the running segments are on
};

// The direction of x at a point: rising where v > 0, or v = 0 and x'' > 0.
inline bool rising_at(double v, double a) { return v > 0.0 || (v == 0.0 && a > 0.0); }

template <class Form>
Outcome WaveCase<Form>::ground_running(double t0, State s0) {
  // One sub-segment per piece: the forced response changes at a breakpoint, and the bounds hold
  // within a piece. Only the lift-off is tracked; every node is kept for the power search.
  const Phase phase{true, true};
  double xa[kJet];
  Jet j;
  while (true) {
    const int si = begin(true, t0, s0);
    Seg& seg = wsegs_[std::size_t(si)];
    const double t_end = F_.piece_end(piece_);
    WavePoint p{t0, s0.x, s0.v};
    F_.xa_start(seg.f, xa);
    jet(seg, p, xa, j);
    add_node(p.t, j, si);
    // The modal bounds hold over the rest of the piece: one set serves every step, and the bound
    // on P_def^(kPower) is one number. Elsewhere each step takes Gronwall's for its horizon.
    double Dm[kJet], DAm[kJet];
    const bool modal = modal_bounds(seg, t_end, Dm, DAm);
    seg.modal = modal;
    const double B_modal = modal ? power_bound(M_, Dm, DAm) : kInf;
    if (modal && !(Dm[kTaylor] < kInf)) return nonfinite_at(p.t, p.state(), "bound on x's Taylor remainder");
    if (modal && !(B_modal < kInf)) return nonfinite_at(p.t, p.state(), "bound on P_def's derivative");
    // Where even the modal bound on |x - x_eq| keeps x below 0 (by more than the evaluations'
    // round-off), the sub-segment cannot lift off: its steps only lay the power search's nodes.
    const bool grounded = modal && C_.x_eq + Dm[0] < 1e-12 * C_.x_eq;
    const double cap = F_.ground_cap(piece_);
    while (true) {
      const double rest = t_end - p.t, H = fmin_(cap, rest);
      double XB[kXaBound], Y[kNorms], D[kJet], DA[kJet];
      if (!modal) {
        // Bounds over the horizon with a margin for the rounding of the step's end.
        F_.xa_bounds(seg.f, p.t, p.t + H * (1.0 + 1e-9), XB);
        norms(j, Y);
        gronwall(Y, XB, H, D, DA);
        if (!(D[kTaylor] < kInf)) return nonfinite_at(p.t, p.state(), "bound on x's Taylor remainder");
      }
      double h = H;
      if (!grounded) {
        // Lift-off: the safe side is x < 0, the tracked function -x, |x^(kTaylor)| <= D[kTaylor].
        double c[kTaylor] = {-p.x};
        for (int k = 1; k < kTaylor; ++k) c[k] = -j.d[k] * kInvFactorial[k];
        const Step sx = taylor_step(p.t, c, (modal ? Dm[kTaylor] : D[kTaylor]) * kInvFactorial[kTaylor], H);
        h = sx.h;
        if (h < kStepFloor && !sx.newton) h = kStepFloor;  // a tangency cannot stall the stepping
        h = fmin_(h, rest);
      }
      const double t_new = h >= rest ? t_end : p.t + h;
      double B = B_modal;
      if (!modal) {
        gronwall(Y, XB, (t_new - p.t) * (1.0 + 1e-9), D, DA);
        B = power_bound(M_, D, DA);
        if (!(B < kInf)) return nonfinite_at(p.t, p.state(), "bound on P_def's derivative");
      }
      nodes_.back().B = B;
      if (over_steps()) return Outcome{End::step_limit, p.t, p.state()};
      const WavePoint q = at(seg, t_new, xa);
      if (!finite(q.x, "x") || !finite(q.v, "v")) return Outcome{End::nonfinite, q.t, q.state()};
      sample_rows(t_new, phase, seg);
      jet(seg, q, xa, j);
      add_node(q.t, j, si);
      if (q.x > 0.0) {
        motor(seg, q.t);
        actuator(q.t, xa);  // for the lift-off's rows and limits
        return Outcome{End::liftoff, q.t, State{0.0, q.v}};
      }
      if (t_new == t_end) {
        motor(seg, t_end);
        if (piece_ + 1 >= F_.pieces()) {
          actuator(M_.T, xa);
          return Outcome{End::stop, M_.T, q.state()};
        }
        s0 = next_piece(t_end, q.state(), phase);
        t0 = t_end;
        if (rec_.events() > o_.max_events) return Outcome{End::event_limit, t0, s0};
        break;
      }
      p = q;
    }
  }
}

template <class Form>
bool WaveCase<Form>::air_touchdown(const Seg& s, WavePoint lo, WavePoint hi, double xa_hi[kJet], WavePoint& out) {
  // The root of x on [lo, hi], x(lo) >= 0 > x(hi), where x is monotone (or, past a minimum of x,
  // below x(hi) < 0: one root all the same). Newton's method kept inside the bracket, from the
  // secant point; once the error a Newton step leaves, |x'' / (2 v)| step^2 taken 4 x, is below
  // round-off the next point goes just past the root, and that is the last. The touchdown is the
  // first evaluated point with x < 0 (hi). False: max_steps ran out (out = lo).
  const Model& M = M_;
  double xa[kJet];
  double t = lo.t + (hi.t - lo.t) * (lo.x / (lo.x - hi.x));
  bool last = false;
  for (int i = 0; i < 100; ++i) {
    if (hi.t - lo.t <= 4e-16 * fmax_(1.0, hi.t)) break;
    if (!(t > lo.t && t < hi.t)) t = 0.5 * (lo.t + hi.t);
    if (over_steps()) {
      out = lo;
      return false;
    }
    const WavePoint q = at(s, t, xa);
    if (q.x < 0.0) {
      hi = q;
      for (int k = 0; k < kJet; ++k) xa_hi[k] = xa[k];
      if (last) break;
    } else {
      lo = q;
    }
    const double a = -M.g - M.ma_m * xa[2];
    const double step = -q.x / q.v, as = std::fabs(step);
    const double left = 2.0 * std::fabs(a / q.v) * as * as;
    const double tol = 2e-16 * fmax_(1.0, q.t);
    if (q.x < 0.0 && as + left <= 2.0 * tol) break;  // already within round-off past the root
    last = left <= tol || q.x == 0.0;
    t = q.t + step + (last ? left + tol : 0.0);
    if (last && !(t < hi.t)) break;
  }
  out = hi;
  return true;
}

template <class Form>
Outcome WaveCase<Form>::air_running(double t0, State s0) {
  // One sub-segment per piece. The tracked function is v with the sign of x's direction (rising:
  // v > 0 is the safe side), its Taylor model from the jet and |v^(6)| = (m_a/m) |x_a^(7)| <= (m_a/m)
  // XB[7] over the step. Each root of v that turns it negative is an apex; while falling, x is
  // monotone between the nodes, so x < 0 at a node brackets the touchdown.
  const Phase phase{false, true};
  double xa[kJet];
  Jet j;
  while (true) {
    const int si = begin(false, t0, s0);
    const Seg& seg = wsegs_[std::size_t(si)];
    const double t_end = F_.piece_end(piece_);
    WavePoint p{t0, s0.x, s0.v};
    F_.xa_start(seg.f, xa);
    jet(seg, p, xa, j);
    add_node(p.t, j, si);
    bool rising = rising_at(p.v, j.d[2]);
    const double cap = F_.air_cap(piece_);
    while (true) {
      const double rest = t_end - p.t, H = fmin_(cap, rest);
      double XB[kXaBound];
      F_.xa_bounds(seg.f, p.t, p.t + H * (1.0 + 1e-9), XB);
      const double sg = rising ? 1.0 : -1.0;
      double c[kTaylor];
      for (int k = 0; k < kTaylor; ++k) c[k] = sg * j.d[k + 1] * kInvFactorial[k];
      const double R = M_.ma_m * XB[kTaylor + 1] * kInvFactorial[kTaylor];
      if (!(R < kInf)) return nonfinite_at(p.t, p.state(), "bound on v's Taylor remainder");
      const Step sv = taylor_step(p.t, c, R, H);
      double h = sv.h;
      if (h < kStepFloor && !sv.newton) h = kStepFloor;
      h = fmin_(h, rest);
      const double t_new = h >= rest ? t_end : p.t + h;
      const double B = air_power_bound(XB);
      if (!(B < kInf)) return nonfinite_at(p.t, p.state(), "bound on P_def's derivative");
      nodes_.back().B = B;
      if (over_steps()) return Outcome{End::step_limit, p.t, p.state()};
      const WavePoint q = at(seg, t_new, xa);
      if (!finite(q.x, "x") || !finite(q.v, "v")) return Outcome{End::nonfinite, q.t, q.state()};
      if (q.x < 0.0) {
        // v kept its sign on [p, q) (or turned from negative to positive within round-off of q),
        // so x has one root in (p, q].
        WavePoint r;
        if (!air_touchdown(seg, p, q, xa, r)) return Outcome{End::step_limit, r.t, r.state()};
        sample_rows(r.t, phase, seg);
        jet(seg, r, xa, j);
        add_node(r.t, j, si);
        motor(seg, r.t);
        actuator(r.t, xa);
        return Outcome{End::touchdown, r.t, State{0.0, r.v}};
      }
      sample_rows(t_new, phase, seg);
      jet(seg, q, xa, j);
      add_node(q.t, j, si);
      const bool up = rising_at(q.v, j.d[2]);
      if (rising && !up) {
        actuator(q.t, xa);
        rec_.apex(q.t, q.state(), phase);
        if (rec_.events() > o_.max_events) return Outcome{End::event_limit, q.t, q.state()};
      }
      rising = up;
      if (t_new == t_end) {
        motor(seg, t_end);
        if (piece_ + 1 >= F_.pieces()) {
          actuator(M_.T, xa);
          return Outcome{End::stop, M_.T, q.state()};
        }
        s0 = next_piece(t_end, q.state(), phase);
        t0 = t_end;
        if (rec_.events() > o_.max_events) return Outcome{End::event_limit, t0, s0};
        break;
      }
      p = q;
    }
  }
}

template <class Form>
void WaveCase<Form>::run() {
  // Case::run's loop, on this family's running segments (and Case's free ground segment after T).
  const Model& M = M_;
  const State rest = o_.initial_state.value_or(State{-M.m * M.g / M.k, 0.0});
  State s{rest.x, rest.v - M.ma_m * M.xa_dot_start()};  // the start impulse
  Phase phase{Model::starts_on_ground(s), true};
  rec_.start(rest, s, phase);
  piece_ = 0;
  double t = 0.0;
  const auto event_limit = [&](double te) {
    rec_.finish(Status::event_limit, te, "more than max_events = " + std::to_string(o_.max_events) + " events");
  };
  const auto nonfinite = [&](double te) {
    char when[40];
    std::snprintf(when, sizeof when, " at t = %.17g s", te);
    rec_.finish(Status::solver_failure, te, std::string("non-finite value: ") + nonfinite_ + when);
  };
  while (true) {
    if (rec_.events() > o_.max_events) return event_limit(t);
    if (!finite(s.x, "x") || !finite(s.v, "v")) return nonfinite(t);
    const Outcome o = !phase.running ? ground_stopped(t, s) : phase.ground ? ground_running(t, s) : air_running(t, s);
    t = o.t;
    s = o.s;
    switch (o.end) {
      case End::event_limit:
        return event_limit(o.t);
      case End::step_limit:
        rec_.finish(Status::step_limit, o.t, "more than max_steps = " + std::to_string(o_.max_steps) + " steps");
        return;
      case End::nonfinite:
        return nonfinite(o.t);
      case End::liftoff:
        if (lift_off(o.t, o.s, phase)) return;
        break;
      case End::touchdown: {
        const State after{o.s.x, M.e * o.s.v};
        rec_.touchdown(o.t, o.s, after, phase.running);
        phase.ground = true;
        s = after;
        // With e = 0 the robot lands at rest on an unloaded spring: if the actuator pulls it up
        // there, it leaves at once, as in the CVODE path.
        if (after.v >= 0.0 && M.accel(o.t, after.x, after.v, phase) > 0.0 && lift_off(o.t, after, phase)) return;
        break;
      }
      case End::stop: {
        const State after{o.s.x, o.s.v + M.ma_m * M.xa_dot_stop()};
        rec_.actuator_stop(o.s, after, phase.ground);
        phase.running = false;
        s = after;
        if (!phase.ground) {
          rec_.finish_ballistic(M.T, after);
          return;
        }
        const double E = M.energy(after.x, after.v);
        if (!finite(E, "energy")) return nonfinite(M.T);
        if (E <= 0.0) {
          rec_.closing_event(EventKind::energy_exhausted, M.T, after, phase);
          rec_.finish(Status::ok, M.T);
          return;
        }
        break;
      }
      case End::energy:
        rec_.closing_event(EventKind::energy_exhausted, o.t, o.s, phase);
        rec_.finish(Status::ok, o.t);
        return;
      case End::time_limit:
        rec_.closing_event(EventKind::time_limit, o.t, o.s, phase);
        rec_.finish(Status::time_limit, o.t, "still on the ground at the time limit");
        return;
    }
  }
}

// The power search: exact_power.cpp's branch and bound (PowerSearch), on this family's segments,
// ground and air.

template <class Form>
PowerEnd WaveCase<Form>::power_at(const Seg& s, double t, double H, double& B) {
  double xa[kJet];
  const WavePoint q = at(s, t, xa);
  Jet j;
  jet(s, q, xa, j);
  PowerEnd e{t, {}};
  j.power(M_, e.P);
  // The modal and the air bounds hold over the whole interval, which refine passes down (B = min
  // of the two); Gronwall's for the shorter horizon are the tighter.
  B = kInf;
  if (s.ground && !s.modal) {
    double XB[kXaBound], Y[kNorms], D[kJet], DA[kJet];
    F_.xa_bounds(s.f, t, t + H * (1.0 + 1e-9), XB);
    norms(j, Y);
    gronwall(Y, XB, H * (1.0 + 1e-9), D, DA);
    B = power_bound(M_, D, DA);
  }
  return e;
}

template <class Form>
void WaveCase<Form>::power_search() {
  // As Case::power_search, over the nodes of the running segments, ground and air: every node
  // counts, an interval between two nodes of one segment is dropped once its bound is below the
  // best value, else split; the interval beside the largest node, on the side P_def rises to, first.
  const std::size_t n = nodes_.size();
  if (n == 0 || nonfinite_[0] != '\0') return;
  double& best = out_.peak_power_lab;
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (nodes_[i].e.P[0] > best) best = nodes_[i].e.P[0];
    if (nodes_[i].e.P[0] > nodes_[k].e.P[0]) k = i;
  }
  // The closed form's P_def jets, each evaluation counted against max_steps.
  const Seg* seg = nullptr;
  const auto eval = [&](double t, double H, PowerEnd& e, double& B) {
    if (over_steps()) return false;
    e = power_at(*seg, t, H, B);
    return true;
  };
  PowerSearch<decltype(eval)> search{eval, best};
  const auto interval = [&](std::size_t i) {
    if (i + 1 >= n || nodes_[i].seg != nodes_[i + 1].seg) return;
    seg = &wsegs_[std::size_t(nodes_[i].seg)];
    search.refine(nodes_[i].e, nodes_[i + 1].e, nodes_[i].B, 0);
  };
  const std::size_t first = nodes_[k].e.P[1] >= 0.0 || k == 0 ? k : k - 1;
  interval(first);
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (i != first) interval(i);
  if (search.stopped && out_.status == Status::ok) {
    out_.status = Status::step_limit;
    out_.message = "more than max_steps = " + std::to_string(o_.max_steps) + " steps (in the peak-power search)";
  }
}

/// Runs one case of a family's Form: the event loop, then the power search.
template <class Form>
void run_wave_case(const Model& model, const SolverOptions& options, JumpResult& out) {
  WaveCase<Form> c(model, options, out);
  c.run();
  c.power_search();
  out.stats.steps = c.evaluations();
}

}  // namespace liftoff::detail::exact
