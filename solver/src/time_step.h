#pragma once
// The time step (TimeStepChoice, simulation.h): the Courant bound of the stiffest material,
// the stability bound of the lattice operator (its highest natural frequency omega_max,
// by power iteration on a patch) and the components' bounds (Component::limit_time_step:
// the damping's stability bound, the contact springs').

#include <memory>
#include <vector>

#include "component.h"

namespace embank::solver {

/// Highest natural frequency of the lattice operator for one material [rad/s], by power
/// iteration of M^-1 K (translations and spins) on a free patch: the highest mode is a
/// particle-scale mode of the interior, so a small patch gives it.
double max_frequency(LatticeType type, double l0, double re, double n0, const ElasticConstants& m,
                     double density);

/// dt = C l0 / c_P (courant); the undamped scheme's 0.9 (2 / omega_max) (stability) unless
/// a component replaces it; each component's own bound; the smallest governs, in the order
/// courant, stability, contact. A fixed scene dt is taken as it is (limit "fixed").
TimeStepChoice choose_time_step(const SolverState& s,
                                const std::vector<std::unique_ptr<Component>>& components);

}  // namespace embank::solver
