#include "embank/solver/drucker_prager.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace embank::solver {
namespace {

// validation.md item 6 at phi = 20 deg (the table's four-digit values).
TEST(DruckerPrager, FitsMatchTheTable) {
  const double c = 1.0;
  const auto outer = drucker_prager_fit(c, 20.0, 20.0, DpFit::kOuter);
  EXPECT_NEAR(outer.alpha, 0.1486, 5e-5);
  EXPECT_NEAR(outer.kappa, 1.2247, 5e-5);
  const auto inner = drucker_prager_fit(c, 20.0, 20.0, DpFit::kInner);
  EXPECT_NEAR(inner.alpha, 0.1182, 5e-5);
  EXPECT_NEAR(inner.kappa, 0.9740, 5e-5);
  const auto ps = drucker_prager_fit(c, 20.0, 20.0, DpFit::kPlaneStrain);
  EXPECT_NEAR(ps.alpha, 0.1118, 5e-5);
  EXPECT_NEAR(ps.kappa, 0.9219, 5e-5);
}

// The general plane-strain match reduces to both closed forms of the table.
TEST(DruckerPrager, PlaneStrainFitReducesToItsSpecialCases) {
  const double deg = M_PI / 180.0;
  for (double phi : {5.0, 20.0, 35.0, 45.0}) {
    const double t = std::tan(phi * deg);
    const auto assoc = drucker_prager_fit(2.0, phi, phi, DpFit::kPlaneStrain);
    EXPECT_NEAR(assoc.alpha, t / std::sqrt(9 + 12 * t * t), 1e-14);
    EXPECT_NEAR(assoc.kappa, 3 * 2.0 / std::sqrt(9 + 12 * t * t), 1e-13);
    EXPECT_NEAR(assoc.beta, assoc.alpha, 1e-14);
    const auto nondil = drucker_prager_fit(2.0, phi, 0.0, DpFit::kPlaneStrain);
    EXPECT_NEAR(nondil.alpha, std::sin(phi * deg) / 3, 1e-14);
    EXPECT_NEAR(nondil.kappa, 2.0 * std::cos(phi * deg), 1e-13);
    EXPECT_EQ(nondil.beta, 0.0);
  }
}

// After a return the stress is on the surface: f <= 1e-10 (kappa + alpha |I1| + sqrt J2).
TEST(DruckerPrager, ReturnLandsOnTheSurface) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-5e5, 5e5);
  const double k = 5e7, g = 2e7;
  int plastic = 0, apex = 0;
  for (const auto& p : {drucker_prager_fit(1e4, 30, 0, DpFit::kPlaneStrain),
                        drucker_prager_fit(1e4, 30, 30, DpFit::kPlaneStrain),
                        drucker_prager_fit(0.0, 35, 10, DpFit::kOuter),
                        drucker_prager_fit(2e4, 0, 0, DpFit::kInner)}) {
    for (int n = 0; n < 2000; ++n) {
      Stress4<double> t{u(rng), u(rng), u(rng), u(rng)};
      const auto r = dp_return_map(t, k, g, p);
      const auto& s = r.stress;
      const double i1 = s.xx + s.yy + s.zz;
      const double f = dp_yield_function(s, p);
      const double scale = p.kappa + p.alpha * std::abs(i1) + std::sqrt(std::max(0.0, f + p.kappa - p.alpha * i1));
      if (r.plastic) {
        ++plastic;
        apex += r.apex;
        EXPECT_LE(std::abs(f), 1e-10 * scale);
      } else {
        EXPECT_LE(f, 0.0);
      }
    }
  }
  EXPECT_GT(plastic, 1000);
  EXPECT_GT(apex, 10);
}

// Non-associated psi = 0: the return keeps I1 (no dilatancy); associated psi = phi moves I1.
TEST(DruckerPrager, DilatancyControlsTheVolumetricReturn) {
  const double k = 5e7, g = 2e7;
  const Stress4<double> t{-1e5, -4e5, 2e5, -2e5};
  const auto p0 = drucker_prager_fit(1e4, 30, 0, DpFit::kPlaneStrain);
  const auto r0 = dp_return_map(t, k, g, p0);
  ASSERT_TRUE(r0.plastic);
  EXPECT_NEAR(r0.stress.xx + r0.stress.yy + r0.stress.zz, t.xx + t.yy + t.zz, 1e-6);
  const auto p1 = drucker_prager_fit(1e4, 30, 30, DpFit::kPlaneStrain);
  const auto r1 = dp_return_map(t, k, g, p1);
  ASSERT_TRUE(r1.plastic);
  EXPECT_LT(r1.stress.xx + r1.stress.yy + r1.stress.zz, t.xx + t.yy + t.zz);
}

}  // namespace
}  // namespace embank::solver
