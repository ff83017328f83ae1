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

double Waveform::scale(int order) const {
  // The largest |x_a'| (order 1) or |x_a''| (order 2) at the ends of the pieces: the scale
  // against which a jump is round-off.
  double scale = 0.0;
  for (int i = 0; i < pieces(); ++i) {
    const Derivatives a = at(piece_start(i), i), b = at(piece_start(i + 1), i);
    scale = std::max({scale, std::fabs(order == 1 ? a.v : a.a), std::fabs(order == 1 ? b.v : b.a)});
  }
  return scale;
}

double Waveform::velocity_jump(int i) const {
  if (i <= 0 || i >= pieces()) return 0.0;
  const double t = piece_start(i), jump = at(t, i).v - at(t, i - 1).v;
  return std::fabs(jump) <= 1e-9 * scale(1) + 1e-15 ? 0.0 : jump;
}

double Waveform::acceleration_jump(int i) const {
  if (i <= 0 || i >= pieces()) return 0.0;
  const double t = piece_start(i), jump = at(t, i).a - at(t, i - 1).a;
  return std::fabs(jump) <= 1e-9 * scale(2) + 1e-12 ? 0.0 : jump;
}

std::vector<int> Waveform::stops() const {
  std::vector<int> out;
  if (pieces() > 1) {
    const double tv = 1e-9 * scale(1) + 1e-15, ta = 1e-9 * scale(2) + 1e-12;
    for (int i = 1; i < pieces(); ++i) {
      const double t = piece_start(i);
      const Derivatives l = at(t, i - 1), r = at(t, i);
      if (std::fabs(r.v - l.v) > tv || std::fabs(r.a - l.a) > ta) out.push_back(i);
    }
  }
  out.push_back(pieces());
  return out;
}

int Waveform::n_impulses() const {
  const double threshold = 1e-9 * scale(1) + 1e-15;
  int n = (std::fabs(at(0.0, 0).v) > threshold) + (std::fabs(at(duration(), pieces() - 1).v) > threshold);
  for (int i = 1; i < pieces(); ++i) n += velocity_jump(i) != 0.0;
  return n;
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
