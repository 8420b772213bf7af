#pragma once
// The paper's dynamic relaxation (qrl/cross_checks.hpp, dynamic_stiffness): one run at one strain.
// Leapfrog with velocities at half steps and the friction taken at the midpoint,
//   v_{n+½} = [(1 − h)·v_{n−½} − (dt/m)·∂E/∂x(x_n)] / (1 + h),   h = β·dt/(2m),
//   x_{n+1} = x_n + dt·v_{n+½},
// second order, and stable for any β; forces, energy and virial all from evaluate_energy.
#include <Eigen/Core>
#include <chrono>
#include <vector>

#include "mechanics/spring_system.hpp"
#include "qrl/cross_checks.hpp"

namespace qrl::internal {

// dt, β and the scales they were computed from (options resolved against the network).
struct DynamicScales {
  double bond_stiffness = 0, dmin_over_d = 0, time_step = 0, friction = 0;
};
// Throws qrl::InvalidInput when a scale that has to come from the network cannot (no positive
// median or largest bond stiffness) or the result is not positive and finite.
DynamicScales resolve_scales(const SpringSystem& system, const DynamicOptions& options);

// Relaxes the network strained affinely by e_J = strain from rest until the relevant components
// of the stress converge (see DynamicOptions::tolerance); returns the final state. Checkpoints
// and progress as in DynamicOptions (sigma0 is subtracted for the column estimate and the scale;
// `history` receives the checkpoints when non-null). Throws qrl::SolverFailure at max_steps or on
// a non-finite stress.
DynamicRun relax_at_strain(const SpringSystem& system, int J, double strain,
                           const Vector6d& sigma0, const DynamicScales& scales,
                           const DynamicOptions& options,
                           std::chrono::steady_clock::time_point start,
                           std::vector<DynamicCheckpoint>* history);

}  // namespace qrl::internal
