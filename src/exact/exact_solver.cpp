#include "exact/exact_solver.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>

#include "exact/exact_case.hpp"
#include "exact/exact_segments.hpp"
#include "exact/exact_steps.hpp"
#include "exact/exact_wave.hpp"
#include "simulate/recorder.hpp"

#ifdef LIFTOFF_EXACT_COUNT
namespace liftoff::detail {
long g_exact_evals = 0;  // closed-form evaluations, for profiling builds only
}
#endif

// The event loop itself: the running ground segments step by the safe steps of exact_steps.hpp;
// the air segments split into monotone pieces at closed-form critical points; after the stop,
// the free ground segment resolves through its velocity zeros.

namespace liftoff::detail::exact {

static_assert(kTaylor < kJet, "the ground jet must bound the Taylor models' remainder");
static_assert(kTaylor <= kPower + 2, "the modal segments' shorter jets must reach the Taylor models' order");

namespace {

// Samples the rows due strictly before t_end (a row at an event's time is the event's own).
template <class Seg>
void sample_rows_before(Recorder& rec, double t_end, Phase p, const Seg& seg) {
  for (double ts = rec.next_sample_time(); ts < t_end; ts = rec.next_sample_time())
    rec.sample(ts, seg.at(ts).state(), p);
}
// The test inline (it is all that runs without a trajectory), the rows out of line.
template <class Seg>
inline void sample_before(Recorder& rec, double t_end, Phase p, const Seg& seg) {
  if (rec.sampling()) sample_rows_before(rec, t_end, p, seg);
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
  Jet j;
  ground_derivatives(C_, p, j);
  // Each node is built where it stays, its jet written in place: one assembled on the stack and
  // copied in would be read back in wider pieces than it was written, a store-forwarding stall.
  // Its bound B follows once its step is known.
  const auto add_node = [&](double t) {
    PowerNode& n = nodes_.emplace_back();
    n.e.t = t;
    n.seg = si;
    j.power(M, n.e.P);
  };
  add_node(p.t);
  // Where the modal bounds hold (zeta < 1), they hold over all of the segment: they serve every
  // step, and the P_def^(kPower) bound is one number. Elsewhere each step takes Gronwall's bounds
  // for its own horizon, and so it does near resonance with light damping, where Gronwall's are
  // the tighter (the modal amplitudes grow as 1 / |i w - lambda|, the motion where they cancel
  // does not): 0.12 fewer evaluations per case on the paper grid than with the modal bounds there.
  const ModalBounds mb = modal_bounds(C_, p);
  const bool near_resonance = C_.regime == Regime::light && !C_.modal;
  const bool modal = mb.D[kTaylor] < kInf && !near_resonance;
  const double B_modal = modal ? power_bound(M, mb.D, mb.DA) : kInf;
  // Where even the modal bound on |x - x_eq| keeps x below 0 (by more than the evaluations'
  // round-off), the segment cannot lift off: its steps only lay the power search's nodes.
  const bool grounded = modal && C_.x_eq + mb.D[0] < 1e-12 * C_.x_eq;
  // An overflow ends the case at once rather than stepping on at the floor: the bounds are tested
  // where they are formed, the modal ones (constant over the segment) here, Gronwall's at each
  // step below. A non-finite state shows in them too: Gronwall's follow the state's derivatives,
  // and the modal ones hold x and v finite along the segment from its start (Case::run checks it).
  if (modal && !(mb.D[kTaylor] < kInf && B_modal < kInf)) return ground_nonfinite(p, mb.D[kTaylor], B_modal);
  while (true) {
    const double rest = M.T - p.t;
    const double H = fmin_(h_cap_, rest);
    double Y[kNorms];
    if (!modal) {
      ground_norms(C_, j, Y);
      ground_bounds(C_, Y, H, j);
      // An infinite (or NaN) bound would give no step but the floor, until max_steps.
      if (!(j.D[kTaylor] < kInf)) return ground_nonfinite(p, j.D[kTaylor], 0.0);
    }
    double h = H;
    if (!grounded) {
      // Lift-off: the safe side is x < 0, so the tracked function is -x, with |x^(kTaylor)| <=
      // D[kTaylor] over the horizon.
      double c[kTaylor] = {-p.x};  // d[0] is x - x_eq; the distance to lift-off is -x
      for (int k = 1; k < kTaylor; ++k) c[k] = -j.d[k] * kInvFactorial[k];
      const double D_taylor = modal ? mb.D[kTaylor] : j.D[kTaylor];
      const Step sx = taylor_step(p.t, c, D_taylor * kInvFactorial[kTaylor], H);
      h = sx.h;
      // The floor keeps a tangency from stalling the stepping; a final step across the root needs none.
      if (h < kStepFloor && !sx.newton) h = kStepFloor;
      h = fmin_(h, rest);
    }
    const double t_new = h >= rest ? M.T : p.t + h;
    // The node's bound on P_def^(kPower) holds up to the next node (Gronwall's with a margin for
    // the rounding of t_new - p.t).
    double B = B_modal;
    if (!modal) {
      ground_bounds(C_, Y, (t_new - p.t) * (1.0 + 1e-9), j);
      B = j.power_bound(M, C_);
      if (!(B < kInf)) return ground_nonfinite(p, 0.0, B);  // the power search could not prune
    }
    nodes_.back().B = B;
    if (over_steps()) return Outcome{End::step_limit, p.t, p.state()};
    const Point q = seg.at(t_new);
    sample_before(rec_, t_new, phase, seg);
    ground_derivatives(C_, q, j, modal);
    add_node(q.t);
    if (q.x > 0.0 || t_new == M.T) {
      nodes_.back().B = 0.0;
      rec_.forcing_angle(q.t, q.s, q.c);  // for the event's rows
      if (q.x > 0.0) return Outcome{End::liftoff, q.t, State{0.0, q.v}};
      return Outcome{End::stop, M.T, q.state()};
    }
    p = q;
  }
}

Outcome Case::ground_nonfinite(const Point& p, double D_taylor, double B) {
  // Out of line and rarely run: which value it was, for the message.
  if (finite(D_taylor, "bound on x's Taylor remainder")) finite(B, "bound on P_def's derivative");
  return Outcome{End::nonfinite, p.t, p.state()};
}

// In the air x'' = -g + K sin(theta), K = (m_a/m) A w^2: v' vanishes only where sin(theta) =
// g / K, in closed form, so v is monotone between those times (its knots), and x between the
// zeros of v. Each event is then the one root of a monotone function on a known bracket: no
// crossing can hide, with no Taylor model and no bound at all.
namespace {

// The knots of v in the air: the angles theta = pi j + (j even ? alpha : -alpha), alpha = asin(g /
// K), where v' = 0 (none for K <= g: v' <= 0 throughout, v monotone).
class AirKnots {
 public:
  /// The knots after t0 of an air segment with x'' = -g + K sin(theta).
  AirKnots(const Model& M, double K, double t0) : M_(M) {
    if (!(K > M.g)) return;
    alpha_ = std::asin(M.g / K);
    // The first knot after t0, from below: floor leaves at most two to skip. Past 2^53 half-turns
    // a double no longer resolves the angle, and there are no knots to find.
    j_ = std::floor((M.w * t0 + M.phi) / M_PI) - 1.0;
    // The parity by an integer (no fmod call); past 2^53 every double is even.
    even_ = !(std::fabs(j_) < 0x1p53) || (static_cast<std::int64_t>(j_) & 1) == 0;
    for (int i = 0; i < 4 && time() <= t0; ++i) step();
    if (!(time() > t0)) alpha_ = kInf;
  }
  /// The next knot's time (infinite when there is none).
  double time() const {
    if (!(alpha_ < kInf)) return kInf;
    const double psi = M_PI * j_ + (even_ ? alpha_ : -alpha_);
    return (psi - M_.phi) / M_.w;
  }
  void advance() {
    const double t = time();
    step();
    if (!(time() > t)) alpha_ = kInf;  // unresolved, as above
  }

 private:
  void step() {
    j_ += 1.0;
    even_ = !even_;
  }

  const Model& M_;
  double alpha_ = kInf, j_ = 0.0;  // alpha_ infinite: no (more) knots
  bool even_ = true;               // j_ even
};

}  // namespace

template <class G>
bool Case::air_root(const AirSegment& seg, Point lo, Point hi, G&& g, Point& out) {
  // The first point found past the root of a function f monotone on [lo, hi], f(lo) on the near
  // side (f >= 0) and hi past it (g gives f, f', f'', f''' at a point and whether it is past).
  // Halley's method, kept inside the bracket, from the root of the quadratic model at the end
  // nearer to it. Each step's leftover error is estimated from the derivatives: once
  // it is below round-off the next point is placed just past the root, and that is the last.
  // False: max_steps ran out (out = lo).
  AirTrack fl = g(lo), fh = g(hi);
  bool last = fl.f == 0.0;  // at the root already: the next point, just beyond it, is the last
  double t = last ? lo.t + 2e-16 * fmax_(1.0, lo.t) : kInf;
  if (!last) {
    // f + f' s + f'' s^2 / 2 = 0 from each end, the root nearest it on the bracket's side: the
    // nearer of the two (the sinusoid's Taylor terms fall off only over distances below 1 / w).
    double best = kInf;
    for (const auto& [e, te, dir] : {std::tuple{fl, lo.t, 1.0}, std::tuple{fh, hi.t, -1.0}}) {
      const double disc = e.d1 * e.d1 - 2.0 * e.f * e.d2;
      if (!(disc >= 0.0)) continue;
      const double q = -0.5 * (e.d1 + std::copysign(std::sqrt(disc), e.d1));
      for (const double r : {e.d2 != 0.0 ? q / (0.5 * e.d2) : kInf, q != 0.0 ? e.f / q : kInf}) {
        if (r * dir >= 0.0 && std::fabs(r) < best) {
          best = std::fabs(r);
          t = te + r;
        }
      }
    }
  }
  for (int i = 0; i < 100; ++i) {
    if (hi.t - lo.t <= 4e-16 * fmax_(1.0, hi.t)) break;
    if (!(t > lo.t && t < hi.t)) t = lo.t + (hi.t - lo.t) * (fl.f / (fl.f - fh.f));  // regula falsi
    if (!(t > lo.t && t < hi.t)) t = 0.5 * (lo.t + hi.t);
    if (over_steps()) {
      out = lo;
      return false;
    }
    const Point q = seg.at(t);
    const AirTrack e = g(q);
    if (e.past) {
      hi = q;
      fh = e;
    } else {
      lo = q;
      fl = e;
    }
    if (last && e.past) break;
    // Halley's step -2 f f' / (2 f'^2 - f f''), one division deep, or Newton's where the correction
    // is large (the denominator outside (1, 4) f'^2); and the error it leaves, about |f''^2 / (4 f'^2)
    // - f''' / (6 f')| |step|^3 = |3 f''^2 - 2 f' f'''| / (12 f'^2) |step|^3 (Newton's: |f'' / (2 f')|
    // step^2), taken 4 x.
    const double d1sq = e.d1 * e.d1, D = 2.0 * d1sq - e.f * e.d2;
    const bool halley = D > d1sq && D < 4.0 * d1sq;
    const double step = halley ? -2.0 * e.f * e.d1 / D : -e.f / e.d1, as = std::fabs(step);
    const double left = halley ? std::fabs(3.0 * e.d2 * e.d2 - 2.0 * e.d1 * e.d3) / (3.0 * d1sq) * as * as * as
                               : 2.0 * std::fabs(e.d2 / e.d1) * as * as;
    const double tol = 2e-16 * fmax_(1.0, q.t);
    if (e.past && as + left <= 2.0 * tol) break;  // already within round-off past the root
    last = left <= tol || e.f == 0.0;
    t = q.t + step + (last ? left + tol : 0.0);
    if (last && !(t < hi.t)) break;  // hi is then past the root by less than that
  }
  out = hi;
  return true;
}

Outcome Case::air_running(double t0, State s0) {
  // The walk: from knot to knot of v (or to the stop); where v changes sign in between, its root
  // (an apex when v falls) splits the interval, and x, monotone on each part, is checked for the
  // touchdown at its end. A touchdown and an apex at the same root: the touchdown first, as in
  // CVODE (the part before the root is checked first).
  const Model& M = M_;
  const AirSegment seg(M, t0, s0);
  const Phase phase{false, true};
  const double K = M.ma_m * M.A * M.w * M.w, K3 = K * M.w;
  const auto accel = [&](const Point& q) { return K * q.s - M.g; };  // x''
  const auto x_track = [&](const Point& q) { return AirTrack{q.x, q.v, accel(q), K3 * q.c, q.x < 0.0}; };
  Point a = seg.start();
  // The direction of v at the start (v = 0 at a restart: that of x'').
  bool rising = a.v > 0.0 || (a.v == 0.0 && accel(a) > 0.0);
  Outcome o{End::stop, M.T, a.state()};
  AirKnots knots(M, K, t0);
  const auto touchdown = [&](const Point& p, const Point& q) {
    // x monotone on [p, q], x(p) >= 0: a touchdown in (p, q] when x(q) < 0.
    if (!(q.x < 0.0)) return false;
    Point r;
    if (!air_root(seg, p, q, x_track, r)) {
      o = Outcome{End::step_limit, r.t, r.state()};
      return true;
    }
    sample_before(rec_, r.t, phase, seg);
    rec_.forcing_angle(r.t, r.s, r.c);  // for the event's rows
    o = Outcome{End::touchdown, r.t, State{0.0, r.v}};
    return true;
  };
  while (true) {
    const double tk = knots.time(), tb = tk < M.T ? tk : M.T;
    if (over_steps()) {
      o = Outcome{End::step_limit, a.t, a.state()};
      break;
    }
    const Point b = seg.at(tb);
    if (!finite(b.x, "x") || !finite(b.v, "v")) {
      o = Outcome{End::nonfinite, b.t, b.state()};
      break;
    }
    if (rising ? b.v <= 0.0 : b.v >= 0.0) {
      // v crosses 0 in (a, b]: its root r splits [a, b] into two monotone parts of x.
      const double sg = rising ? 1.0 : -1.0;
      const auto v_track = [&](const Point& q) {
        return AirTrack{sg * q.v, sg * accel(q), sg * K3 * q.c, -sg * K3 * M.w * q.s, rising ? q.v <= 0.0 : q.v >= 0.0};
      };
      Point r;
      if (!air_root(seg, a, b, v_track, r)) {
        o = Outcome{End::step_limit, r.t, r.state()};
        break;
      }
      if (touchdown(a, r)) break;
      if (rising) {
        sample_before(rec_, r.t, phase, seg);
        rec_.forcing_angle(r.t, r.s, r.c);
        rec_.apex(r.t, r.state(), phase);
        if (rec_.events() > o_.max_events) {
          o = Outcome{End::event_limit, r.t, r.state()};
          break;
        }
      }
      rising = !rising;
      a = r;
    }
    if (touchdown(a, b)) break;
    if (tb == M.T) {
      sample_before(rec_, M.T, phase, seg);
      rec_.forcing_angle(b.t, b.s, b.c);  // for the stop's rows
      o = Outcome{End::stop, M.T, b.state()};
      break;
    }
    a = b;
    knots.advance();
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
    if (!finite(hi.x, "x") || !finite(hi.v, "v")) return Outcome{End::nonfinite, hi.t, hi.state()};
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
    if (!finite(Ehi, "energy")) return Outcome{End::nonfinite, hi.t, hi.state()};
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
  const auto nonfinite = [&](double te) {
    char at[40];
    std::snprintf(at, sizeof at, " at t = %.17g s", te);
    rec_.finish(Status::solver_failure, te, std::string("non-finite value: ") + nonfinite_ + at);
  };
  while (true) {
    if (rec_.events() > o_.max_events) return event_limit(t);
    // Each segment starts from a finite state (checked here, once, rather than inside the
    // stepping loops, whose inlining it would upset).
    if (!finite(s.x, "x") || !finite(s.v, "v")) return nonfinite(t);
    const Outcome o = !phase.running ? ground_stopped(t, s) : phase.ground ? ground_running(t, s) : air_running(t, s);
    // The motor over the running segment just ended, along its closed form (none in the air,
    // where F_m = mu x_a'' is the actuator's alone).
    if (phase.running && phase.ground) {
      const GroundSegment& seg = segs_.back();
      rec_.motor_span(t, o.t, true, 0, 0, [&](double ts) {
        const Point q = seg.at(ts);  // with the forcing angle's sine and cosine
        return std::pair{q.state(), M.sine_at(q.s, q.c)};
      });
    } else if (phase.running) {
      rec_.motor_span(t, o.t, false, 0, 0, [](double) { return State{}; });
    }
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

}  // namespace liftoff::detail::exact

namespace liftoff::detail {

void ExactSolver::run(const Model& model, JumpResult& out) const {
  if (model.wave) return exact::run_wave(model, options_, out);  // another family: its Form
  exact::Case c(model, options_, out);
  c.run();
  c.power_search();
  out.stats.steps = c.evaluations();
}

}  // namespace liftoff::detail
