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

/// Hexagonal lattice sites of spacing l0 for x in [x_left, x_right]: soil where
/// 0 < y < 10 and y <= 10 - max(0, surface_offset(x) - 6) / 2 (a 2:1 slope from a crest at
/// y = 10), and a row of wall particles below y = 0.
template <class Offset>
ParticleState section_sites(double l0, double x_left, double x_right, Offset surface_offset) {
  ParticleState s;
  const double dy = std::sqrt(3.0) / 2.0 * l0;
  for (int j = -2; j * dy < 10.0; ++j) {
    const double y = (j + 0.5) * dy;
    for (int i = 0;; ++i) {
      const double x = x_left + (i + 0.5 * (j & 1)) * l0;
      if (x > x_right) break;
      const bool soil = y > 0.0 && y < 10.0 && y <= 10.0 - std::max(0.0, surface_offset(x) - 6.0) / 2.0;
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

/// The 2:1 slope of Griffiths and Lane: crest x in [-6, 6] at y = 10, toe at (26, 0).
ParticleState slope(double l0) {
  return section_sites(l0, -6.0, 26.0, [](double x) { return x; });
}

/// The same slope on both sides: crest x in [-6, 6] at y = 10, toes at (-26, 0) and (26, 0).
ParticleState levee(double l0) {
  ParticleState s = section_sites(l0, -26.0, 26.0, [](double x) { return std::abs(x); });
  s.plastic_strain.assign(s.x0.size(), 0.0);
  return s;
}

/// Adds a band of plastic strain e_max exp(-(d / 0.5 m)^2) about the circle (xc, yc, r),
/// d the distance from it, where `where(x, y)` holds.
template <class Where>
void add_band(ParticleState& s, double xc, double yc, double r, double e_max, Where where) {
  for (std::size_t i = 0; i < s.x0.size(); ++i) {
    if (s.kind[i] != 0 || !where(s.x0[i][0], s.x0[i][1])) continue;
    const double d = std::hypot(s.x0[i][0] - xc, s.x0[i][1] - yc) - r;
    s.plastic_strain[i] = std::max(s.plastic_strain[i], e_max * std::exp(-(d / 0.5) * (d / 0.5)));
  }
}

std::size_t bands(const FailureSurface& f) {
  std::size_t n = 0;
  for (const PlasticZone& z : f.zones) n += z.band;
  return n;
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
  ASSERT_EQ(f.zones.size(), 1u) << f.summary;
  EXPECT_EQ(f.mechanisms, 1u);
  const PlasticZone& z = f.zones.front();
  ASSERT_TRUE(z.circle.valid) << z.description;
  EXPECT_EQ(f.circle_mechanism(), &z);
  EXPECT_EQ(f.circle_mechanism(+1), &z);  // entry on the crest, exit on the right slope
  EXPECT_EQ(f.circle_mechanism(-1), nullptr);
  const CircleFit& c = z.circle;
  std::printf("fit: xc %.3f yc %.3f r %.3f (of 16, 22, 20), %d points, rms %.3f m, area %.2f of %.2f m2, "
              "coverage %.2f\n%s\n",
              c.xc, c.yc, c.r, c.points, c.rms_residual, c.sliding_area, inside_area, z.arc_coverage,
              f.summary.c_str());
  EXPECT_NEAR(c.xc, xc, 0.02 * std::hypot(xc, yc));
  EXPECT_NEAR(c.yc, yc, 0.02 * std::hypot(xc, yc));
  EXPECT_NEAR(c.r, r, 0.02 * r);
  EXPECT_GE(c.points, 20);
  ASSERT_TRUE(c.has_entry_exit);
  EXPECT_NEAR(c.entry[0], 0.0, 0.5);  // on the crest
  EXPECT_NEAR(c.entry[1], 10.0, 0.3);
  EXPECT_GT(c.exit[0], 6.0);          // on the slope face
  EXPECT_GT(c.depth, 5.0);
  EXPECT_GT(z.arc_coverage, 0.9);
  EXPECT_EQ(z.side, "crest");         // from the crest's centre onto the slope
  EXPECT_NEAR(c.sliding_area, inside_area, 0.05 * inside_area);
  // Moving mass: every particle inside the circle farther than 0.5 m from the centre moves
  // more than 1 cm (0.02 rad x distance); none outside.
  EXPECT_NEAR(f.moving_area, inside_area, 0.01 * inside_area);
}

TEST(FailureSurface, EachSlopeIsItsOwnMechanism) {
  // Two mirrored slip circles, one through each slope (entry on the crest shoulder, exit on
  // the lower slope), apart from each other: two mechanisms, one per side, each with its
  // own circle; one circle across the crest through both would be wrong.
  ParticleState s = levee(0.25);
  add_band(s, 15.0, 18.0, 14.0, 0.2, [](double x, double) { return x > 0.0; });
  add_band(s, -15.0, 18.0, 14.0, 0.15, [](double x, double) { return x < 0.0; });
  const FailureSurface f = failure_surface(s);
  std::printf("%s\n", f.summary.c_str());
  ASSERT_EQ(bands(f), 2u) << f.summary;
  EXPECT_EQ(f.mechanisms, 2u);
  EXPECT_NEAR(f.crest_x, 0.0, 0.3);
  // The zones are cut at half the largest strain (0.1), so the weaker left band (0.15 at
  // its centre) is thinner, and still a band.
  const PlasticZone* right = nullptr;
  const PlasticZone* left = nullptr;
  for (const PlasticZone& z : f.zones) (z.side == "right" ? right : left) = &z;
  ASSERT_TRUE(right && left);
  EXPECT_EQ(left->side, "left");
  for (const PlasticZone* z : {right, left}) {
    ASSERT_TRUE(z->circle.valid) << z->description;
    EXPECT_NEAR(std::abs(z->circle.xc), 15.0, 0.5);
    EXPECT_NEAR(z->circle.yc, 18.0, 0.5);
    EXPECT_NEAR(z->circle.r, 14.0, 0.5);
  }
  EXPECT_GT(right->circle.xc, 0.0);
  EXPECT_LT(left->circle.xc, 0.0);
  EXPECT_EQ(f.circle_mechanism(+1), right);
  EXPECT_EQ(f.circle_mechanism(-1), left);
}

TEST(FailureSurface, BlobsAreNoMechanism) {
  // Two round zones of yielding under the shoulders: plastic strain, but no band.
  ParticleState s = levee(0.25);
  for (std::size_t i = 0; i < s.x0.size(); ++i) {
    if (s.kind[i] != 0) continue;
    for (double xc : {-7.0, 7.0}) {
      const double d = std::hypot(s.x0[i][0] - xc, s.x0[i][1] - 7.5);
      s.plastic_strain[i] = std::max(s.plastic_strain[i], 0.05 * std::exp(-(d / 1.0) * (d / 1.0)));
    }
  }
  const FailureSurface f = failure_surface(s);
  std::printf("%s\n", f.summary.c_str());
  EXPECT_EQ(f.zones.size(), 2u);
  EXPECT_EQ(f.mechanisms, 0u);
  EXPECT_EQ(f.circle_mechanism(), nullptr);
  EXPECT_EQ(f.summary.rfind("no slip mechanism", 0), 0u) << f.summary;
  for (const PlasticZone& z : f.zones) {
    EXPECT_FALSE(z.band);
    EXPECT_FALSE(z.circle.valid);
  }
}

TEST(FailureSurface, AShortBandIsNotExtendedIntoACircle) {
  // A straight band 4 m long inside the right slope, parallel to the face 2 m below it:
  // a slip mechanism, but the circle a fit would draw through it reaches the ground far
  // beyond the band (or not at all), so no circle is reported.
  ParticleState s = levee(0.25);
  const double nx = 1.0 / std::sqrt(5.0), ny = 2.0 / std::sqrt(5.0);  // the face's outward normal
  for (std::size_t i = 0; i < s.x0.size(); ++i) {
    if (s.kind[i] != 0) continue;
    const double x = s.x0[i][0], y = s.x0[i][1];
    const double depth = (10.0 - (x - 6.0) / 2.0 - y) * ny;  // normal distance below the face
    const double along = (x - 16.0) * ny - (y - 5.0) * nx;
    if (std::abs(along) < 2.0) s.plastic_strain[i] = 0.1 * std::exp(-((depth - 2.0) / 0.4) * ((depth - 2.0) / 0.4));
  }
  const FailureSurface f = failure_surface(s);
  std::printf("%s\n", f.summary.c_str());
  ASSERT_EQ(f.zones.size(), 1u) << f.summary;
  EXPECT_TRUE(f.zones.front().band) << f.zones.front().description;
  EXPECT_EQ(f.zones.front().side, "right");
  EXPECT_FALSE(f.zones.front().circle.valid) << f.zones.front().description;
  EXPECT_EQ(f.circle_mechanism(), nullptr);
}

TEST(FailureSurface, WithoutPlasticStrainOnlyTheMovingMass) {
  ParticleState s = slope(0.5);
  for (std::size_t i = 0; i < s.x0.size(); ++i)
    if (s.kind[i] == 0 && s.x0[i][0] > 10.0) s.displacement[i] = {0.05, 0.0};
  const FailureSurface f = failure_surface(s);
  EXPECT_FALSE(f.has_plastic_strain);
  EXPECT_TRUE(f.zones.empty());
  EXPECT_EQ(f.summary, "the results hold no plastic_strain field: no slip mechanism");
  std::size_t expected = 0;
  for (std::size_t i = 0; i < s.x0.size(); ++i) expected += s.kind[i] == 0 && s.x0[i][0] > 10.0;
  EXPECT_EQ(f.moving_count, expected);
}
