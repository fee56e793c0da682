#include "embank/geometry/lattice.h"

#include <cmath>
#include <set>
#include <utility>

#include <gtest/gtest.h>

namespace embank::geometry {
namespace {

TEST(Lattice, NearestNeighbourDistanceIsL0) {
  for (auto type : {LatticeType::kSquare, LatticeType::kHexagonal}) {
    const double l0 = 0.3;
    const auto a = site(type, l0, 4, 7);
    double dmin = 1e30;
    for (int dj = -2; dj <= 2; ++dj)
      for (int di = -2; di <= 2; ++di) {
        if (di == 0 && dj == 0) continue;
        const auto b = site(type, l0, 4 + di, 7 + dj);
        dmin = std::min(dmin, std::hypot(b.x - a.x, b.y - a.y));
      }
    EXPECT_NEAR(dmin, l0, 1e-14);
  }
}

TEST(Lattice, AlignedRectangleCountTimesAreaIsArea) {
  const double l0 = 0.25;
  const double dy = row_spacing(LatticeType::kHexagonal, l0);
  const double w = 40 * l0, h = 24 * dy;
  const auto s = sites_in_rectangle(LatticeType::kHexagonal, l0, 0.0, w, 0.0, h);
  EXPECT_EQ(s.size(), 40u * 24u);
  EXPECT_NEAR(static_cast<double>(s.size()) * site_area(LatticeType::kHexagonal, l0), w * h,
              1e-9);
}

TEST(Lattice, AdjacentRectanglesShareNoSiteAndLeaveNoGap) {
  const double l0 = 0.1;
  for (auto type : {LatticeType::kSquare, LatticeType::kHexagonal}) {
    const auto all = sites_in_rectangle(type, l0, -1.0, 1.0, -1.0, 1.0);
    const auto lo = sites_in_rectangle(type, l0, -1.0, 1.0, -1.0, 0.0);
    const auto hi = sites_in_rectangle(type, l0, -1.0, 1.0, 0.0, 1.0);
    // Split at x = 0, which hexagonal shifted rows hit exactly.
    const auto left = sites_in_rectangle(type, l0, -1.0, 0.0, -1.0, 1.0);
    const auto right = sites_in_rectangle(type, l0, 0.0, 1.0, -1.0, 1.0);
    EXPECT_EQ(lo.size() + hi.size(), all.size());
    EXPECT_EQ(left.size() + right.size(), all.size());
    std::set<std::pair<std::int64_t, std::int64_t>> seen;
    for (const auto& v : {left, right})
      for (const auto& p : v) EXPECT_TRUE(seen.insert({p.i, p.j}).second);
  }
}

TEST(Lattice, InteriorNumberDensityMatchesDirectSum) {
  // Hexagonal, re = 2.9 l0: shells at 1 (6), sqrt3 (6), 2 (6), sqrt7 (12) -> 30 neighbours.
  const double re = 2.9;
  const double expect = 6 * (re / 1 - 1) + 6 * (re / std::sqrt(3.0) - 1) + 6 * (re / 2 - 1) +
                        12 * (re / std::sqrt(7.0) - 1);
  EXPECT_NEAR(interior_number_density(LatticeType::kHexagonal, 1.0, re), expect, 1e-12);
  // Square: 1 (4), sqrt2 (4), 2 (4), sqrt5 (8), sqrt8 (4).
  const double sq = 4 * (re - 1) + 4 * (re / std::sqrt(2.0) - 1) + 4 * (re / 2 - 1) +
                    8 * (re / std::sqrt(5.0) - 1) + 4 * (re / std::sqrt(8.0) - 1);
  EXPECT_NEAR(interior_number_density(LatticeType::kSquare, 1.0, re), sq, 1e-12);
  // Scale invariance: n0 depends on re / l0 only.
  EXPECT_NEAR(interior_number_density(LatticeType::kSquare, 0.01, 0.029), sq, 1e-10);
}

}  // namespace
}  // namespace embank::geometry
