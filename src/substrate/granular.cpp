// A plastic granular bed with a massless foot (MODEL.md, "Substrates"). The foot is at depth z
// below the original surface; grains resist its intrusion with F_g = k_g z + b_g z'^2 and never
// push back. States: x, v, z, W. The spring-damper's force on the robot (and on the foot) is
//   F_s = -k (x + z) - c (x' + z').
// With Q = -k (x + z) - c x' - k_g z, the excess of F_s over what the bed holds at z' = 0:
//   held:       z' = 0                     while Q <= 0
//   intruding:  b_g z'^2 + c z' = Q,  z' = 2 Q / (c + sqrt(c^2 + 4 b_g Q))  (no cancellation)
//   air:        z' = 0 (the foot rides on the unloaded spring; the crater keeps its depth)
// Switches (roots with directions): held -> intruding where Q crosses 0 upward, intruding -> held
// where it crosses 0 downward (z' reaches 0); lift-off where the gap x + z crosses 0 upward,
// touchdown on the crater's floor where it crosses 0 downward, with v <- e v.

#include <algorithm>
#include <cmath>

#include "substrate/ground_dynamics.hpp"

namespace liftoff::detail {

namespace {

class Granular final : public GroundDynamics {
 public:
  int size() const override { return 4; }
  int extra_roots() const override { return 1; }
  bool stiff() const override { return true; }
  double ground_rate(const Model& M) const override {
    // Held, the robot rings on its spring over a yielding floor; intruding, z' relaxes at
    // (k + k_g) / c (about 4700 /s with the defaults). That decay is what the meter's quadrature
    // must follow within a step; past 1e4 /s CVODE's own steps are far shorter than it, and the
    // interpolant within each is smooth, so the cap only bounds the meter's node count.
    const GranularBed& b = *M.substrate->granular();
    const double ring = std::sqrt((M.k + b.k_g) / M.m);
    const double relax = M.c > 0.0 ? (M.k + b.k_g) / M.c : HUGE_VAL;
    return std::max(ring, std::min(relax, 1e4));
  }

  void start(const Model& M, State rest, double* y) override {
    const GranularBed& b = *M.substrate->granular();
    k_g_ = b.k_g;
    b_g_ = b.b_g;
    // The foot rests at z0 = m g / k_g, where the bed carries the robot's weight.
    const double z0 = b.rest_depth(M.m * M.g);
    y[kX] = rest.x - z0;
    y[kV] = rest.v;
    y[kSub] = z0;
    y[kSub + 1] = 0.0;
    intruding_ = false;
    deepest_ = z0;
  }
  double gap(const double* y) const override { return y[kX] + y[kSub]; }
  void lift_off(double* y) override { deepest_ = std::max(deepest_, y[kSub]); }
  void touch_down(const Model& M, double* y) override { y[kV] *= M.e; }
  void enter_contact(const Model& M, const double* y, double xa2) override {
    // At rest the bed carries the weight exactly at its yield (Q = 0 up to round-off), and a
    // root function starting at 0 reports no crossing: the mode there is Q's rate's, held, dQ/dt
    // = -k v - c x'', so that the first extra push of the stroke intrudes.
    const double q = excess(M, y);
    const double fs = -(M.k * (y[kX] + y[kSub]) + M.c * y[kV]);
    const double scale = std::fabs(fs) + k_g_ * y[kSub];
    if (std::fabs(q) > 1e-12 * scale) {
      intruding_ = q > 0.0;
      return;
    }
    const double a = -M.ma_m * xa2 + fs / M.m - M.g;
    intruding_ = -M.k * y[kV] - M.c * a > 0.0 || (y[kV] == 0.0 && a < 0.0);
  }

  double rhs(const Model& M, const double* y, bool contact, bool work, double* ydot) const override {
    ydot[kX] = y[kV];
    if (!contact) {
      ydot[kSub] = 0.0;
      ydot[kSub + 1] = 0.0;
      return 0.0;
    }
    const double zd = intruding_ ? speed(M, y) : 0.0;
    const double fs = -(M.k * (y[kX] + y[kSub]) + M.c * (y[kV] + zd));
    ydot[kSub] = zd;
    ydot[kSub + 1] = work ? fs * zd : 0.0;  // the foot pushes the grains down with F_s at z'
    return fs;
  }
  void roots(const Model& M, const double* y, bool contact, double* g) const override {
    g[0] = contact ? excess(M, y) : 1.0;
  }
  void directions(bool, int* dir) const override { dir[0] = intruding_ ? -1 : +1; }
  bool on_root(const Model&, int, const double*, bool contact) override {
    if (!contact) return false;
    intruding_ = !intruding_;
    return true;
  }
  double lift_margin(const Model& M, const double* y) const override {
    // E + m g z = m v^2/2 + k (x + z)^2/2 + m g (x + z): unforced it never grows while z >= m g /
    // k_g (always: the foot starts there and only sinks), and at a lift-off (x + z = 0) it is
    // m v^2 / 2 >= 0.
    const double s = y[kX] + y[kSub], v = y[kV];
    return 0.5 * M.m * v * v + 0.5 * M.k * s * s + M.m * M.g * s;
  }
  void place(Model& M, const double* y, bool contact, double a) const override {
    double zd = 0.0, zdd = 0.0;
    if (contact && intruding_) {
      const double q = excess(M, y);
      zd = speed(M, y);
      // d/dt of b_g z'^2 + c z' = Q: (2 b_g z' + c) z'' = Q', with Q' = -k (v + z') - c a - k_g z'.
      const double root = 2.0 * b_g_ * zd + M.c;
      const double dq = -M.k * (y[kV] + zd) - M.c * a - k_g_ * zd;
      zdd = q > 0.0 && root > 0.0 ? dq / root : 0.0;
    }
    M.base_x = -y[kSub];
    M.base_v = -zd;
    M.base_a = -zdd;
    M.sub_x = y[kSub];
    M.sub_v = zd;
  }
  void observe(const double* y) override { deepest_ = std::max(deepest_, y[kSub]); }
  void write(JumpResult& out) const override { out.z_max = deepest_; }

 private:
  // Q: F_s at z' = 0 less what the bed holds at rest, k_g z.
  double excess(const Model& M, const double* y) const {
    return -(M.k * (y[kX] + y[kSub]) + M.c * y[kV]) - k_g_ * y[kSub];
  }
  // The intrusion speed z' >= 0 solving b_g z'^2 + c z' = Q (0 where Q <= 0, which a step may
  // probe just past the switch).
  double speed(const Model& M, const double* y) const {
    const double q = excess(M, y);
    return q > 0.0 ? 2.0 * q / (M.c + std::sqrt(M.c * M.c + 4.0 * b_g_ * q)) : 0.0;
  }

  double k_g_ = 1.0, b_g_ = 1.0;
  bool intruding_ = false;
  double deepest_ = 0.0;
};

}  // namespace

std::unique_ptr<GroundDynamics> make_granular_dynamics() { return std::make_unique<Granular>(); }

}  // namespace liftoff::detail
