// The vectorised bond passes against the portable ones: the same forces, torques,
// pressures, strains and strain energies to round-off, in every variant (periodic, damped,
// plastic), at finite strain and rotation, with a pair inside the bonded-pair core.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "embank/solver/material.h"
#include "embank/solver/mps_elastic.h"
#include "test_lattice.h"

namespace embank::solver {
namespace {

using testing::Block;
using testing::make_block;

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b, double& scale) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d = std::max(d, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(a[i]));
  }
  return d;
}

double max_abs_diff(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double& scale) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    d = std::max(d, (a[i] - b[i]).lpNorm<Eigen::Infinity>());
    scale = std::max(scale, a[i].lpNorm<Eigen::Infinity>());
  }
  return d;
}

struct Variant {
  bool periodic, damped, plastic;
  double share;
};

class VectorisedKernel : public ::testing::TestWithParam<Variant> {};

TEST_P(VectorisedKernel, MatchesThePortablePasses) {
  const Variant var = GetParam();
  Block b = make_block(LatticeType::kHexagonal, 12, 11);
  const PeriodicX per{var.periodic, -6.0, 12.0};
  const double e = 3.0, nu = 0.3;
  MpsElasticOperator vec(b.ps, {ElasticConstants::from_young(e, nu, var.share)}, b.re, b.n0, per,
                         OperatorForm::kCorrected, NumberDensity::kParticle);
  if (!vec.set_vectorised(true)) GTEST_SKIP() << "this CPU has no AVX2 and FMA: the vectorised passes do not run";
  MpsElasticOperator port(b.ps, {ElasticConstants::from_young(e, nu, var.share)}, b.re, b.n0, per,
                          OperatorForm::kCorrected, NumberDensity::kParticle);
  ASSERT_FALSE(port.set_vectorised(false));
  // Rows end in every lane of their last step of four (the surfaces shorten them).
  std::vector<bool> ends(4, false);
  for (std::size_t i = 0; i < b.ps.size(); ++i) ends[static_cast<std::size_t>((vec.offset()[i + 1] - vec.offset()[i]) % 4)] = true;
  ASSERT_TRUE(ends[0] && ends[1] && ends[2] && ends[3]);
  MaterialParameters mp;
  mp.model = "drucker_prager";
  mp.youngs_modulus = e;
  mp.poisson_ratio = nu;
  mp.cohesion = 0.02;
  mp.friction_angle = 30.0;
  const auto model = make_material_model(mp);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.03, 0.03), up(-1e-2, 1e-2), uv(-1.0, 1.0);
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    b.ps.x[i] = b.ps.x0[i] + Vec2(u(rng), u(rng));
    b.ps.theta[i] = u(rng);
    b.ps.v[i] = Vec2(uv(rng), uv(rng));
    b.ps.omega[i] = uv(rng);
  }
  const auto nb = static_cast<std::size_t>(vec.bonds()[static_cast<std::size_t>(vec.offset()[b.center])].j);
  b.ps.x[b.center] = 0.5 * (b.ps.x0[b.center] + b.ps.x[nb]);
  PlasticState st_vec, st_port;
  st_vec.resize(b.ps.size());
  for (auto& v : st_vec.plastic_strain) v = up(rng);
  st_port = st_vec;
  PlasticityHook hv{{model.get()}, &st_vec}, hp{{model.get()}, &st_port};
  const double beta = var.damped ? 0.01 : 0.0;
  // strain_energy's shares at this state, before the material update of compute().
  std::vector<double> energy;
  port.particle_strain_energy(b.ps, energy, var.plastic ? &st_port : nullptr);
  ForceField fv, fp;
  vec.compute(b.ps, beta, fv, var.plastic ? &hv : nullptr, nullptr, true);
  port.compute(b.ps, beta, fp, var.plastic ? &hp : nullptr, nullptr, true);
  // The largest difference against the largest value of the field.
  const auto check = [](const auto& x, const auto& y, const char* what) {
    double scale = 0.0;
    const double diff = max_abs_diff(x, y, scale);
    EXPECT_GT(scale, 0.0) << what;
    EXPECT_LE(diff, 1e-12 * scale) << what << ": " << diff << " of " << scale;
  };
  check(fv.force, fp.force, "force");
  check(fv.torque, fp.torque, "torque");
  check(fv.pressure, fp.pressure, "pressure");
  // The energy the force pass sums is strain_energy's, in both variants.
  check(energy, fp.energy, "energy (portable)");
  check(energy, fv.energy, "energy (vectorised)");
  if (var.damped) {
    check(fv.force_damp, fp.force_damp, "damping force");
    check(fv.torque_damp, fp.torque_damp, "damping torque");
    check(fv.pressure_damp, fp.pressure_damp, "damping pressure");
  }
  if (var.plastic) {
    check(fv.strain, fp.strain, "strain");
    check(fv.plastic_stress, fp.plastic_stress, "plastic stress");
  }
}

INSTANTIATE_TEST_SUITE_P(
    Operator, VectorisedKernel,
    ::testing::Values(Variant{false, false, false, 1.0}, Variant{true, false, false, 1.0},
                      Variant{false, true, false, 1.0}, Variant{true, true, false, 1.0},
                      Variant{false, false, true, 0.05}, Variant{true, false, true, 0.05},
                      Variant{false, true, true, 0.05}, Variant{true, true, true, 1.0}),
    [](const ::testing::TestParamInfo<Variant>& p) {
      const Variant& v = p.param;
      return std::string(v.periodic ? "Periodic" : "Bounded") + (v.damped ? "Damped" : "Undamped") +
             (v.plastic ? (v.share < 1.0 ? "PlasticReducedNetwork" : "Plastic") : "Elastic");
    });

}  // namespace
}  // namespace embank::solver
