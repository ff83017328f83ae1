#include "exact/exact_segments.hpp"

#include <cmath>

// The once-per-case setup of the closed forms, and the evaluation of the forms other than the
// modal one (the modal form, the common one, is inline in the header).

namespace liftoff::detail::exact {

GroundConstants::GroundConstants(const Model& M)
    : sigma(0.5 * M.c_m), w0(std::sqrt(M.k_m)), w0sq(M.k_m), inv_w0(1.0 / std::sqrt(M.k_m)), F(M.ma_m * M.A * M.w * M.w), w(M.w),
      phi(M.phi), x_eq(-M.g / M.k_m), A(M.A) {
  const double zeta = sigma / w0;
  if (zeta < 0.5) regime = Regime::light;
  else if (zeta < 1.0) regime = Regime::under;
  else if (zeta == 1.0) regime = Regime::critical;
  else regime = Regime::over;
  // (w0 - sigma)(w0 + sigma) rather than w0^2 - sigma^2: no cancellation near zeta = 1.
  if (regime == Regime::light || regime == Regime::under) wd = std::sqrt((w0 - sigma) * (w0 + sigma));
  if (regime == Regime::over) kappa = std::sqrt((sigma - w0) * (sigma + w0));
  // zeta = 1 given as such may round to either side with wd or kappa exactly 0: critical then.
  if ((regime == Regime::under && wd == 0.0) || (regime == Regime::over && kappa == 0.0)) regime = Regime::critical;
  if (regime == Regime::light) {
    lam = {-sigma, wd};
    d1 = {sigma, w - wd};  // i w - lambda: zero at exact resonance without damping
    modal = std::sqrt(d1.re * d1.re + d1.im * d1.im) >= 0.1 * w0;
    inv_wd = 1.0 / wd;
    if (!modal) {  // the divided differences' constants, used only off the modal form
      if (d1.re != 0.0 || d1.im != 0.0) inv_d1 = inverse(d1);
      inv_d2 = inverse(Cx{sigma, w + wd});  // i w - conj(lambda): never small
      inv_2iwd = inverse(Cx{0.0, 2.0 * wd});
    }
  }
  X = F * inverse(Cx{w0sq - w * w, 2.0 * sigma * w});
  wk[0] = w0k[0] = 1.0;
  fwk[0] = F;
  awk[0] = A;
  for (int k = 1; k < kJet; ++k) {
    wk[k] = wk[k - 1] * w;
    w0k[k] = w0k[k - 1] * w0;
    fwk[k] = fwk[k - 1] * w;
    awk[k] = awk[k - 1] * w;
  }
}

void GroundSegment::forced_light(double tau, Cx el, Cx ew, double& uf, double& vf) const {
  const GroundConstants& C = C_;
  const Cx z = tau * C.d1;
  const Cx D1 = (z.re * z.re + z.im * z.im < 0.25) ? el * (tau * phi1(z)) : (ew - el) * C.inv_d1;
  const Cx D2 = (ew - conj(el)) * C.inv_d2;
  const Cx G = (D1 - D2) * C.inv_2iwd;
  const Cx Gp = (C.lam * D1 - conj(C.lam) * D2) * C.inv_2iwd;
  uf = C.F * im_mul(eth0_, G);
  vf = C.F * im_mul(eth0_, Gp);
}

Point GroundSegment::at_general(double t) const {
  const GroundConstants& C = C_;
  const double tau = t - t0_;
  Cx el{0, 0};
  if (C.regime == Regime::light || C.regime == Regime::under) el = exp_(-C.sigma * tau) * expi(C.wd * tau);
  double EC = 0.0, ES = 0.0;
  C.homogeneous(tau, el, EC, ES);
  Point p{t, 0, 0, eth0_.im, eth0_.re};
  double u0 = u0_, v0 = v0_, uf = 0.0, vf = 0.0;
  if (running_) {
    const Cx ew = expi(C.w * tau);
    const Cx eth = eth0_ * ew;
    p.s = eth.im;
    p.c = eth.re;
    if (C.regime == Regime::light) {
      forced_light(tau, el, ew, uf, vf);
    } else {
      // Steady state plus the transient that matches the initial state (no resonance here:
      // with zeta >= 1/2 the steady amplitude is at most about F / w0^2).
      const Cx Xe = C.X * eth;
      uf = Xe.im;
      vf = C.w * Xe.re;
      u0 -= us0_;
      v0 -= vs0_;
    }
  }
  p.x = C.x_eq + EC * u0 + ES * (v0 + C.sigma * u0) + uf;
  p.v = EC * v0 - ES * (C.sigma * v0 + C.w0sq * u0) + vf;
  return p;
}

VelocityZeros velocity_zeros(const GroundConstants& C, double u0, double v0) {
  // v(tau) = e^{-sigma tau} [v0 C(tau) - B S(tau)], C = cos, S = sin(wd tau)/wd continued.
  const double B = C.sigma * v0 + C.w0sq * u0;
  VelocityZeros z;
  switch (C.regime) {
    case Regime::light:
    case Regime::under: {
      // tan(wd tau) = v0 wd / B; atan2 keeps the small-wd limit tau -> v0 / B accurate.
      double angle = std::atan2(v0 * C.wd, B);
      if (!(angle > 0.0)) angle += M_PI;
      z.period = M_PI / C.wd;
      z.first = angle / C.wd;
      return z;
    }
    case Regime::critical: {
      const double tau = v0 / B;
      if (tau > 0.0 && std::isfinite(tau)) z.first = tau;
      return z;
    }
    case Regime::over: {
      const double r = v0 * C.kappa / B;  // tanh(kappa tau) = r
      if (r > 0.0 && r < 1.0) z.first = std::atanh(r) / C.kappa;
      return z;
    }
  }
  return z;
}

}  // namespace liftoff::detail::exact
