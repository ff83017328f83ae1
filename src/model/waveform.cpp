#include "liftoff/waveform.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace liftoff {

namespace {
// Families with breakpoints say so by having piece_at; the others are one piece.
template <class F, class = void>
struct HasPieces : std::false_type {};
template <class F>
struct HasPieces<F, std::void_t<decltype(std::declval<const F&>().piece_at(0.0))>> : std::true_type {};

Actuation paper_sine() {
  Actuation a;
  a.frequency = 10.0;
  return a;
}
}  // namespace

Waveform::Waveform() : family_(paper_sine()) {}
Waveform::Waveform(Actuation sine) : family_(std::move(sine)) {}
Waveform::Waveform(Harmonics harmonics) : family_(std::move(harmonics)) {}
Waveform::Waveform(PiecewisePolynomial ppoly) : family_(std::move(ppoly)) {}

void Waveform::validate() const {
  std::visit([](const auto& f) { f.validate(); }, family_);
}

const char* Waveform::family() const {
  return std::visit([](const auto& f) { return std::decay_t<decltype(f)>::family; }, family_);
}

double Waveform::duration() const {
  return std::visit([](const auto& f) { return f.duration(); }, family_);
}

int Waveform::pieces() const {
  return std::visit(
      [](const auto& f) {
        if constexpr (HasPieces<std::decay_t<decltype(f)>>::value) return f.pieces();
        else return 1;
      },
      family_);
}

int Waveform::piece_at(double t) const {
  return std::visit(
      [t](const auto& f) {
        if constexpr (HasPieces<std::decay_t<decltype(f)>>::value) return f.piece_at(t);
        else return 0;
      },
      family_);
}

double Waveform::piece_start(int i) const {
  if (i <= 0) return 0.0;
  if (i >= pieces()) return duration();
  return std::get<PiecewisePolynomial>(family_).breakpoints[std::size_t(i)];
}

Derivatives Waveform::at(double t, int piece) const {
  return std::visit([&](const auto& f) { return f.at(t, piece); }, family_);
}

Derivatives Waveform::at(double t) const {
  // Outside [0, T] the actuator is held where it was: its position, and no motion.
  const double T = duration();
  if (t < 0.0) return Derivatives{at(0.0, 0).x, 0.0, 0.0, 0.0};
  if (t > T) return Derivatives{at(T, pieces() - 1).x, 0.0, 0.0, 0.0};
  return at(t, piece_at(t));
}

// Each piece's one-sided values at its two ends, each evaluated once: the round-off thresholds
// and the jumps at the breakpoints all come from them. Up to kInline pieces in place (no
// allocation: a sine or a short spline asks this once per case), more in vectors.
struct Waveform::Ends {
  static constexpr int kInline = 16;
  int n = 0;
  Derivatives left_in[kInline], right_in[kInline];
  std::vector<Derivatives> left_v, right_v;
  // at(piece_start(i), i) and at(piece_start(i + 1), i).
  const Derivatives& left(int i) const { return n <= kInline ? left_in[i] : left_v[std::size_t(i)]; }
  const Derivatives& right(int i) const { return n <= kInline ? right_in[i] : right_v[std::size_t(i)]; }
};

Waveform::Ends Waveform::ends() const {
  Ends e;
  e.n = pieces();
  Derivatives *l = e.left_in, *r = e.right_in;
  if (e.n > Ends::kInline) {
    e.left_v.resize(std::size_t(e.n));
    e.right_v.resize(std::size_t(e.n));
    l = e.left_v.data();
    r = e.right_v.data();
  }
  for (int i = 0; i < e.n; ++i) {
    l[i] = at(piece_start(i), i);
    r[i] = at(piece_start(i + 1), i);
  }
  return e;
}

Waveform::RoundOff Waveform::round_off(const Ends& e) const {
  // 1e-9 of the largest |x_a'| and |x_a''| at the ends of the pieces (the scales against which a
  // jump is round-off), plus a floor for waveforms at rest there.
  double v = 0.0, a = 0.0;
  for (int i = 0; i < e.n; ++i) {
    const Derivatives &l = e.left(i), &r = e.right(i);
    v = std::max({v, std::fabs(l.v), std::fabs(r.v)});
    a = std::max({a, std::fabs(l.a), std::fabs(r.a)});
  }
  return RoundOff{1e-9 * v + 1e-15, 1e-9 * a + 1e-12};
}

Derivatives Waveform::jumps(const Ends& e, int i, RoundOff threshold) const {
  const Derivatives &l = e.right(i - 1), &r = e.left(i);
  const double v = r.v - l.v, a = r.a - l.a;
  return Derivatives{0.0, std::fabs(v) <= threshold.v ? 0.0 : v, std::fabs(a) <= threshold.a ? 0.0 : a, 0.0};
}

double Waveform::velocity_jump(int i) const {
  if (i <= 0 || i >= pieces()) return 0.0;
  const Ends e = ends();
  return jumps(e, i, round_off(e)).v;
}

std::vector<Waveform::Stop> Waveform::stops() const {
  std::vector<Stop> out;
  if (pieces() > 1) {
    const Ends e = ends();
    const RoundOff threshold = round_off(e);
    for (int i = 1; i < pieces(); ++i) {
      const Derivatives j = jumps(e, i, threshold);
      if (j.v != 0.0 || j.a != 0.0) out.push_back(Stop{i, j.v});
    }
  }
  out.push_back(Stop{pieces(), 0.0});
  return out;
}

int Waveform::n_impulses() const {
  // impulse_times().size(), counted without the vector (Simulator::run asks it once per case).
  const Ends e = ends();
  const RoundOff threshold = round_off(e);
  int n = (std::fabs(e.left(0).v) > threshold.v) + (std::fabs(e.right(e.n - 1).v) > threshold.v);
  for (int i = 1; i < pieces(); ++i) n += jumps(e, i, threshold).v != 0.0;
  return n;
}

std::vector<double> Waveform::impulse_times() const {
  const Ends e = ends();
  const RoundOff threshold = round_off(e);
  std::vector<double> out;
  if (std::fabs(e.left(0).v) > threshold.v) out.push_back(0.0);
  for (int i = 1; i < pieces(); ++i)
    if (jumps(e, i, threshold).v != 0.0) out.push_back(piece_start(i));
  if (std::fabs(e.right(e.n - 1).v) > threshold.v) out.push_back(duration());
  return out;
}

double Waveform::guard_interval(int piece) const {
  return std::visit([piece](const auto& f) { return f.guard_interval(piece); }, family_);
}

double Waveform::period() const {
  return std::visit([](const auto& f) { return f.period(); }, family_);
}

double Waveform::time_scale() const {
  return std::visit([](const auto& f) { return f.time_scale(); }, family_);
}

}  // namespace liftoff
