#pragma once
// Factor of safety by strength reduction (Griffiths and Lane 1999): the drucker_prager
// materials get c / SRF and phi' = atan(tan(phi) / SRF) (psi likewise capped at phi'), the
// section is loaded by gravity through the geostatic stage, and the smallest SRF at which
// it fails is found by bisection.
//
// Failure criterion (stated in results): the geostatic stage does not reach its force and
// kinetic-energy tolerances within the step limit ("non-convergence", the criterion of
// Griffiths and Lane), or a soil particle moves farther than runaway_fraction times the
// soil's height before it does (runaway displacement). The second stops a failing mass
// early: the particle model's bond network can re-stabilise a mass that has slid far, and a
// mass running off the domain is a failure, not an error.

#include <functional>
#include <string>
#include <vector>

#include "embank/core/scene.h"
#include "embank/geometry/particle_lattice.h"

namespace embank::solver {

struct StrengthReductionOptions {
  double srf_low = 0.5;      ///< a factor expected to be stable
  double srf_high = 3.0;     ///< a factor expected to fail
  double resolution = 0.01;  ///< bisection stops when high - low <= resolution
  std::vector<std::string> materials;  ///< materials to reduce; empty: every drucker_prager one
  int max_steps = 0;         ///< geostatic step limit per run; 0: the scene's
  /// A run fails once a soil particle has moved more than this fraction of the soil's
  /// height (checked at each progress report of the stage, every 500 steps); 0 turns the
  /// runaway criterion off.
  double runaway_fraction = 0.05;
};

struct StrengthReductionRun {
  double srf = 0.0;
  bool failed = false;
  bool runaway = false;  ///< failed by the runaway displacement criterion
  std::int64_t steps = 0;
  double max_displacement = 0.0;  ///< [m] of soil particles at the end
};

struct StrengthReductionResult {
  double fos = 0.0;         ///< mean of the last stable and the first failed factor
  double srf_stable = 0.0;  ///< largest factor that converged
  double srf_failed = 0.0;  ///< smallest factor that failed
  std::string criterion;
  std::vector<StrengthReductionRun> runs;
  std::size_t particles = 0;
  std::int64_t total_steps = 0;
  /// Displacement magnitude and equivalent plastic strain of each particle at the end of
  /// the first failed run closest to the factor of safety (the failure mechanism).
  std::vector<double> mechanism_displacement, mechanism_plastic_strain;
};

/// The scene with the strength of the chosen materials reduced by srf.
Scene reduce_strength(const Scene& scene, double srf, const std::vector<std::string>& materials);

/// Bisection on SRF. Throws InputError when no material can be reduced, or when srf_low
/// already fails or srf_high is still stable (widen the bracket).
StrengthReductionResult strength_reduction(const Scene& scene, const geometry::ParticleLattice& lattice,
                                           const StrengthReductionOptions& opt);

}  // namespace embank::solver
