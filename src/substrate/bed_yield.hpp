#pragma once
// The held foot's boundary rule, shared by the granular bed's two feet (granular.cpp, massless;
// granular_foot.cpp, with mass).

#include <cmath>

#include "model/model.hpp"

namespace liftoff::detail {

/// Whether a foot held on the bed starts to intrude: its excess load q over the bed's hold
/// (k_g z, `hold`) is positive, or 0 to round-off and rising. `fs` is the spring-damper's force
/// on the robot, `v` the robot's speed, `xa2` the actuator's x_a'' and `rate` the motion's
/// fastest rate on the bed [1/s].
///
/// A root function that starts at 0 reports no crossing, so on the boundary the mode is that of q
/// a moment delta later, held: q' delta + q'' delta^2 / 2 with q' = -k v - c x'' and q'' ~ -k x''
/// (its c x''' part matters only where v and x'' vanish together). A start from rest has v at
/// round-off (cos(3 pi / 2) != 0), where q'' decides; delta is a millionth of the fastest period,
/// far below any motion's time scale and far above round-off's.
inline bool starts_to_intrude(const Model& M, double q, double fs, double hold, double v, double xa2, double rate) {
  if (std::fabs(q) > 1e-12 * (std::fabs(fs) + hold)) return q > 0.0;
  const double a = -M.ma_m * xa2 + fs / M.m - M.g;
  const double delta = 1e-6 * 2.0 * M_PI / rate;
  return (-M.k * v - M.c * a) * delta - 0.5 * M.k * a * delta * delta > 0.0;
}

}  // namespace liftoff::detail
