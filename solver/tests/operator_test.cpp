// Properties of the elastic MPS operator: weight, patch test, rigid rotation, quadratic
// consistency (the coefficient problem of formulation.md), momentum, energy gradient.
#include <cmath>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "embank/solver/mps_elastic.h"
#include "test_lattice.h"

namespace embank::solver {
namespace {

using testing::Block;
using testing::make_block;

bool far_from_edge(const Block& b, std::size_t i, double margin) {
  double xmax = 0, ymax = 0;
  for (const auto& p : b.ps.x0) {
    xmax = std::max(xmax, std::abs(p.x()));
    ymax = std::max(ymax, std::abs(p.y()));
  }
  return std::abs(b.ps.x0[i].x()) < xmax - margin && std::abs(b.ps.x0[i].y()) < ymax - margin;
}

TEST(Weight, ShapeAndSupport) {
  EXPECT_DOUBLE_EQ(mps_weight(1.0, 2.9), 1.9);
  EXPECT_DOUBLE_EQ(mps_weight(2.9, 2.9), 0.0);
  EXPECT_DOUBLE_EQ(mps_weight(3.5, 2.9), 0.0);
  EXPECT_DOUBLE_EQ(mps_weight(0.0, 2.9), 0.0);
  EXPECT_GT(mps_weight(0.5, 2.9), mps_weight(1.0, 2.9));
}

TEST(Operator, InteriorParticleCountsItsLatticeNeighbours) {
  Block b = make_block(LatticeType::kHexagonal, 20, 20);
  MpsElasticOperator op(b.ps, {ElasticConstants{1.0, 1.0}}, b.re, b.n0, PeriodicX{});
  const auto& off = op.offset();
  EXPECT_EQ(off[b.center + 1] - off[b.center], 30);
  double n0 = 0.0;
  for (auto q = off[b.center]; q < off[b.center + 1]; ++q) {
    const auto& bd = op.bonds()[q];
    n0 += mps_weight(std::hypot(bd.r0x, bd.r0y), b.re);
  }
  EXPECT_NEAR(n0, b.n0, 1e-12);
}

// The bond list: every initial pair within re, both directions, r0 antisymmetric, the
// weight coefficient symmetric; periodic images are bonds too.
TEST(Operator, BondListIsSymmetricAndComplete) {
  for (bool periodic : {false, true}) {
    Block b = make_block(LatticeType::kHexagonal, 12, 10);
    // The block spans [-6, 6) l0 in x: a period of 12 l0 closes it.
    const PeriodicX per{periodic, -6.0, 12.0};
    MpsElasticOperator op(b.ps, {ElasticConstants{1.0, 1.0}}, b.re, b.n0, per);
    const auto& off = op.offset();
    const auto& bonds = op.bonds();
    std::size_t count = 0;
    for (std::size_t i = 0; i < b.ps.size(); ++i) {
      for (std::size_t j = 0; j < b.ps.size(); ++j) {
        if (i == j) continue;
        const double dx = per.wrap(b.ps.x0[j].x() - b.ps.x0[i].x());
        const double dy = b.ps.x0[j].y() - b.ps.x0[i].y();
        if (std::hypot(dx, dy) < b.re) ++count;
      }
      for (auto q = off[i]; q < off[i + 1]; ++q) {
        const Bond& bd = bonds[static_cast<std::size_t>(q)];
        const auto j = static_cast<std::size_t>(bd.j);
        bool mirrored = false;
        for (auto r = off[j]; r < off[j + 1]; ++r) {
          const Bond& back = bonds[static_cast<std::size_t>(r)];
          if (static_cast<std::size_t>(back.j) == i) {
            mirrored = true;
            EXPECT_DOUBLE_EQ(back.r0x, -bd.r0x);
            EXPECT_DOUBLE_EQ(back.r0y, -bd.r0y);
            EXPECT_DOUBLE_EQ(back.a, bd.a);
            EXPECT_DOUBLE_EQ(back.b, bd.b);
          }
        }
        EXPECT_TRUE(mirrored) << i << " -> " << j;
        EXPECT_LT(std::hypot(bd.r0x, bd.r0y), b.re);
      }
    }
    EXPECT_EQ(op.bond_count(), count);
  }
}

class PatchTest : public ::testing::TestWithParam<LatticeType> {};

// Affine strain: interior particle strain equals the applied strain, the stress is D:eps,
// and interior particles feel no force (validation.md item 1).
TEST_P(PatchTest, AffineStrainIsExact) {
  Block b = make_block(GetParam(), 24, 24);
  const ElasticConstants mat{2.0, 1.5};
  MpsElasticOperator op(b.ps, {mat}, b.re, b.n0, PeriodicX{});
  const double exx = 1e-3, eyy = -4e-4, exy = 2.5e-4;
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    const Vec2& p = b.ps.x0[i];
    b.ps.x[i] = p + Vec2(exx * p.x() + exy * p.y(), exy * p.x() + eyy * p.y());
  }
  ForceField f;
  op.compute(b.ps, 0.0, f);
  std::vector<double> strain, stress;
  op.strain_stress(b.ps, strain, stress);
  int checked = 0;
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    if (!far_from_edge(b, i, 2.0 * b.re + 0.5)) continue;
    ++checked;
    // Pair strains are built from current vectors (finite strain), hence O(eps^2) terms.
    EXPECT_NEAR(strain[3 * i + 0], exx, 2e-6);
    EXPECT_NEAR(strain[3 * i + 1], eyy, 2e-6);
    EXPECT_NEAR(strain[3 * i + 2], exy, 2e-6);
    const double tr = strain[3 * i] + strain[3 * i + 1];
    EXPECT_NEAR(stress[4 * i + 0], mat.lambda * tr + 2 * mat.mu * strain[3 * i], 1e-14);
    EXPECT_NEAR(stress[4 * i + 3], mat.lambda * tr, 1e-14);
    EXPECT_NEAR(f.force[i].norm(), 0.0, 1e-13);
    // The exact energy gradient has a moment of second order in the strain (here about
    // 2e-7 mu strain l0 V); at infinitesimal strain it vanishes (next test).
    EXPECT_NEAR(f.torque[i], 0.0, mat.mu * 1e-6 * b.ps.volume[i]);
  }
  EXPECT_GT(checked, 20);
}

// At infinitesimal amplitude the affine strain is recovered to round-off.
TEST_P(PatchTest, AffineStrainToRoundOffAtSmallAmplitude) {
  Block b = make_block(GetParam(), 24, 24);
  MpsElasticOperator op(b.ps, {ElasticConstants{1.0, 1.0}}, b.re, b.n0, PeriodicX{});
  const double s = 1e-9;
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    const Vec2& p = b.ps.x0[i];
    b.ps.x[i] = p + s * Vec2(1.0 * p.x() + 0.5 * p.y(), 0.5 * p.x() - 2.0 * p.y());
  }
  std::vector<double> strain, stress;
  op.strain_stress(b.ps, strain, stress);
  ForceField f;
  op.compute(b.ps, 0.0, f);
  const std::size_t c = b.center;
  EXPECT_NEAR(f.torque[c] / (s * b.ps.volume[c]), 0.0, 1e-6);
  EXPECT_NEAR(strain[3 * c + 0] / s, 1.0, 1e-6);
  EXPECT_NEAR(strain[3 * c + 1] / s, -2.0, 1e-6);
  EXPECT_NEAR(strain[3 * c + 2] / s, 0.5, 1e-6);
}

// A rigid rotation of any angle, with the particle rotations equal to it, gives zero
// strain and zero force everywhere, free surface included.
TEST_P(PatchTest, RigidRotationGivesNoStrainNoForce) {
  Block b = make_block(GetParam(), 16, 16);
  MpsElasticOperator op(b.ps, {ElasticConstants{3.0, 2.0}}, b.re, b.n0, PeriodicX{});
  for (double angle : {0.3, 1.7, -2.9}) {
    const double c = std::cos(angle), s = std::sin(angle);
    for (std::size_t i = 0; i < b.ps.size(); ++i) {
      const Vec2& p = b.ps.x0[i];
      b.ps.x[i] = Vec2(c * p.x() - s * p.y() + 5.0, s * p.x() + c * p.y() - 2.0);
      b.ps.theta[i] = angle;
    }
    ForceField f;
    op.compute(b.ps, 0.0, f);
    std::vector<double> strain, stress;
    op.strain_stress(b.ps, strain, stress);
    for (std::size_t i = 0; i < b.ps.size(); ++i) {
      EXPECT_NEAR(f.force[i].norm(), 0.0, 1e-12);
      EXPECT_NEAR(f.torque[i], 0.0, 1e-12);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(strain[3 * i + k], 0.0, 1e-14);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Lattices, PatchTest,
                         ::testing::Values(LatticeType::kHexagonal, LatticeType::kSquare));

// Force per unit field amplitude at the centre particle for quadratic displacement
// fields, lambda = mu = 1, rotation set to the local rotation. Navier's operator
// mu lap u + (lambda + mu) grad div u gives 6, 2 and 2. The expected values are the lattice
// sums of formulation.md's table; the hexagonal lattice with the corrected operator is
// exact.
struct QuadCase {
  LatticeType type;
  OperatorForm form;
  double xx, yy, xy;  // force for u_x = x^2 (x comp), u_x = y^2 (x comp), u_x = x y (y comp)
};

class QuadraticTest : public ::testing::TestWithParam<QuadCase> {};

TEST_P(QuadraticTest, ForceMatchesLatticeSums) {
  const QuadCase qc = GetParam();
  Block b = make_block(qc.type, 24, 24);
  MpsElasticOperator op(b.ps, {ElasticConstants{1.0, 1.0}}, b.re, b.n0, PeriodicX{}, qc.form);
  const double amp = 1e-7;  // small: the operator is nonlinear in finite strain
  // field(p) -> (u, omega) where omega = (du_y/dx - du_x/dy)/2
  auto apply = [&](const std::function<void(const Vec2&, Vec2&, double&)>& field) {
    for (std::size_t i = 0; i < b.ps.size(); ++i) {
      Vec2 u;
      double om;
      field(b.ps.x0[i], u, om);
      b.ps.x[i] = b.ps.x0[i] + amp * u;
      b.ps.theta[i] = amp * om;
    }
    ForceField f;
    op.compute(b.ps, 0.0, f);
    return Vec2(f.force[b.center] / (amp * b.ps.volume[b.center]));
  };
  const Vec2 f_xx = apply([](const Vec2& p, Vec2& u, double& om) {
    u = Vec2(p.x() * p.x(), 0.0);
    om = 0.0;
  });
  const Vec2 f_yy = apply([](const Vec2& p, Vec2& u, double& om) {
    u = Vec2(p.y() * p.y(), 0.0);
    om = -p.y();  // -(1/2) d(y^2)/dy
  });
  const Vec2 f_xy = apply([](const Vec2& p, Vec2& u, double& om) {
    u = Vec2(p.x() * p.y(), 0.0);
    om = -0.5 * p.x();
  });
  EXPECT_NEAR(f_xx.x(), qc.xx, 2e-3);
  EXPECT_NEAR(f_yy.x(), qc.yy, 2e-3);
  EXPECT_NEAR(f_xy.y(), qc.xy, 2e-3);
  EXPECT_NEAR(f_xx.y(), 0.0, 1e-5);
  EXPECT_NEAR(f_yy.y(), 0.0, 1e-5);
  EXPECT_NEAR(f_xy.x(), 0.0, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(
    FormulationTable, QuadraticTest,
    ::testing::Values(QuadCase{LatticeType::kSquare, OperatorForm::kPaper, 5.638, 1.362, 1.862},
                      QuadCase{LatticeType::kSquare, OperatorForm::kCorrected, 6.184, 1.816, 1.816},
                      QuadCase{LatticeType::kHexagonal, OperatorForm::kPaper, 5.500, 1.500, 2.000},
                      QuadCase{LatticeType::kHexagonal, OperatorForm::kCorrected, 6.0, 2.0, 2.0}));

// Random deformation and rotations of a free block: the pair forces are antisymmetric and
// the spin torques balance the moments, so sum F = 0 and sum (x x F + tau) = 0.
class DensityModeTest : public ::testing::TestWithParam<NumberDensity> {};

TEST_P(DensityModeTest, ForcesAndTorquesBalanceForAnyState) {
  Block b = make_block(LatticeType::kHexagonal, 14, 12);
  // Two materials to exercise mixed bonds.
  for (std::size_t i = 0; i < b.ps.size(); ++i) b.ps.material[i] = b.ps.x0[i].x() > 0 ? 1 : 0;
  MpsElasticOperator op(b.ps, {ElasticConstants{1.0, 1.0}, ElasticConstants{50.0, 20.0}}, b.re,
                        b.n0, PeriodicX{}, OperatorForm::kCorrected, GetParam());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    b.ps.x[i] = b.ps.x0[i] + Vec2(u(rng), u(rng));
    b.ps.theta[i] = u(rng);
    b.ps.v[i] = Vec2(u(rng), u(rng));
    b.ps.omega[i] = u(rng);
  }
  ForceField f;
  op.compute(b.ps, 0.01, f);
  Vec2 sum = Vec2::Zero(), sum_d = Vec2::Zero();
  double mom = 0.0, mom_d = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    sum += f.force[i];
    sum_d += f.force_damp[i];
    const Vec2& p = b.ps.x[i];
    mom += p.x() * f.force[i].y() - p.y() * f.force[i].x() + f.torque[i];
    mom_d += p.x() * f.force_damp[i].y() - p.y() * f.force_damp[i].x() + f.torque_damp[i];
    scale += f.force[i].norm() * (1.0 + p.norm());
  }
  ASSERT_GT(scale, 0.0);
  EXPECT_LT(sum.norm() / scale, 1e-14);
  EXPECT_LT(std::abs(mom) / scale, 1e-14);
  EXPECT_LT(sum_d.norm() / scale, 1e-14);
  EXPECT_LT(std::abs(mom_d) / scale, 1e-14);
}

// The force and the spin torque are minus the gradient of strain_energy, for positions and
// rotations, at finite strain (random displacements of 3 % of l0 and rotations of 0.03).
TEST_P(DensityModeTest, ForceIsEnergyGradient) {
  Block b = make_block(LatticeType::kHexagonal, 10, 10);
  MpsElasticOperator op(b.ps, {ElasticConstants{1.2, 0.8}}, b.re, b.n0, PeriodicX{},
                        OperatorForm::kCorrected, GetParam());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    b.ps.x[i] = b.ps.x0[i] + Vec2(u(rng), u(rng));
    b.ps.theta[i] = u(rng);
  }
  ForceField f;
  op.compute(b.ps, 0.0, f);
  const double h = 1e-6;
  for (std::size_t i : {b.center, std::size_t{0}, b.ps.size() / 3}) {
    for (int c = 0; c < 3; ++c) {
      double& dof = c < 2 ? b.ps.x[i][c] : b.ps.theta[i];
      const double keep = dof;
      dof = keep + h;
      const double ep = op.strain_energy(b.ps);
      dof = keep - h;
      const double em = op.strain_energy(b.ps);
      dof = keep;
      const double grad = (ep - em) / (2 * h);
      const double force = c < 2 ? f.force[i][c] : f.torque[i];
      const double ref = std::max(1e-12, f.force[i].norm() + std::abs(f.torque[i]));
      EXPECT_NEAR(-grad, force, 1e-7 * ref) << "particle " << i << " dof " << c;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, DensityModeTest,
                         ::testing::Values(NumberDensity::kInterior, NumberDensity::kParticle));

// With per-particle n0 a surface particle's smoothed volumetric strain is exact for a
// uniform strain (the half neighbourhood's second moment is isotropic).
TEST(Operator, ParticleNumberDensityMakesSurfaceVolumetricStrainExact) {
  Block b = make_block(LatticeType::kHexagonal, 20, 20);
  MpsElasticOperator op(b.ps, {ElasticConstants{1.0, 1.0}}, b.re, b.n0, PeriodicX{},
                        OperatorForm::kCorrected, NumberDensity::kParticle);
  const double s = 1e-6;
  for (std::size_t i = 0; i < b.ps.size(); ++i) b.ps.x[i] = b.ps.x0[i] * (1.0 + s);
  ForceField f;
  op.compute(b.ps, 0.0, f);
  double ymax = 0;
  for (const auto& p : b.ps.x0) ymax = std::max(ymax, p.y());
  int checked = 0;
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    // Top row, away from the corners.
    if (std::abs(b.ps.x0[i].y() - ymax) > 1e-9 || std::abs(b.ps.x0[i].x()) > 4.0) continue;
    EXPECT_NEAR(f.vol_strain[i] / (2 * s), 1.0, 1e-5);
    ++checked;
  }
  EXPECT_GT(checked, 4);
}

// Uniform strain energy density equals 1/2 eps : C : eps for interior particles (the
// corrected operator's stress is Hooke's).
TEST(Operator, StrainEnergyDensityIsHookean) {
  Block b = make_block(LatticeType::kHexagonal, 40, 40);
  const ElasticConstants mat{1.7, 0.9};
  MpsElasticOperator op(b.ps, {mat}, b.re, b.n0, PeriodicX{});
  const double s = 1e-6, exx = 1.0 * s, eyy = 0.3 * s, exy = -0.6 * s;
  for (std::size_t i = 0; i < b.ps.size(); ++i) {
    const Vec2& p = b.ps.x0[i];
    b.ps.x[i] = p + Vec2(exx * p.x() + exy * p.y(), exy * p.x() + eyy * p.y());
  }
  std::vector<double> e;
  op.particle_strain_energy(b.ps, e);
  const double tr = exx + eyy;
  const double w_exact =
      0.5 * mat.lambda * tr * tr + mat.mu * (exx * exx + eyy * eyy + 2 * exy * exy);
  const std::size_t c = b.center;
  EXPECT_NEAR(e[c] / b.ps.volume[c] / w_exact, 1.0, 1e-5);
}

}  // namespace
}  // namespace embank::solver
