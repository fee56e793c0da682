#pragma once
// Material models. A model turns a particle's total strain and its state into the stress
// and the new state; the MPS operator needs only the PLASTIC stress C : eps^p of each
// particle (the elastic part is the bond network itself, see mps_elastic.h), so a purely
// elastic model costs nothing. Models are registered by name in one function,
// make_material_model().
//
// Where yield is evaluated: at the particle, with the stress built from the particle
// strain (docs/formulation.md, "Plasticity: particle-level yield"), not per pair.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "embank/solver/drucker_prager.h"

namespace embank::solver {

/// Per-particle plastic state, owned by the simulation, shared by every model.
/// Tensors are in the particle's reference frame (rotated back by its rotation theta), so
/// that a rigid rotation of a plastically strained body leaves them unchanged.
struct PlasticState {
  std::vector<double> plastic_strain;  ///< 4 per particle: xx, yy, xy (tensor), zz
  std::vector<double> equivalent;      ///< accumulated sqrt(2/3 de:de) of the deviatoric increments
  /// accumulated energy dissipated [J/m]: V sigma : d eps^p at each return, and what the
  /// relaxing bond network released
  std::vector<double> dissipation;
  std::vector<std::uint8_t> tensile;   ///< 1 when the last return went to the apex
  std::vector<std::uint8_t> yielding;  ///< 1 when the last update was plastic (in flow)
  /// 1 once the particle failed in shear (its material's failure_strain passed in flow):
  /// it cut its stretched bonds and is never bonded anew
  std::vector<std::uint8_t> failed;
  /// f / (kappa + alpha |I1| + sqrt J2) of the stress after the last update (a check of the
  /// return map: <= 0 when elastic, round-off when plastic).
  std::vector<double> yield_ratio;
  // Liquefaction (empty unless a liquefiable material is in water; docs/liquefaction.md):
  /// the fall of the mean effective stress the excess pore pressure causes [Pa], r_u p'_0
  /// (p'_0 the particle's mean effective stress after the geostatic stage): the yield is
  /// evaluated on sigma + excess I, so the effective stress vanishes as r_u reaches 1
  std::vector<double> excess;
  /// residual strength of the liquefied sand [Pa]: the yield surface is at least the
  /// cylinder sqrt(J2) = residual where the shifted cone is weaker
  std::vector<double> residual;
  /// 3 per particle: its sigma_xy and sigma_yy in the current frame and its mean stress
  /// (sigma_xx + sigma_yy + sigma_zz) / 3, after its last update [Pa]
  std::vector<double> shear;
  void resize(std::size_t n) {
    yield_ratio.assign(n, 0.0);
    plastic_strain.assign(4 * n, 0.0);
    equivalent.assign(n, 0.0);
    dissipation.assign(n, 0.0);
    tensile.assign(n, 0);
    yielding.assign(n, 0);
    failed.assign(n, 0);
  }
};

/// Inputs of one batch update: particles [begin, end) whose material is `material`.
struct MaterialBatch {
  std::int64_t begin = 0, end = 0;
  std::int32_t material = 0;
  const std::int32_t* particle_material = nullptr;  ///< per particle
  const double* theta = nullptr;                    ///< rotation per particle [rad]
  const double* volume = nullptr;                   ///< [m2]
  const double* strain = nullptr;                   ///< total strain, 3 per particle (current frame)
  double* plastic_stress = nullptr;                 ///< out: C : eps^p, 3 per particle (current frame)
  /// cos and sin of theta per particle (2 each), or nullptr: the model takes them from theta
  const double* rotation = nullptr;
};

class MaterialModel {
 public:
  virtual ~MaterialModel() = default;
  virtual std::string name() const = 0;
  /// The per-particle state variables this model keeps (names of PlasticState fields).
  virtual std::vector<std::string> state_variables() const = 0;
  /// True when the model never produces plastic strain: the operator then skips it.
  virtual bool elastic() const = 0;
  /// Updates the state of the batch's particles from their total strain and writes their
  /// plastic stress. Called once per step and batch.
  virtual void update(const MaterialBatch& batch, PlasticState& state) const = 0;
};

/// Elastic constants and strength of one material as the registry needs them.
struct MaterialParameters {
  std::string model;  ///< "linear_elastic" or "drucker_prager"
  double youngs_modulus = 0.0, poisson_ratio = 0.0;  ///< [Pa], [-]
  double cohesion = 0.0;                              ///< c [Pa]
  double friction_angle = 0.0, dilatancy_angle = 0.0;  ///< phi, psi [deg]
  DpFit fit = DpFit::kPlaneStrain;
};

/// The registry: the one place that maps a model name to its implementation.
/// Throws std::invalid_argument for an unknown name.
std::unique_ptr<MaterialModel> make_material_model(const MaterialParameters& p);
/// Names known to make_material_model.
std::vector<std::string> material_model_names();

}  // namespace embank::solver
