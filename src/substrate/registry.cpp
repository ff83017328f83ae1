// The substrates the numerical path knows: one entry each (rigid ground has the solvers' own
// event loops, cvode_solver.cpp and the exact method's).

#include <type_traits>

#include "substrate/ground_dynamics.hpp"

namespace liftoff::detail {

std::unique_ptr<GroundDynamics> make_compliant_dynamics();
std::unique_ptr<GroundDynamics> make_granular_dynamics();
std::unique_ptr<GroundDynamics> make_granular_foot_dynamics();

int dynamics_index(const Substrate& substrate) {
  if (substrate.compliant()) return 1;
  if (const GranularBed* bed = substrate.granular()) return bed->m_f > 0.0 ? 3 : 2;
  return 0;
}

std::unique_ptr<GroundDynamics> make_ground_dynamics(const Substrate& substrate) {
  switch (dynamics_index(substrate)) {
    case 1: return make_compliant_dynamics();
    case 2: return make_granular_dynamics();
    case 3: return make_granular_foot_dynamics();
    default: return nullptr;
  }
}

}  // namespace liftoff::detail
