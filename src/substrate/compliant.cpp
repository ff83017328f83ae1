// A compliant platform (MODEL.md, "Substrates"): mass m_s on a spring k_s and damper c_s, with y_s
// from its own unloaded equilibrium. States: x, v, y_s, y_s', W.
//   contact:  m_s y_s'' = -k_s y_s - c_s y_s' - F_s,  F_s = -k (x - y_s) - c (x' - y_s')
//   air:      m_s y_s'' = -k_s y_s - c_s y_s'
//   switch:   gap = x - y_s; lift-off where it crosses 0 upward, touchdown downward (and the
//             gap's rate x' - y_s' for a contact shorter than a step: substrate_solver.cpp)
//   touchdown: m v + m_s u conserved, the closing speed v - u scaled by e
//   extremes:  y_s' = 0 (either way), a root that only reads y_s

#include <algorithm>
#include <cmath>
#include <limits>

#include "substrate/ground_dynamics.hpp"

namespace liftoff::detail {

namespace {

class Compliant final : public GroundDynamics {
 public:
  int size() const override { return 5; }
  // Dormand-Prince at 10x the tolerances has about Adams' accuracy here and took 0.80-0.92 of its
  // time in four quiet bench runs on the paper grid (docs/arkode.md).
  bool explicit_rk_faster() const override { return true; }
  // One extra root, y_s' = 0, only to catch the platform's extremes between steps (for z_max and
  // platform_peak). Its value is y_s' over w times the oscillation's size hypot(y_s'/w, y_s), of
  // O(1) magnitude: in a long flight the free platform's amplitude decays to 1e-160 m and below,
  // where SUNDIALS' sign test by products underflows (case_budget.hpp), and at last y_s' comes out
  // exactly 0 over whole steps, two roots "at and very near" each other. An oscillation smaller
  // than DBL_EPSILON times the loaded depth m g / k_s (which z_max never falls below) has no
  // extremes that could change either result but by rounding: the root is inactive (+1).
  int extra_roots() const override { return 1; }
  void roots(const Model&, const double* y, bool, double* g) const override {
    const double u = y[kSub + 1], size = std::hypot(u / w_, y[kSub]);
    g[0] = size > quiet_ ? u / (w_ * size) : 1.0;
  }
  void directions(bool, int* dir) const override { dir[0] = 0; }
  bool on_root(const Model&, int, const double* y, bool, double) override {
    observe(y);
    return false;
  }
  double max_step(const Model& M, bool contact) const override {
    // A quarter of the coupled pair's fastest period in contact, of the platform's own in the air
    // (the gap follows it).
    return 0.5 * M_PI / (contact ? ground_rate(M) : M.substrate->compliant()->omega());
  }
  double ground_rate(const Model& M) const override {
    // Gershgorin's bound on the coupled pair's frequencies: w^2 <= k/m + (k + k_s)/m_s.
    const CompliantPlatform& p = *M.substrate->compliant();
    return std::sqrt(M.k_m + (M.k + p.k_s) / p.m_s);
  }

  void start(const Model& M, State rest, double* y) override {
    const CompliantPlatform& p = *M.substrate->compliant();
    m_s_ = p.m_s;
    k_s_ = p.k_s;
    c_s_ = p.damping();
    w_ = p.omega();
    quiet_ = std::numeric_limits<double>::epsilon() * M.m * M.g / k_s_;
    // At rest the platform carries the robot's weight: y_s = -m g / k_s, the robot on top.
    const double ys = -M.m * M.g / k_s_;
    y[kX] = rest.x + ys;
    y[kV] = rest.v;
    y[kSub] = ys;
    y[kSub + 1] = 0.0;
    y[kSub + 2] = 0.0;
    y0_ = ys;
    deepest_ = -ys;
    peak_ = 0.0;
  }
  double gap(const double* y) const override { return y[kX] - y[kSub]; }
  double gap_rate(const Model&, const double* y, bool) const override { return y[kV] - y[kSub + 1]; }
  void in_air(const Model&, double tau, const double* y0, double* now) const override {
    // The free damped oscillator m_s y'' + c_s y' + k_s y = 0 from (y0, u0): with sigma = c_s /
    // (2 m_s) and d = k_s / m_s - sigma^2, y = E C y0 + E S (u0 + sigma y0) and u = E C (u0 +
    // sigma y0) - d E S y0 - sigma y, where E = e^{-sigma tau}, C = cos, cosh or 1, and S = sin /
    // w, sinh / w or tau (written with the two decaying exponentials when overdamped).
    const double sigma = 0.5 * c_s_ / m_s_, d = k_s_ / m_s_ - sigma * sigma;
    double ec, es;
    if (d > 0.0) {
      const double w = std::sqrt(d), e = std::exp(-sigma * tau);
      ec = e * std::cos(w * tau);
      es = e * std::sin(w * tau) / w;
    } else if (d < 0.0) {
      const double nu = std::sqrt(-d), a = std::exp((nu - sigma) * tau), b = std::exp(-(nu + sigma) * tau);
      ec = 0.5 * (a + b);
      es = 0.5 * (a - b) / nu;
    } else {
      ec = std::exp(-sigma * tau);
      es = ec * tau;
    }
    const double ys = y0[0], u0 = y0[1] + sigma * ys;
    const double y = ec * ys + es * u0;
    now[0] = y;
    now[1] = ec * u0 - d * es * ys - sigma * y;
    now[2] = y0[2];
  }
  void touch_down(const Model& M, double* y) override {
    const double v = y[kV], u = y[kSub + 1];
    const double closing = M.e * (v - u);
    const double momentum = M.m * v + m_s_ * u;
    const double v_after = (momentum + m_s_ * closing) / (M.m + m_s_);
    y[kV] = v_after;
    y[kSub + 1] = v_after - closing;
  }
  double rhs(const Model& M, const double* y, bool contact, bool work, double* ydot) const override {
    const double ys = y[kSub], u = y[kSub + 1];
    const double fs = contact ? -(M.k * (y[kX] - ys) + M.c * (y[kV] - u)) : 0.0;
    ydot[kX] = y[kV];
    ydot[kSub] = u;
    ydot[kSub + 1] = (-k_s_ * ys - c_s_ * u - fs) / m_s_;
    // The robot's spring pushes the platform with -F_s at its velocity u.
    ydot[kSub + 2] = work ? -fs * u : 0.0;
    return fs;
  }
  double lift_margin(const Model& M, const double* y) const override {
    // E = m v^2/2 + m_s u^2/2 + k (x - y_s)^2/2 + k_s y_s^2/2 + m g x never grows unforced, and at
    // a lift-off (x = y_s) it is at least min_y (k_s y^2/2 + m g y) = -(m g)^2 / (2 k_s).
    const double v = y[kV], u = y[kSub + 1], d = y[kX] - y[kSub], ys = y[kSub];
    const double e = 0.5 * M.m * v * v + 0.5 * m_s_ * u * u + 0.5 * M.k * d * d + 0.5 * k_s_ * ys * ys + M.m * M.g * y[kX];
    const double w = M.m * M.g;
    return e + 0.5 * w * w / k_s_;
  }
  void place(Model& M, const double* y, bool contact, double a) const override {
    const double ys = y[kSub], u = y[kSub + 1];
    M.base_x = ys;
    M.base_v = u;
    const double fs = contact ? -(M.k * (y[kX] - ys) + M.c * (y[kV] - u)) : 0.0;
    M.base_a = (-k_s_ * ys - c_s_ * u - fs) / m_s_;
    (void)a;
    M.sub_x = ys;
    M.sub_v = u;
  }
  void observe(const double* y) override {
    deepest_ = std::max(deepest_, -y[kSub]);
    peak_ = std::max(peak_, std::fabs(y[kSub] - y0_));
  }
  void write(JumpResult& out) const override {
    out.z_max = deepest_;
    out.platform_peak = peak_;
  }

 private:
  double m_s_ = 1.0, k_s_ = 1.0, c_s_ = 0.0;
  double w_ = 1.0;     // sqrt(k_s / m_s), the scale of y_s against y_s' in the extremes root
  double quiet_ = 0.0; // the oscillation's size below which the platform has no extremes [m]
  double y0_ = 0.0, deepest_ = 0.0, peak_ = 0.0;
};

}  // namespace

std::unique_ptr<GroundDynamics> make_compliant_dynamics() { return std::make_unique<Compliant>(); }

}  // namespace liftoff::detail
