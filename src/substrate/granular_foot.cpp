// A plastic granular bed under a foot with mass m_f > 0 (MODEL.md, "Substrates", the Aguilar &
// Goldman refinement; docs/substrates-solver.md derives the choices). The foot is a body at depth
// z (down positive, u = z'); the robot's spring stands on it, in the air too. States: x, v, z, u, W.
//   F_s = -k (x + z) - c (x' + u)   the spring-damper's force on the robot (up) and on the foot
//                                   (down); N = F_s + m_f g is what the foot puts on the bed
//   held:       z' = u' = 0             while 0 <= N <= k_g z (the bed holds up to k_g z at rest)
//   intruding:  d/dt (M u) = N - k_g z - b_g u^2,  M = m_f + m_add,  m_add = min(alpha z, m_add_max)
//               (the grains the foot sets moving join it from rest: alpha u^2 more drag below the cap)
//   air:        m_f u' = N                (the foot rides on the spring; the crater keeps its floor)
// Switches (roots with directions):
//   held -> intruding       N - k_g z crosses 0 upward
//   held -> air (lift-off)  N crosses 0 downward: the spring pulls the foot off the bed
//   intruding -> held       u reaches 0 with N >= 0     (root u + max(-N, 0) / K downward)
//   intruding -> air        u reaches 0 with N < 0      (gap -u - max(N, 0) / K upward)
//   the cap                 alpha z crosses m_add_max upward (the drag's accretion term ends)
//   touchdown               z crosses the crater's floor downward: the foot's momentum is shared
//                           with the grains it meets, m_f u -> (m_f + m_add) u (plastic; the
//                           robot's e is the massless foot's rule, and plays no part here)
// K = sqrt(k (m + m_f)) turns a force into a speed, so that the two roots at u = 0 exclude each
// other: exactly one fires, as N's sign says.

#include <algorithm>
#include <cmath>

#include "substrate/bed_yield.hpp"
#include "substrate/ground_dynamics.hpp"

namespace liftoff::detail {

namespace {

constexpr int kZ = kSub, kU = kSub + 1, kW = kSub + 2;

class GranularFoot final : public GroundDynamics {
 public:
  int size() const override { return 5; }
  int extra_roots() const override { return 2; }
  bool free_flight() const override { return false; }
  bool stiff() const override { return true; }
  bool stiff_now(bool contact, bool) const override { return contact ? intruding_ : air_stiff_; }
  double max_step(const Model& M, bool contact) const override {
    // A quarter of the fastest period that can carry a switch: held, the robot's ringing on its
    // spring over the bed (the foot is still); intruding, also the foot's between the spring and
    // the bed; in the air the two bodies' ringing on the spring. Past 1e4 /s (a foot far lighter
    // than the robot) that motion is a fast decay, not a swing, which BDF follows (stiff_now).
    const double robot = std::sqrt((M.k + k_g_) / M.m);
    double w = robot;
    if (!contact) w = std::sqrt(M.k * (1.0 / M.m + 1.0 / m_f_));
    else if (intruding_) w = std::max(robot, std::sqrt((M.k + k_g_) / m_f_));
    return 0.5 * M_PI / std::min(w, std::max(robot, 1e4));
  }
  double ground_rate(const Model& M) const override {
    // Gershgorin's bound on the pair's frequencies (w^2 <= k/m + (k + k_g)/m_f), and the relaxation
    // of an intruding foot, c (1/m + 1/m_f), capped as for the massless foot (granular.cpp).
    const GranularBed& b = *M.substrate->granular();
    const double ring = std::sqrt(M.k / M.m + (M.k + b.k_g) / b.m_f);
    const double relax = M.c * (1.0 / M.m + 1.0 / b.m_f);
    return std::max(ring, std::min(relax, 1e4));
  }

  void start(const Model& M, State rest, double* y) override {
    const GranularBed& b = *M.substrate->granular();
    k_ = M.k;
    c_ = M.c;
    k_g_ = b.k_g;
    b_g_ = b.b_g;
    m_f_ = b.m_f;
    alpha_ = b.alpha;
    cap_ = b.m_add_max;
    weight_ = b.m_f * M.g;
    scale_ = std::sqrt(M.k * (M.m + b.m_f));
    // A light foot's motion relative to the robot in the air is overdamped: a decay at about
    // c (1/m + 1/m_f), faster than any swing, which Adams could only follow with tiny steps.
    const double inv = 1.0 / M.m + 1.0 / b.m_f;
    air_stiff_ = M.c * inv > std::sqrt(M.k * inv);
    // lift_margin's floor: L's least value on a lift-off, at v* = c g (m + m_f) / (k m + c^2) on
    // the line k s + c v = m_f g (once a case: the margin is a root function after the stop).
    const double vs = M.c * M.g * (M.m + b.m_f) / (M.k * M.m + M.c * M.c);
    const double ss = (weight_ - M.c * vs) / M.k;
    lowest_liftoff_ = 0.5 * M.m * vs * vs + 0.5 * M.k * ss * ss + M.m * M.g * ss;
    // The foot rests at z0 = (m + m_f) g / k_g, where the bed carries the robot and the foot.
    const double z0 = b.rest_depth((M.m + b.m_f) * M.g);
    y[kX] = rest.x - z0;
    y[kV] = rest.v;
    y[kZ] = z0;
    y[kU] = 0.0;
    y[kW] = 0.0;
    air_ = intruding_ = false;
    capped_ = alpha_ * z0 >= cap_;
    floor_ = deepest_ = z0;
  }
  double gap(const double* y) const override {
    if (air_) return floor_ - y[kZ];
    const double n = load(y);
    return intruding_ ? -y[kU] - std::max(n, 0.0) / scale_ : -n;
  }
  double gap_rate(const Model&, const double* y, bool contact) const override {
    // In the air the foot's approach to the floor (a touch inside one step shows as a minimum of
    // the gap below 0); on the bed lift-off is a force balance, with no extreme to watch.
    return contact ? 1.0 : -y[kU];
  }
  void lift_off(double* y) override {
    air_ = true;
    floor_ = deepest_ = std::max(deepest_, y[kZ]);
  }
  void touch_down(const Model&, double* y) override {
    air_ = false;
    y[kU] *= m_f_ / (m_f_ + added(y[kZ]));
  }
  void enter_contact(const Model& M, const double* y, double xa2) override {
    capped_ = alpha_ * y[kZ] >= cap_;
    intruding_ = y[kU] > 0.0 || yields(M, y, xa2);
  }

  double rhs(const Model&, const double* y, bool contact, bool work, double* ydot) const override {
    ydot[kX] = y[kV];
    const bool held = contact && !intruding_;
    const double fs = force(y, held);
    const double u = held ? 0.0 : y[kU];
    ydot[kZ] = u;
    ydot[kU] = foot_accel(y, contact, fs, u);
    ydot[kW] = work ? fs * u : 0.0;  // the spring pushes the foot with F_s at its speed u
    return fs;
  }
  void roots(const Model&, const double* y, bool contact, double* g) const override {
    g[0] = g[1] = 1.0;
    if (!contact) return;
    if (!intruding_) {
      g[0] = load(y) - k_g_ * y[kZ];
      return;
    }
    g[0] = y[kU] + std::max(-load(y), 0.0) / scale_;
    if (!capped_) g[1] = alpha_ * y[kZ] - cap_;
  }
  void directions(bool, int* dir) const override {
    dir[0] = intruding_ ? -1 : +1;
    dir[1] = +1;
  }
  bool on_root(const Model& M, int i, const double* y, bool contact, double xa2) override {
    if (!contact) return false;
    if (i == 1) {
      capped_ = true;  // the accretion stops: the drag changes
      return true;
    }
    // Held: N reached k_g z. Intruding: u reached 0 with N >= 0 (at u = 0, u' = (N - k_g z) / M,
    // so N <= k_g z there): held again, unless the state says the foot goes on sinking.
    intruding_ = yields(M, y, xa2);
    return true;
  }
  double lift_margin(const Model& M, const double* y) const override {
    // L = m v^2/2 + M u^2/2 + k s^2/2 + m g s (s = x + z) never grows unforced on the bed:
    // dL/dt = -c s'^2 - u (k_g z - (m + m_f) g) - (b_g + alpha/2 [below the cap]) u^3, with u >= 0
    // and z >= z0 = (m + m_f) g / k_g. A lift-off lies on u = 0, k s + c v >= m_f g, where L's
    // least value (start() computes it) is on the line k s + c v = m_f g.
    const double s = y[kX] + y[kZ], v = y[kV], u = intruding_ ? y[kU] : 0.0;
    const double mass = m_f_ + (intruding_ ? added(y[kZ]) : 0.0);
    return 0.5 * M.m * v * v + 0.5 * mass * u * u + 0.5 * M.k * s * s + M.m * M.g * s - lowest_liftoff_;
  }
  void place(Model& M, const double* y, bool contact, double a) const override {
    (void)a;
    const bool held = contact && !intruding_;
    const double u = held ? 0.0 : y[kU];
    M.base_x = -y[kZ];
    M.base_v = -u;
    M.base_a = -foot_accel(y, contact, force(y, held), u);
    M.sub_x = y[kZ];
    M.sub_v = u;
  }
  void observe(const double* y) override { deepest_ = std::max(deepest_, y[kZ]); }
  void write(JumpResult& out) const override { out.z_max = deepest_; }

 private:
  // F_s, the spring-damper's force on the robot (and on the foot, down); a held foot is at rest.
  double force(const double* y, bool held) const {
    return -(k_ * (y[kX] + y[kZ]) + c_ * (y[kV] + (held ? 0.0 : y[kU])));
  }
  // N = F_s + m_f g, what the foot puts on the bed (u is 0 where held).
  double load(const double* y) const { return force(y, !intruding_ && !air_) + weight_; }
  // The grains moving with the foot at depth z.
  double added(double z) const { return std::min(alpha_ * std::max(z, 0.0), cap_); }
  // u' in the current mode, given F_s and the foot's speed u (0 where held).
  double foot_accel(const double* y, bool contact, double fs, double u) const {
    if (!contact) return (fs + weight_) / m_f_;
    if (!intruding_) return 0.0;
    // u |u| keeps the drag against the motion on a step's probe just past u = 0.
    const double drag = (b_g_ + (capped_ ? 0.0 : alpha_)) * u * std::fabs(u);
    return (fs + weight_ - k_g_ * y[kZ] - drag) / (m_f_ + added(y[kZ]));
  }
  // Whether a foot at rest on the bed starts to intrude (bed_yield.hpp's rule, with Q = N - k_g z).
  bool yields(const Model& M, const double* y, double xa2) const {
    const double fs = force(y, true), hold = k_g_ * y[kZ];
    return starts_to_intrude(M, fs + weight_ - hold, fs, hold, y[kV], xa2, ground_rate(M));
  }

  double k_ = 1.0, c_ = 0.0, k_g_ = 1.0, b_g_ = 1.0, m_f_ = 1.0, alpha_ = 0.0, cap_ = 0.0;
  double weight_ = 0.0, scale_ = 1.0, lowest_liftoff_ = 0.0;
  bool air_ = false, intruding_ = false, capped_ = false, air_stiff_ = false;
  double floor_ = 0.0, deepest_ = 0.0;
};

}  // namespace

std::unique_ptr<GroundDynamics> make_granular_foot_dynamics() { return std::make_unique<GranularFoot>(); }

}  // namespace liftoff::detail
