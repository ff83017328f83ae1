#include "exact_solver.hpp"

#include <cmath>
#include <string>

#include "exact_case.hpp"
#include "exact_segments.hpp"
#include "exact_steps.hpp"
#include "recorder.hpp"

#ifdef LIFTOFF_EXACT_COUNT
namespace liftoff::detail {
long g_exact_evals = 0;  // closed-form evaluations, for profiling builds only
}
#endif

// The event loop itself: the running ground and air segments step by the safe steps of
// exact_steps.hpp; after the stop, the free ground segment resolves through its velocity zeros.

namespace liftoff::detail::exact {

static_assert(kTaylor < kJet, "the ground jet must bound the Taylor models' remainder");

namespace {

// Samples the rows due strictly before t_end (a row at an event's time is the event's own).
template <class Seg>
void sample_before(Recorder& rec, double t_end, Phase p, const Seg& seg) {
  if (!rec.sampling()) return;
  for (double ts = rec.next_sample_time(); ts < t_end; ts = rec.next_sample_time())
    rec.sample(ts, seg.at(ts).state(), p);
}

}  // namespace

Outcome Case::ground_running(double t0, State s0) {
  // Only the lift-off is tracked here; the node of every step is kept, with a bound on
  // P_def^(kPower) over the step, for the power search after the case.
  const Model& M = M_;
  segs_.emplace_back(C_, t0, s0, true);
  const int si = int(segs_.size()) - 1;
  const GroundSegment& seg = segs_.back();
  const Phase phase{true, true};
  Point p = seg.start();
  const ModalBounds mb = modal_bounds(C_, p);
  Jet j;
  ground_derivatives(M, C_, p, j);
  PowerEnd e{p.t, {}};
  j.power(M, e.P);
  while (true) {
    const double rest = M.T - p.t;
    const double H = fmin_(h_cap_, rest);
    double Y[kNorms];
    ground_norms(C_, j, Y);
    ground_bounds(C_, Y, H, j);
    // Lift-off: the safe side is x < 0, so the tracked function is -x, with |x^(kTaylor)| <=
    // D[kTaylor] over the horizon.
    double c[kTaylor] = {-p.x};  // d[0] is x - x_eq; the distance to lift-off is -x
    for (int k = 1; k < kTaylor; ++k) c[k] = -j.d[k] * kInvFactorial[k];
    const Step sx = taylor_step(p.t, c, fmin_(j.D[kTaylor], mb.D[kTaylor]) * kInvFactorial[kTaylor], H);
    double h = sx.h;
    // The floor keeps a tangency from stalling the stepping; a final step across the root needs none.
    if (h < kStepFloor && !sx.newton) h = kStepFloor;
    h = fmin_(h, rest);
    const double t_new = h >= rest ? M.T : p.t + h;
    // The node's bound on P_def^(kPower) holds up to the next node (with a margin for the
    // rounding of t_new - p.t).
    ground_bounds(C_, Y, (t_new - p.t) * (1.0 + 1e-9), j);
    nodes_.push_back(PowerNode{e, j.power_bound(M, mb.D, mb.DA), si});
    if (over_steps()) return Outcome{End::step_limit, p.t, p.state()};
    const Point q = seg.at(t_new);
    sample_before(rec_, t_new, phase, seg);
    ground_derivatives(M, C_, q, j);
    e.t = q.t;
    j.power(M, e.P);
    if (q.x > 0.0 || t_new == M.T) {
      nodes_.push_back(PowerNode{e, 0.0, si});
      rec_.forcing_angle(q.t, q.s, q.c);  // for the event's rows
      if (q.x > 0.0) return Outcome{End::liftoff, q.t, State{0.0, q.v}};
      return Outcome{End::stop, M.T, q.state()};
    }
    p = q;
  }
}

Outcome Case::air_running(double t0, State s0) {
  const Model& M = M_;
  const AirSegment seg(M, t0, s0);
  const Phase phase{false, true};
  // In the air x^(k) = -(m_a/m) x_a^(k) for k >= 3: |x^(kTaylor)| <= (m_a/m) A w^kTaylor, and
  // |v^(kTaylor)| that times w.
  double bn = M.ma_m * M.A;
  for (int k = 0; k < kTaylor; ++k) bn *= M.w;
  const double w2 = M.w * M.w, R_x = bn * kInvFactorial[kTaylor], R_v = bn * M.w * kInvFactorial[kTaylor];
  Point p = seg.start();
  Outcome o{End::stop, M.T, p.state()};
  while (true) {
    const double rest = M.T - p.t;
    double x[kTaylor + 1] = {p.x, p.v};
    const double sk[4] = {p.s, p.c, -p.s, -p.c};
    double awk = M.ma_m * M.A * w2;
    for (int k = 2; k <= kTaylor; ++k) {
      x[k] = -awk * sk[k % 4];
      awk *= M.w;
    }
    x[2] -= M.g;
    // Touchdown: the safe side is x > 0. Apexes: zeros of v (both ways, only downward ones count).
    const double sv = (p.v > 0.0 || (p.v == 0.0 && x[2] > 0.0)) ? 1.0 : -1.0;
    double cx[kTaylor], cv[kTaylor];
    for (int k = 0; k < kTaylor; ++k) {
      cx[k] = x[k] * kInvFactorial[k];
      cv[k] = sv * x[k + 1] * kInvFactorial[k];
    }
    // The v step first, over at most half a drive period (a degree-5 model of the sinusoid
    // reaches no further, and a longer horizon only costs subdivisions); the touchdown then only
    // matters before that step ends, and the shorter horizon spares the x model most of its
    // subdivisions and polishing (together 3% of the instructions and 5% of the time, measured).
    const Step svs = taylor_step(p.t, cv, R_v, fmin_(rest, 0.5 * kTwoPi / M.w));
    const Step sx = taylor_step(p.t, cx, R_x, fmin_(rest, svs.h));
    double h = fmin_(sx.h, svs.h);
    const bool newton = (h == sx.h && sx.newton) || (h == svs.h && svs.newton);
    if (h < kStepFloor && !newton) h = kStepFloor;
    h = fmin_(h, rest);
    const double t_new = h >= rest ? M.T : p.t + h;
    if (over_steps()) {
      o = Outcome{End::step_limit, p.t, p.state()};
      break;
    }
    const Point q = seg.at(t_new);
    sample_before(rec_, t_new, phase, seg);
    rec_.forcing_angle(q.t, q.s, q.c);  // for an event's rows
    if (q.x < 0.0) {  // a touchdown takes precedence over an apex at the same root, as in CVODE
      o = Outcome{End::touchdown, q.t, State{0.0, q.v}};
      break;
    }
    if (sv > 0.0 && q.v <= 0.0) {
      rec_.apex(q.t, q.state(), phase);
      if (rec_.events() > o_.max_events) {
        o = Outcome{End::event_limit, q.t, q.state()};
        break;
      }
    }
    if (t_new == M.T) {
      o = Outcome{End::stop, M.T, q.state()};
      break;
    }
    p = q;
  }
  air_power_maxima(seg, t0, o.t);
  return o;
}

template <class F>
double Case::polish_increasing(double lo, double hi, F&& f) {
  // Safeguarded Newton on a bracket [lo, hi] with f(lo) <= 0 < f(hi), f increasing: Newton from
  // hi, bisection whenever the Newton point leaves the bracket.
  double t = hi, fv, df;
  f(t, fv, df);
  for (int i = 0; i < 200; ++i) {
    double tn = t - fv / df;
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    double fn, dn;
    f(tn, fn, dn);
    (fn > 0.0 ? hi : lo) = tn;
    const bool done = std::fabs(tn - t) <= 4e-16 * fmax_(1.0, tn) || hi - lo <= 4e-16 * fmax_(1.0, hi);
    t = tn;
    fv = fn;
    df = dn;
    if (done) break;
  }
  return t;
}

template <class F>
Point Case::polish_flat(double lo, double hi, double fhi, double p, double guess, F&& f) {
  // The root of an increasing f on [lo, hi] (f(lo) <= 0 < f(hi) = fhi) where hi is a turning
  // point: f(hi) - f(t) ~ a (hi - t)^p there (p = 2 for x, 3 for the energy, whose rate -c v^2
  // vanishes to second order), so that a root near hi is nearly multiple and plain Newton only
  // converges linearly. Newton on g = (fhi - f)^(1/p) - fhi^(1/p), whose root is simple (g is
  // about linear in hi - t near hi), from the model guess; bisection whenever its step leaves the
  // bracket, which f's sign keeps.
  const double root_fhi = p == 2.0 ? std::sqrt(fhi) : std::cbrt(fhi);
  double t = guess > lo && guess < hi ? guess : 0.5 * (lo + hi);
  Point q{};
  for (int i = 0; i < 200; ++i) {
    double fv, df;
    q = f(t, fv, df);
    (fv > 0.0 ? hi : lo) = t;
    // Converged once f's own Newton step from this end of the bracket is below round-off: near a
    // flat end df is small and that step large, so this cannot stop early there.
    if (fv == 0.0 || (df > 0.0 && std::fabs(fv) <= 4e-16 * fmax_(1.0, t) * df)) break;
    const double D = fhi - fv;
    double tn = kInf;
    if (D > 0.0 && df > 0.0) {
      const double rD = p == 2.0 ? std::sqrt(D) : std::cbrt(D);
      tn = t + (rD - root_fhi) * p * (D / rD) / df;  // g / -g', g' = -df D^(1/p - 1) / p
    }
    if (!(tn > lo && tn < hi)) tn = 0.5 * (lo + hi);
    const bool done = std::fabs(tn - t) <= 4e-16 * fmax_(1.0, tn) || hi - lo <= 4e-16 * fmax_(1.0, hi);
    t = tn;
    if (done) {
      q = f(t, fv, df);
      break;
    }
  }
  return q;
}

Outcome Case::ground_stopped(double t0, State s0) {
  // Free damped oscillation: x is monotone between consecutive zeros of v (known in closed form)
  // and E decreases, so each interval holds at most one lift-off or one energy root. E > 0 at a
  // maximum of x is the same as x > 0 there, so the case resolves by the first maximum ahead.
  const Model& M = M_;
  const GroundSegment seg(C_, t0, s0, false);
  const Phase phase{true, false};
  const VelocityZeros z = velocity_zeros(C_, seg.u0(), seg.v0());
  Point lo = seg.start();
  for (int n = 0;; ++n) {
    const double te = n == 0 ? t0 + z.first : t0 + z.first + n * z.period;  // 0 * inf is NaN
    const double thi = fmin_(te, t_limit_);
    if (over_steps()) return Outcome{End::step_limit, lo.t, lo.state()};
    const Point hi = seg.at(thi);
    // thi is a turning point (v = 0) unless it is the time limit; |x''| there sets the guess.
    const bool turning = te < t_limit_;
    const double a = std::fabs(C_.w0sq * (hi.x - C_.x_eq) + 2.0 * C_.sigma * hi.v);
    if (hi.x > 0.0 && hi.x > lo.x) {
      const auto fx = [&](double t, double& f, double& df) {
        const Point q = seg.at(t);
        f = q.x;
        df = q.v;
        return q;
      };
      Point q;
      if (turning) {
        q = polish_flat(lo.t, thi, hi.x, 2.0, thi - std::sqrt(2.0 * hi.x / a), fx);
      } else {
        q = seg.at(polish_increasing(lo.t, thi, fx));
      }
      sample_before(rec_, q.t, phase, seg);
      return Outcome{End::liftoff, q.t, State{0.0, q.v}};
    }
    const double Ehi = M.energy(hi.x, hi.v);
    if (Ehi <= 0.0) {
      const auto fe = [&](double t, double& f, double& df) {
        const Point q = seg.at(t);
        f = -M.energy(q.x, q.v);
        df = M.c * q.v * q.v;
        return q;
      };
      Point q;
      if (turning) {
        q = polish_flat(lo.t, thi, -Ehi, 3.0, thi - std::cbrt(3.0 * -Ehi / (M.c * a * a)), fe);
      } else {
        q = seg.at(polish_increasing(lo.t, thi, fe));
      }
      sample_before(rec_, q.t, phase, seg);
      return Outcome{End::energy, q.t, q.state()};
    }
    if (thi == t_limit_) {
      sample_before(rec_, thi, phase, seg);
      return Outcome{End::time_limit, thi, hi.state()};
    }
    lo = hi;
  }
}

bool Case::lift_off(double t, State s, Phase& phase) {
  rec_.liftoff(t, s);
  phase.ground = false;
  if (phase.running) return false;
  rec_.finish_ballistic(t, s);  // after the stop a flight is ballistic and ends the case
  return true;
}

void Case::run() {
  const Model& M = M_;
  const State rest = o_.initial_state.value_or(State{-M.m * M.g / M.k, 0.0});
  State s{rest.x, rest.v - M.ma_m * M.xa_dot_start()};  // the start impulse
  Phase phase{Model::starts_on_ground(s), true};
  rec_.start(rest, s, phase);
  double t = 0.0;
  const auto event_limit = [&](double te) {
    rec_.finish(Status::event_limit, te, "more than max_events = " + std::to_string(o_.max_events) + " events");
  };
  while (true) {
    if (rec_.events() > o_.max_events) return event_limit(t);
    const Outcome o = !phase.running ? ground_stopped(t, s) : phase.ground ? ground_running(t, s) : air_running(t, s);
    t = o.t;
    s = o.s;
    switch (o.end) {
      case End::event_limit:
        return event_limit(o.t);
      case End::step_limit:
        rec_.finish(Status::step_limit, o.t, "more than max_steps = " + std::to_string(o_.max_steps) + " steps");
        return;
      case End::liftoff:
        if (lift_off(o.t, o.s, phase)) return;
        break;
      case End::touchdown: {
        const State after{o.s.x, M.e * o.s.v};
        rec_.touchdown(o.t, o.s, after, phase.running);
        phase.ground = true;
        s = after;
        // With e = 0 the robot lands at rest on an unloaded spring: if the actuator pulls it up
        // there, it leaves at once (a contact of zero duration), as in the CVODE path.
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
        if (M.energy(after.x, after.v) <= 0.0) {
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

}  // namespace liftoff::detail::exact

namespace liftoff::detail {

void ExactSolver::run(const Model& model, JumpResult& out) const {
  exact::Case c(model, options_, out);
  c.run();
  c.power_search();
  out.stats.steps = c.evaluations();
}

}  // namespace liftoff::detail
