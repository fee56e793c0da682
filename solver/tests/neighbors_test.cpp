#include "embank/solver/neighbors.h"

#include <random>

#include <gtest/gtest.h>

namespace embank::solver {
namespace {

void expect_same(const NeighborRows& a, const NeighborRows& b) {
  ASSERT_EQ(a.offset, b.offset);
  ASSERT_EQ(a.index, b.index);
}

TEST(Neighbors, CellListMatchesBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-3.0, 7.0), uy(0.0, 4.0);
  std::vector<Vec2> pos(900);
  for (auto& p : pos) p = Vec2(ux(rng), uy(rng));
  for (double r : {0.2, 0.55, 1.3}) {
    expect_same(find_neighbors(pos, r, PeriodicX{}), find_neighbors_brute_force(pos, r, PeriodicX{}));
  }
}

TEST(Neighbors, PeriodicMatchesBruteForce) {
  std::mt19937_64 rng(5);
  const PeriodicX per{true, -3.0, 10.0};
  std::uniform_real_distribution<double> ux(-3.0, 7.0), uy(0.0, 4.0);
  std::vector<Vec2> pos(700);
  for (auto& p : pos) p = Vec2(ux(rng), uy(rng));
  // 1.3: several cells; 3.9: a period of only two cells, which must not visit twice.
  for (double r : {0.3, 1.3, 3.9}) {
    expect_same(find_neighbors(pos, r, per), find_neighbors_brute_force(pos, r, per));
  }
}

TEST(Neighbors, EmptyAndSingle) {
  EXPECT_EQ(find_neighbors({}, 1.0, PeriodicX{}).offset.size(), 1u);
  const auto one = find_neighbors({Vec2(1, 2)}, 1.0, PeriodicX{});
  EXPECT_EQ(one.offset.size(), 2u);
  EXPECT_TRUE(one.index.empty());
}

}  // namespace
}  // namespace embank::solver
