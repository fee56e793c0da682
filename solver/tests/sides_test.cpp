// Lateral sides on soil particles (docs/boundaries.md): roller, dashpot and
// free_field. Rectangles scenes set geometry.left/right in code.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "embank/solver/simulation.h"
#include "test_scenes.h"

namespace embank::solver {
namespace {

constexpr double kE = 2e7, kNu = 0.3, kRho = 1800.0;

/// A linear-elastic layer [x_lo, x_hi] x [0, h] on a base wall, sides of type `side`.
Scene layer(double l0, double x_lo, double x_hi, double h, SideBoundary side, const MotionSpec& motion) {
  Scene s;
  s.lattice.l0 = l0;
  MaterialSpec m;
  m.name = "soil";
  m.model = "linear_elastic";
  m.youngs_modulus = kE;
  m.poisson_ratio = kNu;
  m.density = kRho;
  s.materials.push_back(m);
  s.domain = {x_lo - 10.0, x_hi + 10.0, -10.0, h + 10.0, false};
  BodySpec b;
  b.name = "layer";
  b.material = "soil";
  b.x_min = x_lo;
  b.x_max = x_hi;
  b.y_min = 0.0;
  b.y_max = h;
  s.bodies.push_back(b);
  WallSpec w;
  w.name = "base";
  w.material = "soil";
  w.x_min = x_lo;
  w.x_max = x_hi;
  w.y_min = -4.0 * l0;
  w.y_max = 0.0;
  w.motion = motion;
  s.walls.push_back(w);
  s.geometry.left.type = side;
  s.geometry.right.type = side;
  return s;
}

/// The shared stage with this file's geostatic kinetic tolerance.
StageSpec stage(StageType type, double duration) {
  StageSpec st = testing::stage(type, duration);
  st.kinetic_tolerance = 1e-9;
  return st;
}

/// Geostatic K0 column: vertical stress and K0 ratio away from the sides (the particle
/// stress within re of a free face is the operator's one-sided estimate), lateral
/// displacement, and the settlement of each row's end particles against its middle (a
/// side that carried shear would hold its end particles up).
struct K0Check {
  double syy_err = 0.0;   ///< max |sigma_yy - analytic| / (rho g H), interior
  double k0 = 0.0;        ///< mean sigma_xx / sigma_yy, interior
  double k0_spread = 0.0; ///< max |sigma_xx / sigma_yy - k0|, interior
  double ux_max = 0.0;    ///< max |u_x| / max |u_y| over all soil particles
  double side_drag = 0.0; ///< max over rows |u_y(end) - u_y(middle)| / max |u_y|
};

K0Check k0_column(SideBoundary side, bool bonded_walls = false) {
  const double l0 = 0.25, h = 4.0, half = 1.5;
  Scene s = layer(l0, -half, half, h, side, MotionSpec{});
  s.physics.gravity = {0.0, -9.81};
  if (bonded_walls) {
    // Fixed walls bonded to the soil on both sides: the sides carry shear.
    for (const double sign : {-1.0, 1.0}) {
      WallSpec w = s.walls[0];
      w.name = sign < 0 ? "left" : "right";
      w.x_min = sign < 0 ? -half - 4.0 * l0 : half;
      w.x_max = sign < 0 ? -half : half + 4.0 * l0;
      w.y_max = h;
      s.walls.push_back(w);
    }
  }
  Simulation sim(s);
  const StageResult r = sim.run_stage(stage(StageType::kGeostatic, 0.0), nullptr);
  EXPECT_TRUE(r.converged) << "force ratio " << r.force_ratio;
  SnapshotFields f;
  sim.snapshot_fields(f);
  const ParticleSet& ps = sim.particles();
  double y_top = -1e9, x_lo = 1e9, x_hi = -1e9, uy_max = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.is_soil(i)) continue;
    y_top = std::max(y_top, ps.x0[i].y());
    x_lo = std::min(x_lo, ps.x0[i].x());
    x_hi = std::max(x_hi, ps.x0[i].x());
    uy_max = std::max(uy_max, std::abs(ps.x[i].y() - ps.x0[i].y()));
  }
  const double dy = 0.5 * std::sqrt(3.0) * l0;
  const double surface = y_top + 0.5 * dy;  // each row carries dy of soil
  const double scale = kRho * 9.81 * h;
  const double re = s.lattice.re_ratio * l0;
  K0Check c;
  std::vector<double> ratios;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.is_soil(i)) continue;
    c.ux_max = std::max(c.ux_max, std::abs(ps.x[i].x() - ps.x0[i].x()) / uy_max);
    const double x = ps.x0[i].x(), y = ps.x0[i].y();
    // Row ends against the particle of the same row nearest the middle.
    if (x < x_lo + 0.75 * l0 || x > x_hi - 0.75 * l0) {
      std::size_t mid = i;
      for (std::size_t j = 0; j < ps.size(); ++j) {
        if (ps.is_soil(j) && std::abs(ps.x0[j].y() - y) < 1e-9 && std::abs(ps.x0[j].x()) < std::abs(ps.x0[mid].x())) mid = j;
      }
      const double dend = ps.x[i].y() - ps.x0[i].y(), dmid = ps.x[mid].y() - ps.x0[mid].y();
      c.side_drag = std::max(c.side_drag, std::abs(dend - dmid) / uy_max);
    }
    if (y < re || y > y_top - re || x < x_lo + re || x > x_hi - re) continue;
    const double sxx = f.stress[4 * i], syy = f.stress[4 * i + 1];
    c.syy_err = std::max(c.syy_err, std::abs(syy + kRho * 9.81 * (surface - y)) / scale);
    ratios.push_back(sxx / syy);
  }
  for (double k : ratios) c.k0 += k / static_cast<double>(ratios.size());
  for (double k : ratios) c.k0_spread = std::max(c.k0_spread, std::abs(k - c.k0));
  return c;
}

TEST(Sides, RollerColumnUnderGravityHasTheK0StressAndNoSideShear) {
  const K0Check roller = k0_column(SideBoundary::kRoller);
  const K0Check free = k0_column(SideBoundary::kFree);
  const K0Check walls = k0_column(SideBoundary::kFree, true);
  std::printf("roller: syy %.4f k0 %.4f (spread %.4f) ux %.2e drag %.4f; free: syy %.4f k0 %.4f (spread %.4f) ux %.2e drag %.4f\n",
              roller.syy_err, roller.k0, roller.k0_spread, roller.ux_max, roller.side_drag, free.syy_err, free.k0,
              free.k0_spread, free.ux_max, free.side_drag);
  std::printf("bonded fixed walls: drag %.4f\n", walls.side_drag);
  // sigma_yy = rho g (H - y) within 2 % of rho g H; sigma_xx / sigma_yy uniform and near
  // nu / (1 - nu) = 0.4286 (the lattice's own value is 0.447: its plane-strain Poisson
  // ratio differs slightly from the material's).
  EXPECT_LT(roller.syy_err, 0.02);
  EXPECT_NEAR(roller.k0, kNu / (1.0 - kNu), 0.05 * kNu / (1.0 - kNu));
  EXPECT_LT(roller.k0_spread, 0.01);
  EXPECT_LT(roller.ux_max, 0.01);
  // The row ends settle with the middle (within 3 % of the settlement: the one-sided
  // operator at the face); bonded walls hold them up.
  EXPECT_LT(roller.side_drag, 0.03);
  EXPECT_GT(walls.side_drag, 0.3);
  // Free sides let the column spread: not K0, and sideways displacement.
  EXPECT_GT(free.k0_spread, 0.1);
  EXPECT_GT(free.ux_max, 0.1);
}

TEST(Sides, DashpotSidesDoNotCreepAfterTheGeostaticStage) {
  // Dashpot sides are rollers under gravity; then they keep the rollers' K0 reaction, so
  // with no input the side stays where the geostatic stage left it.
  Scene s = layer(0.25, -1.5, 1.5, 4.0, SideBoundary::kDashpot, MotionSpec{});
  s.physics.gravity = {0.0, -9.81};
  Simulation sim(s);
  EXPECT_GT(sim.side_particle_count(), 0u);
  EXPECT_TRUE(sim.run_stage(stage(StageType::kGeostatic, 0.0), nullptr).converged);
  sim.run_stage(stage(StageType::kDynamic, 1.0), nullptr);
  const ParticleSet& ps = sim.particles();
  double ux = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.is_soil(i)) ux = std::max(ux, std::abs(ps.x[i].x() - ps.x_ref[i].x()));
  EXPECT_LT(ux, 1e-6) << "max |u_x| after 1 s with no input: " << ux << " m";
}

TEST(Sides, RollerSidesMoveHorizontallyWithTheShakenBase) {
  MotionSpec m;
  m.type = MotionType::kRicker;
  m.amplitude = 2.0;
  m.frequency = 5.0;
  m.t0 = 0.25;
  Scene s = layer(0.25, -2.0, 2.0, 3.0, SideBoundary::kRoller, m);
  s.physics.gravity = {0.0, 0.0};
  s.damping.ratio = 0.05;
  s.damping.f1 = 2.0;
  s.damping.f2 = 20.0;
  Simulation sim(s);
  const ParticleSet& ps = sim.particles();
  double x_lo = 1e9, x_hi = -1e9;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.is_soil(i)) continue;
    x_lo = std::min(x_lo, ps.x0[i].x());
    x_hi = std::max(x_hi, ps.x0[i].x());
  }
  sim.begin_stage("dynamic");
  const auto n = static_cast<int>(std::ceil(0.6 / sim.time_step().dt));
  double off = 0.0, base_peak = 0.0, moved_vertically = 0.0;
  for (int k = 0; k < n; ++k) {
    sim.step(false, false);
    // The wall's displacement at n + 1, where the particles are.
    const double base = sim.base_displacement().x() + sim.time_step().dt * sim.base_velocity().x();
    base_peak = std::max(base_peak, std::abs(base));
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!ps.is_soil(i) || (ps.x0[i].x() > x_lo + 0.75 * 0.25 && ps.x0[i].x() < x_hi - 0.75 * 0.25)) continue;
      off = std::max(off, std::abs(ps.x[i].x() - ps.x0[i].x() - base));
      moved_vertically = std::max(moved_vertically, std::abs(ps.x[i].y() - ps.x0[i].y()));
    }
  }
  EXPECT_GT(base_peak, 1e-3);
  EXPECT_LT(off, 1e-9 * base_peak) << "side off the base by " << off << " m";
  EXPECT_GT(moved_vertically, 1e-8);  // free vertically (Poisson coupling near the corners)
}

/// Energy left in a free layer (no base) after a horizontal velocity pulse in its middle
/// has had time to cross to both sides three times.
double energy_left_after_lateral_pulse(SideBoundary side) {
  Scene s = layer(0.25, -6.0, 6.0, 2.0, side, MotionSpec{});
  s.walls.clear();
  s.physics.gravity = {0.0, 0.0};
  Simulation sim(s);
  ParticleSet& ps = sim.particles();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double x = ps.x0[i].x();
    ps.v[i] = Vec2(0.1 * std::exp(-x * x / 0.5), 0.0);
  }
  const double mu = kE / (2.0 * (1.0 + kNu)), lambda = kE * kNu / ((1.0 + kNu) * (1.0 - 2.0 * kNu));
  const double vp = std::sqrt((lambda + 2.0 * mu) / kRho);
  sim.begin_stage("dynamic");
  const double e0 = sim.energy().kinetic;
  const auto n = static_cast<int>(std::ceil(3.0 * 6.0 / vp / sim.time_step().dt));
  for (int k = 0; k < n; ++k) sim.step(false, k + 1 == n);
  // The dashpots' work is booked as work of the boundaries.
  EXPECT_LT(sim.energy().balance_error(), 0.02) << "work " << sim.energy().work_walls;
  return (sim.energy().kinetic + sim.energy().strain) / e0;
}

TEST(Sides, DashpotSidesAbsorbALateralWaveThatRollersReflect) {
  const double roller = energy_left_after_lateral_pulse(SideBoundary::kRoller);
  const double dashpot = energy_left_after_lateral_pulse(SideBoundary::kDashpot);
  std::printf("energy left: roller %.4f, dashpot %.4f of the initial\n", roller, dashpot);
  EXPECT_GT(roller, 0.9);
  EXPECT_LT(dashpot, 0.1);
}

/// Largest spread of the surface's horizontal displacement relative to the base along x,
/// max_t max_x |u(x, t) - u(0, t)|, over the largest |u(0, t)|; a laterally uniform layer
/// on a base shaken by a Ricker pulse.
double surface_spread(SideBoundary side, std::size_t* tied = nullptr) {
  MotionSpec m;
  m.type = MotionType::kRicker;
  m.amplitude = 2.0;
  m.frequency = 5.0;
  m.t0 = 0.25;
  Scene s = layer(0.25, -5.0, 5.0, 3.0, side, m);
  s.physics.gravity = {0.0, 0.0};
  s.damping.ratio = 0.05;
  s.damping.f1 = 2.0;
  s.damping.f2 = 20.0;
  Simulation sim(s);
  if (tied) *tied = sim.tied_pairs().size();
  const ParticleSet& ps = sim.particles();
  double y_top = -1e9;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.is_soil(i)) y_top = std::max(y_top, ps.x0[i].y());
  std::vector<std::size_t> top;
  std::size_t centre = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.is_soil(i) || ps.x0[i].y() < y_top - 1e-9) continue;
    top.push_back(i);
    if (std::abs(ps.x0[i].x()) < std::abs(ps.x0[centre].x()) || !ps.is_soil(centre)) centre = i;
  }
  sim.begin_stage("dynamic");
  const auto n = static_cast<int>(std::ceil(1.5 / sim.time_step().dt));
  double spread = 0.0, peak = 0.0;
  for (int k = 0; k < n; ++k) {
    sim.step(false, k + 1 == n);
    const double base = sim.base_displacement().x();
    const double u0 = ps.x[centre].x() - ps.x0[centre].x() - base;
    peak = std::max(peak, std::abs(u0));
    for (std::size_t i : top) spread = std::max(spread, std::abs(ps.x[i].x() - ps.x0[i].x() - base - u0));
  }
  EXPECT_LT(sim.energy().balance_error(), 0.02);
  return spread / peak;
}

TEST(Sides, FreeFieldSidesMakeALaterallyUniformLayerRespondLikeAColumn) {
  std::size_t tied = 0;
  const double free_field = surface_spread(SideBoundary::kFreeField, &tied);
  const double free = surface_spread(SideBoundary::kFree);
  std::printf("surface spread / peak: free_field %.4f (%zu tied pairs), free %.4f\n", free_field, tied, free);
  EXPECT_GT(tied, 10u);
  EXPECT_LT(free_field, 0.05);
  EXPECT_GT(free, 0.1);
}

}  // namespace
}  // namespace embank::solver
