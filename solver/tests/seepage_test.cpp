// Steady seepage (seepage.h) on structured meshes against closed forms, and the pore
// pressure of scenes (water.h).
#include <gtest/gtest.h>

#include <cmath>

#include "embank/core/scene.h"
#include "embank/solver/seepage.h"
#include "embank/solver/water.h"

namespace embank::water {
namespace {

SeepageProblem rectangle(double L, double H, int nx, int ny, double k) {
  return rectangle_problem(0.0, L, 0.0, H, nx, ny, k);
}

TEST(Seepage, ConfinedStripIsLinear) {
  // Heads 3 and 1 at the ends of a 10 m strip: q = k (h1 - h2) T / L exactly.
  SeepageProblem p = rectangle(10.0, 2.0, 20, 4, 1e-5);
  p.unconfined = false;
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    if (p.nodes[i][0] == 0.0) { p.condition[i] = NodeCondition::kHead; p.head[i] = 3.0; }
    if (p.nodes[i][0] == 10.0) { p.condition[i] = NodeCondition::kHead; p.head[i] = 1.0; }
  }
  const SeepageSolution s = solve_seepage(p);
  ASSERT_TRUE(s.converged);
  EXPECT_NEAR(s.inflow, 1e-5 * 2.0 * 2.0 / 10.0, 1e-15);
  EXPECT_NEAR(s.outflow, s.inflow, 1e-15);
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    EXPECT_NEAR(s.head[i], 3.0 - 0.2 * p.nodes[i][0], 1e-10);
  }
}

/// A rectangular dam L long on an impervious base: water h1 on the left face, h2 on the
/// right, a seepage face above h2. The discharge is Dupuit's q = k (h1^2 - h2^2) / (2 L),
/// exact for it (Charny 1951).
double dam_discharge(int per_metre) {
  const double L = 10.0, H = 12.0, h1 = 10.0, h2 = 2.0, k = 1e-5;
  SeepageProblem p = rectangle(L, H, static_cast<int>(L) * per_metre, static_cast<int>(H) * per_metre, k);
  for (std::size_t i = 0; i < p.nodes.size(); ++i) {
    const double x = p.nodes[i][0], y = p.nodes[i][1];
    if (x == 0.0 && y <= h1) { p.condition[i] = NodeCondition::kHead; p.head[i] = h1; }
    else if (x == L && y <= h2) { p.condition[i] = NodeCondition::kHead; p.head[i] = h2; }
    else if (x == 0.0 || x == L || y == H) p.condition[i] = NodeCondition::kSeepage;
  }
  const SeepageSolution s = solve_seepage(p);
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.outflow, s.inflow, 1e-12 * s.inflow);
  return s.inflow / k;
}

TEST(Seepage, RectangularDamMatchesDupuitCharny) {
  const double exact = (100.0 - 4.0) / 20.0;
  const double coarse = dam_discharge(2), fine = dam_discharge(4);
  EXPECT_NEAR(coarse, exact, 0.02 * exact);
  EXPECT_NEAR(fine, exact, 0.01 * exact);
  EXPECT_LT(std::abs(fine - exact), std::abs(coarse - exact));
}

TEST(Seepage, RejectsAProblemWithoutAHead) {
  SeepageProblem p = rectangle(1.0, 1.0, 2, 2, 1e-5);
  EXPECT_THROW(solve_seepage(p), std::invalid_argument);
}

TEST(PoreGrid, BilinearValueAndGradient) {
  PoreGrid g;
  g.x0 = 0.0; g.y0 = 0.0; g.spacing = 0.5; g.nx = 3; g.ny = 3;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) g.u.push_back(100.0 * (1.0 - 0.5 * j) + 10.0 * 0.5 * i);
  EXPECT_NEAR(g.value(0.3, 0.7), 100.0 * (1 - 0.7) + 10.0 * 0.3, 1e-12);
  const Vec2d d = g.gradient(0.3, 0.7);
  EXPECT_NEAR(d[0], 10.0, 1e-12);
  EXPECT_NEAR(d[1], -100.0, 1e-12);
  EXPECT_EQ(g.value(2.0, 0.0), 0.0);
  // Periodic in x (a laterally periodic domain of width 1): a position left of x0 reads
  // its image inside, not 0 (a particle that crossed x_min kept its buoyancy).
  g.period = 1.0;
  EXPECT_NEAR(g.value(-0.2, 0.7), g.value(0.8, 0.7), 1e-12);
  EXPECT_NEAR(g.value(1.3, 0.7), g.value(0.3, 0.7), 1e-12);
  EXPECT_NEAR(g.gradient(-1e-9, 0.7)[1], -100.0, 1e-9);
  EXPECT_NEAR(g.gradient(-1e-9, 0.7)[0], 10.0, 1e-9);
}

TEST(Water, PhreaticPressureIsHydrostaticWithOptionalCorrection) {
  WaterSpec w;
  w.model = PorePressureModel::kPhreatic;
  w.phreatic_line = {{0.0, 4.0}, {10.0, 0.0}};
  const double gw = 9810.0;
  EXPECT_NEAR(phreatic_pressure(w, gw, 5.0, 0.0), gw * 2.0, 1e-9);
  EXPECT_NEAR(phreatic_pressure(w, gw, -5.0, 1.0), gw * 3.0, 1e-9);
  EXPECT_EQ(phreatic_pressure(w, gw, 5.0, 3.0), 0.0);
  w.slope_correction = true;
  EXPECT_NEAR(phreatic_pressure(w, gw, 5.0, 0.0), gw * 2.0 / (1.0 + 0.16), 1e-9);
}

/// The rectangular dam of RectangularDamMatchesDupuitCharny as a section scene.
Scene dam_scene() {
  Scene s;
  s.source = "dam";
  s.lattice.l0 = 0.5;
  MaterialSpec m;
  m.name = "fill";
  m.youngs_modulus = 1e7;
  m.poisson_ratio = 0.3;
  m.density = 2000.0;
  m.permeability = 1e-5;
  s.materials.push_back(m);
  s.domain = {-6.0, 6.0, -1.0, 13.0, false};
  s.geometry.source = GeometrySource::kSection;
  s.geometry.section.crest_width = 10.0;
  s.geometry.section.height = 12.0;
  s.geometry.section.material = "fill";
  s.water.model = PorePressureModel::kSeepage;
  s.water.river_level = 10.0;
  s.water.land_level = 2.0;
  return s;
}

// The scene path (gmsh mesh, boundary conditions from the curve groups) gives Dupuit's
// discharge, and the grid holds the heads: hydrostatic under the river on its face.
TEST(Water, SectionSeepageAndItsGrid) {
  Scene s = dam_scene();
  const auto r = resolve_water(s);
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->discharge / 1e-5, 4.8, 0.01 * 4.8);
  EXPECT_NEAR(r->outflow, r->discharge, 1e-9 * r->discharge);
  ASSERT_FALSE(s.water.pore.empty());
  // On the river face (x = -5) below the river: u = gamma_w (10 - y).
  EXPECT_NEAR(s.water.pore.value(-5.0, 4.0), 9810.0 * 6.0, 0.02 * 9810.0 * 6.0);
  // Above the phreatic surface near the land face: dry.
  EXPECT_EQ(s.water.pore.value(4.5, 9.0), 0.0);
}

// A stage with a river level of its own gets the steady seepage of that level.
TEST(Water, StageLevelsGetTheirOwnSeepage) {
  Scene s = dam_scene();
  StageSpec geo;
  geo.type = StageType::kGeostatic;
  geo.name = "geostatic";
  StageSpec low;
  low.type = StageType::kSettle;
  low.name = "settle";
  low.duration = 1.0;
  low.river_level = 6.0;
  s.stages = {geo, low};
  resolve_water(s);
  EXPECT_TRUE(s.stages[0].pore.empty());
  ASSERT_FALSE(s.stages[1].pore.empty());
  EXPECT_NEAR(s.stages[1].pore.value(-5.0, 4.0), 9810.0 * 2.0, 0.02 * 9810.0 * 2.0);
  EXPECT_LT(s.stages[1].pore.value(0.0, 2.0), s.water.pore.value(0.0, 2.0));
}

}  // namespace
}  // namespace embank::water
