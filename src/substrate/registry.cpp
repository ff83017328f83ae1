// The substrates the numerical path knows: one entry each (rigid ground has the solvers' own
// event loops, cvode_solver.cpp and the exact method's).

#include <type_traits>

#include "substrate/ground_dynamics.hpp"

namespace liftoff::detail {

std::unique_ptr<GroundDynamics> make_compliant_dynamics();
std::unique_ptr<GroundDynamics> make_granular_dynamics();

std::unique_ptr<GroundDynamics> make_ground_dynamics(const Substrate& substrate) {
  return std::visit(
      [](const auto& kind) -> std::unique_ptr<GroundDynamics> {
        using K = std::decay_t<decltype(kind)>;
        if constexpr (std::is_same_v<K, CompliantPlatform>) return make_compliant_dynamics();
        else if constexpr (std::is_same_v<K, GranularBed>) return make_granular_dynamics();
        else return nullptr;
      },
      substrate.parameters());
}

}  // namespace liftoff::detail
