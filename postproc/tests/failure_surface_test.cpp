// The failure-surface analysis on synthetic particle states of known mechanism.
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "embank/postproc/failure_surface.h"

using namespace embank;
using namespace embank::postproc;

namespace {

/// Hexagonal lattice sites of spacing l0 inside the 2:1 slope of Griffiths and Lane (crest
/// x in [-6, 6] at y = 10, toe at (26, 0), base y = 0), with a row of wall particles below.
ParticleState slope(double l0) {
  ParticleState s;
  const double dy = std::sqrt(3.0) / 2.0 * l0;
  for (int j = -2; j * dy < 10.0; ++j) {
    const double y = (j + 0.5) * dy;
    for (int i = 0;; ++i) {
      const double x = -6.0 + (i + 0.5 * (j & 1)) * l0;
      if (x > 26.0) break;
      const bool soil = y > 0.0 && y < 10.0 && y <= 10.0 - std::max(0.0, x - 6.0) / 2.0;
      const bool wall = y < 0.0;
      if (!soil && !wall) continue;
      s.x0.push_back({x, y});
      s.kind.push_back(soil ? 0 : 1);
      s.volume.push_back(dy * l0);
    }
  }
  s.displacement.assign(s.x0.size(), {0.0, 0.0});
  return s;
}

}  // namespace

TEST(FailureSurface, CircleFitIsExactOnACircle) {
  std::vector<Vec2d> p;
  for (int k = 0; k < 12; ++k) {
    const double a = -2.5 + 0.1 * k;  // an arc of 66 deg
    p.push_back({3.0 + 7.0 * std::cos(a), -2.0 + 7.0 * std::sin(a)});
  }
  const CircleFit f = fit_circle(p);
  ASSERT_TRUE(f.valid) << f.message;
  EXPECT_NEAR(f.xc, 3.0, 1e-8);
  EXPECT_NEAR(f.yc, -2.0, 1e-8);
  EXPECT_NEAR(f.r, 7.0, 1e-8);
  EXPECT_LT(f.max_residual, 1e-8);
  const CircleFit line = fit_circle({{0.0, 0.0}, {1.0, 1.0}, {2.0, 2.0}, {3.0, 3.0}});
  EXPECT_FALSE(line.valid);
}

TEST(FailureSurface, RecoversASyntheticShearBand) {
  // A band of plastic strain exp(-(d / 0.5 m)^2) about the circle (16, 22), R = 20 (entry
  // on the crest at x = 0, lowest point 2 m above the base), plus seeded noise; the mass
  // above it rotated rigidly by 0.02 rad about the centre.
  const double xc = 16.0, yc = 22.0, r = 20.0, l0 = 0.25;
  ParticleState s = slope(l0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> noise(0.0, 0.02);
  s.plastic_strain.assign(s.x0.size(), 0.0);
  double inside_area = 0.0;
  for (std::size_t i = 0; i < s.x0.size(); ++i) {
    if (s.kind[i] != 0) continue;
    const double dx = s.x0[i][0] - xc, dy = s.x0[i][1] - yc;
    const double d = std::hypot(dx, dy) - r;
    s.plastic_strain[i] = 0.2 * std::exp(-(d / 0.5) * (d / 0.5)) + noise(rng) * 0.2 * 0.1;
    if (d < 0.0) {  // inside the circle: the sliding mass
      const double th = 0.02;
      s.displacement[i] = {std::cos(th) * dx - std::sin(th) * dy - dx, std::sin(th) * dx + std::cos(th) * dy - dy};
      inside_area += s.volume[i];
    }
  }
  const FailureSurface f = failure_surface(s);
  ASSERT_TRUE(f.circle.valid) << f.circle.message;
  std::printf("fit: xc %.3f yc %.3f r %.3f (of 16, 22, 20), %d points, rms %.3f m, area %.2f of %.2f m2\n",
              f.circle.xc, f.circle.yc, f.circle.r, f.circle.points, f.circle.rms_residual,
              f.circle.sliding_area, inside_area);
  EXPECT_NEAR(f.circle.xc, xc, 0.02 * std::hypot(xc, yc));
  EXPECT_NEAR(f.circle.yc, yc, 0.02 * std::hypot(xc, yc));
  EXPECT_NEAR(f.circle.r, r, 0.02 * r);
  EXPECT_GE(f.circle.points, 20);
  ASSERT_TRUE(f.circle.has_entry_exit);
  EXPECT_NEAR(f.circle.entry[0], 0.0, 0.5);  // on the crest
  EXPECT_NEAR(f.circle.entry[1], 10.0, 0.3);
  EXPECT_GT(f.circle.exit[0], 6.0);          // on the slope face
  EXPECT_GT(f.circle.depth, 5.0);
  EXPECT_NEAR(f.circle.sliding_area, inside_area, 0.05 * inside_area);
  // Moving mass: every particle inside the circle farther than 0.5 m from the centre moves
  // more than 1 cm (0.02 rad x distance); none outside.
  EXPECT_NEAR(f.moving_area, inside_area, 0.01 * inside_area);
}

TEST(FailureSurface, WithoutPlasticStrainOnlyTheMovingMass) {
  ParticleState s = slope(0.5);
  for (std::size_t i = 0; i < s.x0.size(); ++i)
    if (s.kind[i] == 0 && s.x0[i][0] > 10.0) s.displacement[i] = {0.05, 0.0};
  const FailureSurface f = failure_surface(s);
  EXPECT_FALSE(f.has_plastic_strain);
  EXPECT_FALSE(f.circle.valid);
  EXPECT_FALSE(f.circle.message.empty());
  std::size_t expected = 0;
  for (std::size_t i = 0; i < s.x0.size(); ++i) expected += s.kind[i] == 0 && s.x0[i][0] > 10.0;
  EXPECT_EQ(f.moving_count, expected);
}
