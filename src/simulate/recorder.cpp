#include "simulate/recorder.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace liftoff::detail {

namespace {
// The meter's evaluations: 64 per allowed step and 1e5 more, saturating (max_steps may be huge).
long motor_budget(long max_steps) {
  constexpr long kMax = std::numeric_limits<long>::max();
  return max_steps > (kMax - 100000) / 64 ? kMax : 64 * max_steps + 100000;
}
}  // namespace

Recorder::Recorder(const Model& model, const SolverOptions& options, JumpResult& out, double motor_tol)
    : model_(model), out_(out), motor_(model, motor_tol, motor_budget(options.max_steps)), motor_on_(options.motor),
      sampling_(options.trajectory), dt_(options.sample_interval),
      sample_end_(model.T + options.time_after_stop) {
  out_.clear();
  // A general waveform's derivatives at an event's time, shared by its rows and limits: on the
  // piece holding the time (ForcingAngle clamps piece_at to [piece, last]).
  if (model.wave) angle_.last = model.wave->pieces() - 1;
}

void Recorder::sample(double t, State s, Phase p, int piece) {
  // The actuator's derivatives at t and the powers from them: the sine's closed forms, or a
  // general waveform's on the given piece (at a breakpoint the event's two rows take the two
  // pieces' limits), or on the piece holding t.
  const Model& M = model_;
  Derivatives d;
  double p_def, p_def_lab, p_ext;
  if (M.wave) {
    d = !p.running ? M.wave_at(t, false) : M.wave->at(t, piece >= 0 ? piece : M.wave->piece_at(t));
    p_def = M.m_a * M.m_p / M.m * d.v * d.a;
    p_def_lab = M.p_def_of(s.x, s.v, p, d);
    p_ext = M.f_ext(s.x, s.v, p.ground) * (s.v + M.ma_m * d.v);
  } else {
    d = Derivatives{M.xa(t, p.running), M.xa_dot(t, p.running), M.xa_ddot(t, p.running), 0.0};
    p_def = M.p_def_com(t, p.running);
    p_def_lab = M.p_def(t, s.x, s.v, p);
    p_ext = M.p_ext(t, s.x, s.v, p);
  }
  Trajectory& tr = out_.trajectory;
  tr.t.push_back(t);
  tr.x.push_back(s.x);
  tr.v.push_back(s.v);
  tr.x_a.push_back(d.x);
  tr.xa_dot.push_back(d.v);
  tr.xA_dot.push_back(s.v + d.v);
  tr.p_def.push_back(p_def);
  tr.p_def_lab.push_back(p_def_lab);
  tr.p_ext.push_back(p_ext);
  const double f = motor_force(s, p, d);
  tr.f_motor.push_back(f);
  tr.p_motor.push_back(f * d.v);
  tr.on_ground.push_back(p.ground ? 1 : 0);
  if (M.substrate) {  // the substrate solver keeps the model's substrate state at t
    tr.substrate_x.push_back(M.sub_x);
    tr.substrate_v.push_back(M.sub_v);
  }
  ++next_sample_;
}

double Recorder::motor_force(State s, Phase p, const Derivatives& d) const {
  const double xa2 = p.running ? d.a : 0.0;
  return model_.m_a * (model_.accel_of(s.x, s.v, p, xa2) + xa2 + model_.g);
}

void Recorder::add_event(EventKind kind, double t, State before, Phase pb, State after, Phase pa) {
  // Written in place, field by field: an Event built on the stack and copied in would be read
  // back in wider pieces than it was written (a store-forwarding stall at every event).
  motor_.event();
  Event& ev = out_.events.emplace_back();
  ev.kind = kind;
  ev.t = t;
  ev.before = before;
  ev.after = after;
  // The supremum of the lab-frame P_def over the open interval (0, T) includes its one-sided
  // limits at events (the centre-of-mass frame's depends on x_a alone: Model::peak_p_def_com).
  if (pb.running) power_candidate(t, before, pb);
  if (pa.running) power_candidate(t, after, pa);
  if (sampling_) event_rows(t, before, pb, after, pa);
}

void Recorder::event_rows(double t, State before, Phase pb, State after, Phase pa, int piece_before,
                          int piece_after) {
  const long saved = next_sample_;  // event rows do not consume the uniform sample grid
  sample(t, before, pb, piece_before);
  sample(t, after, pa, piece_after);
  next_sample_ = saved;
  // A sample due exactly at the event time would duplicate its rows.
  if (next_sample_time() <= t) ++next_sample_;
}

void Recorder::power_candidate(double t, State s, Phase p) {
  double power;
  if (model_.wave) {
    // The piece holding t (impulse() takes both limits); one evaluation for both limits at t.
    if (p.running) angle_.at(model_, t);
    power = model_.p_def_of(s.x, s.v, p, angle_.d);
  } else {
    if (p.running) angle_.at(model_, t);
    power = model_.p_def(s.x, s.v, p, angle_.sin, angle_.cos);
  }
  if (power > out_.peak_power_lab) out_.peak_power_lab = power;
}

void Recorder::impulse(double t, State before, State after, Phase p, int piece) {
  Event& ev = out_.events.emplace_back();
  ev.kind = EventKind::impulse;
  ev.t = t;
  ev.before = before;
  ev.after = after;
  // The one-sided limits of P_def: the piece that ends here before, the one that starts after.
  const Derivatives left = model_.wave->at(t, piece - 1), right = model_.wave->at(t, piece);
  if (motor_on_) motor_.impulse(left.v, right.v);
  out_.peak_power_lab = std::fmax(out_.peak_power_lab, std::fmax(model_.p_def_of(before.x, before.v, p, left),
                                                                 model_.p_def_of(after.x, after.v, p, right)));
  // In the air x may peak at the impulse itself, where v jumps from positive to negative with no
  // zero between: the flight's highest point so far may be this instant (as at the actuator's stop).
  if (!p.ground && !out_.flights.empty()) {
    Flight& f = out_.flights.back();
    if (after.x > f.apex) {
      f.apex = after.x;
      f.t_apex = t;
    }
  }
  if (sampling_) event_rows(t, before, p, after, p, piece - 1, piece);
}

void Recorder::start(State before, State after, Phase p) {
  if (!model_.wave) forcing_angle(0.0, model_.sin_start, model_.cos_start);
  const double vcm = after.v + model_.ma_m * model_.xa_dot_start();
  work_ = -0.5 * model_.m * vcm * vcm;
  if (motor_on_) motor_.impulse(0.0, model_.xa_dot_start());
  add_event(EventKind::start, 0.0, before, Phase{p.ground, false}, after, p);
  if (!p.ground) open_flight(0.0, after);  // a start in the air counts as the first flight
}

void Recorder::liftoff(double t, State s) {
  add_event(EventKind::liftoff, t, s, Phase{true, !stopped_}, s, Phase{false, !stopped_});
  open_flight(t, s);
}

void Recorder::open_flight(double t, State s) {
  Flight& f = out_.flights.emplace_back();  // in place, as add_event's events
  f.t_liftoff = t;
  f.v_takeoff = s.v;
  f.t_apex = t;
  f.apex = s.x;
}

void Recorder::apex(double t, State s, Phase p) {
  add_event(EventKind::apex, t, s, p, s, p);
  Flight& f = out_.flights.back();
  if (s.x > f.apex) {
    f.apex = s.x;
    f.t_apex = t;
  }
}

void Recorder::touchdown(double t, State before, State after, bool running) {
  add_event(EventKind::touchdown, t, before, Phase{false, running}, after, Phase{true, running});
  out_.flights.back().t_touchdown = t;
  if (running) {
    // The collision is an impulse of the ground, not work of spring, damper or gravity.
    double xa_dot;
    if (model_.wave) {
      angle_.at(model_, t);
      xa_dot = angle_.d.v;
    } else {
      angle_.at(model_, t);
      xa_dot = model_.A * model_.w * angle_.cos;
    }
    const double vb = before.v + model_.ma_m * xa_dot, va = after.v + model_.ma_m * xa_dot;
    work_ -= 0.5 * model_.m * (va * va - vb * vb);
  }
}

void Recorder::actuator_stop(State before, State after, bool ground) {
  const double T = model_.T;
  const double vcm = before.v + model_.ma_m * model_.xa_dot_stop();
  work_ += 0.5 * model_.m * vcm * vcm;
  if (motor_on_) motor_.impulse(model_.xa_dot_stop(), 0.0);
  out_.work = work_;
  stopped_ = true;
  if (!model_.wave) forcing_angle(T, model_.sin_stop, model_.cos_stop);
  add_event(EventKind::actuator_stop, T, before, Phase{ground, true}, after, Phase{ground, false});
  if (!ground) {
    // The flight's highest point so far may be this instant, if the stop jump turns v negative.
    Flight& f = out_.flights.back();
    if (after.x > f.apex) {
      f.apex = after.x;
      f.t_apex = T;
    }
  }
}

void Recorder::power_max(double t, State s, Phase p) { power_candidate(t, s, p); }

void Recorder::finish_ballistic(double t, State s) {
  const double g = model_.g, e = model_.e;
  const Phase air{false, false};
  auto at = [&](double ts) {
    const double tau = ts - t;
    return State{s.x + s.v * tau - 0.5 * g * tau * tau, s.v - g * tau};
  };
  if (s.v > 0.0) {
    const double t_apex = t + s.v / g;
    sample_until(t_apex, air, at);
    State top{s.x + 0.5 * s.v * s.v / g, 0.0};
    if (!(top.x > s.x)) top.x = s.x;  // round-off guard: the apex is never below the start
    apex(t_apex, top, air);
  }
  // Time to fall to x = 0, in the form without cancellation for either sign of v.
  const double height = s.x > 0.0 ? s.x : 0.0;  // std::fmax(s.x, 0), without the library call
  const double root = std::sqrt(s.v * s.v + 2.0 * g * height);
  const double tau = s.v >= 0.0 ? (s.v + root) / g : 2.0 * height / (root - s.v);
  const double t_down = t + tau;
  sample_until(t_down, air, at);
  const State before{0.0, s.v - g * tau};
  const State after{0.0, e * before.v};
  touchdown(t_down, before, after, false);
  finish(Status::ok, t_down);
}

void Recorder::closing_event(EventKind kind, double t, State s, Phase p) { add_event(kind, t, s, p, s, p); }

void Recorder::finish(Status status, double t_end, std::string message) {
  out_.status = status;
  out_.message = std::move(message);
  out_.t_end = t_end;
  if (!stopped_) out_.work = JumpResult::nan;  // the actuator never finished its stroke
  summarise();
  if (motor_on_) {
    motor_.write(out_, stopped_);
  } else {
    out_.peak_force = out_.peak_motor_power = out_.motor_work = out_.positive_work = out_.efficiency = JumpResult::nan;
  }
}

void Recorder::summarise() {
  const auto& flights = out_.flights;
  out_.n_flights = int(flights.size());
  if (flights.empty()) {
    out_.mode = Mode::none;
    return;
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < flights.size(); ++i)
    if (flights[i].apex > flights[best].apex) best = i;  // ties go to the earlier flight
  const Flight& f = flights[best];
  out_.h_max = f.apex;
  out_.mode = mode_from_flight_index(int(best) + 1);
  out_.t_first_liftoff = flights.front().t_liftoff;
  out_.t_liftoff = f.t_liftoff;
  out_.v_takeoff = f.v_takeoff;
  out_.flight_time = f.t_touchdown - f.t_liftoff;
  out_.h_tof = model_.g * out_.flight_time * out_.flight_time / 8.0;
}

}  // namespace liftoff::detail
