// A plastic granular bed with a massless foot (MODEL.md, "Substrates"). The foot is at depth z
// below the original surface; grains resist its intrusion with F_g = k_g z + b_g z'^2 and never
// push back. States: x, v, z, W. The spring-damper's force on the robot (and on the foot) is
//   F_s = -k (x + z) - c (x' + z').
// With Q = -k (x + z) - c x' - k_g z, the excess of F_s over what the bed holds at z' = 0:
//   held:       z' = 0                     while Q <= 0
//   intruding:  b_g z'^2 + c z' = Q,  z' = 2 Q / (c + sqrt(c^2 + 4 b_g Q))  (no cancellation)
//   air:        z' = 0 (the foot rides on the unloaded spring; the crater keeps its depth)
// Switches (roots with directions): held -> intruding where Q crosses 0 upward, intruding -> held
// where Q + 1e-9 k_g z crosses 0 downward (z' reached 0 at Q = 0; roots() says why the margin);
// lift-off where the gap x + z crosses 0 upward,
// touchdown on the crater's floor where it crosses 0 downward, with v <- e v.

#include <algorithm>
#include <cmath>

#include "substrate/bed_yield.hpp"
#include "substrate/ground_dynamics.hpp"

namespace liftoff::detail {

namespace {

class Granular final : public GroundDynamics {
 public:
  int size() const override { return 4; }
  int extra_roots() const override { return 1; }
  // Dormand-Prince also follows the default bed's intrusion (see stiff_now), which Adams leaves
  // to BDF: 1.9x faster at equal median error on the paper grid (docs/arkode.md).
  bool explicit_rk_faster() const override { return true; }
  bool stiff() const override { return true; }
  bool stiff_now(bool contact, bool explicit_rk) const override {
    // An intruding foot relaxes at (k + k_g) / c. Dormand-Prince follows that within its accuracy's
    // steps up to kExplicitRelax (the default bed's 4700 /s, docs/arkode.md); a stiffer bed, or
    // an undamped robot (whose intrusion speed sqrt(Q / b_g) is not Lipschitz at Q = 0), needs BDF.
    return contact && intruding_ && (!explicit_rk || relax_ > kExplicitRelax);
  }
  double max_step(const Model& M, bool contact) const override {
    // On the bed, a quarter of the period of the robot on its spring in series with the bed's
    // (the faster of the two: held, the spring alone); in the air, where only a parabola meets the
    // crater's floor, one spring period, as on rigid ground.
    const double w = std::sqrt((M.k + k_g_) / M.m);
    return contact ? 0.5 * M_PI / w : 2.0 * M_PI / std::sqrt(M.k_m);
  }
  double ground_rate(const Model& M) const override {
    // The robot ringing on its spring over the bed, the one oscillation the motion keeps on the
    // ground; the meter sizes its quadrature within each CVODE step by it. Not the intrusion's
    // relaxation (k + k_g) / c (about 4700 /s with the defaults): where that decay is excited (a
    // switch, a start from rest) CVODE's own steps are far shorter than it, and where they are
    // not the interpolant is smooth on the ring's scale. Counting it made the meter place 58
    // times the nodes in every held step (a fixed foot, nothing relaxing): 1445 evaluations a
    // case on the paper grid against 922, positive_work within 3.4e-12 J of it.
    return std::sqrt((M.k + M.substrate->granular()->k_g) / M.m);
  }

  void start(const Model& M, State rest, double* y) override {
    const GranularBed& b = *M.substrate->granular();
    k_g_ = b.k_g;
    b_g_ = b.b_g;
    relax_ = M.c > 0.0 ? (M.k + b.k_g) / M.c : HUGE_VAL;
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
  double gap_rate(const Model& M, const double* y, bool contact) const override {
    return y[kV] + (contact && intruding_ ? speed(M, y) : 0.0);
  }
  void lift_off(double* y) override { deepest_ = std::max(deepest_, y[kSub]); }
  void touch_down(const Model& M, double* y) override { y[kV] *= M.e; }
  void enter_contact(const Model& M, const double* y, double xa2) override { intruding_ = yields(M, y, xa2); }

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
    // Intruding, the foot is held again once Q falls below -1e-9 of what the bed holds: below 0
    // the intrusion speed is already 0 (speed() clamps it), so the intruding equations are the
    // held ones there and the margin changes nothing in the motion. It keeps the switch from
    // firing on Q's round-off dips at 0 while the load still grows, where with c = 0 the speed
    // sqrt(Q / b_g) is not Lipschitz (a start from rest, Q = 0+).
    if (!contact) {
      g[0] = 1.0;
      return;
    }
    const double q = excess(M, y);
    g[0] = intruding_ ? q + 1e-9 * k_g_ * y[kSub] : q;
  }
  void directions(bool, int* dir) const override { dir[0] = intruding_ ? -1 : +1; }
  bool on_root(const Model& M, int, const double* y, bool contact, double xa2) override {
    if (!contact) return false;
    // Q reached 0. With c = 0 the intrusion speed sqrt(Q / b_g) is not Lipschitz there: Q can
    // reach 0 while the load still grows (from a start at Q = 0+), and the foot must go on
    // sinking. So the next mode is decided from the state, not toggled.
    intruding_ = yields(M, y, xa2);
    return true;
  }
  double lift_margin(const Model& M, const double* y) const override {
    // E + m g z = m v^2/2 + k (x + z)^2/2 + m g (x + z): unforced it never grows while z >= m g /
    // k_g (always: the foot starts there and only sinks), and at a lift-off (x + z = 0) it is
    // m v^2 / 2 >= 0.
    const double s = y[kX] + y[kSub], v = y[kV];
    return 0.5 * M.m * v * v + 0.5 * M.k * s * s + M.m * M.g * s;
  }
  bool place_reads_accel() const override { return true; }  // the intrusion's z'' needs x''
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
  // Whether the foot intrudes from this state (bed_yield.hpp's rule, with Q).
  bool yields(const Model& M, const double* y, double xa2) const {
    const double fs = -(M.k * (y[kX] + y[kSub]) + M.c * y[kV]);
    return starts_to_intrude(M, excess(M, y), fs, k_g_ * y[kSub], y[kV], xa2, fastest_rate(M));
  }
  // The fastest rate of the motion on the bed [1/s]: the ring, or the intrusion's relaxation
  // (k + k_g) / c, capped at 1e4 /s (infinite at c = 0).
  double fastest_rate(const Model& M) const { return std::max(ground_rate(M), std::min(relax_, 1e4)); }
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

  // [1/s]: at k_g = 2e4 (15600 /s) ERK in the intrusion was already slower than BDF at equal
  // accuracy; the default bed's 4700 /s is well inside.
  static constexpr double kExplicitRelax = 1e4;
  double k_g_ = 1.0, b_g_ = 1.0, relax_ = 0.0;
  bool intruding_ = false;
  double deepest_ = 0.0;
};

}  // namespace

std::unique_ptr<GroundDynamics> make_granular_dynamics() { return std::make_unique<Granular>(); }

}  // namespace liftoff::detail
