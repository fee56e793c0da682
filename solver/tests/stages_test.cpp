// Stages: settle ends when the motion dies out, monitor displacements are
// relative to the moving base, record/synthetic motions drive walls, detached bodies have
// no bonds to the others. The hard seismic cases are in seismic_hard_test.cpp.
#include <cmath>

#include <gtest/gtest.h>

#include "embank/core/error.h"
#include "embank/seismic/base_motion.h"
#include "embank/solver/simulation.h"
#include "test_scenes.h"

namespace embank::solver {
namespace {

using testing::make_material;

/// The shared soil layer with a monitor on top and Rayleigh damping; `motion` drives the base.
Scene layer_scene(double l0, const MotionSpec& motion) {
  Scene s =
      testing::soil_layer(l0, make_material("soil", "linear_elastic", 2e7, 0.3, 1800.0), motion);
  MonitorSpec m;
  m.name = "top";
  m.position = {0.0, 3.0};
  s.monitors.push_back(m);
  s.damping.ratio = 0.05;
  s.damping.f1 = 2.0;
  s.damping.f2 = 20.0;
  return s;
}

using testing::stage;

TEST(Stages, SettleHoldsTheBaseAndEndsWhenTheMotionDiesOut) {
  MotionSpec m;
  m.type = MotionType::kRicker;
  m.amplitude = 2.0;
  m.frequency = 5.0;
  m.t0 = 0.25;
  Scene s = layer_scene(0.5, m);
  StageSpec settle = stage(StageType::kSettle, 10.0);
  settle.velocity_tolerance = 1e-4;
  s.stages = {stage(StageType::kDynamic, 0.5), settle};
  Simulation sim(s);
  const StageResult d = sim.run_stage(s.stages[0], nullptr);
  EXPECT_NEAR(d.t_end, 0.5, sim.time_step().dt);
  const Vec2 base_end = sim.base_displacement();
  const StageResult r = sim.run_stage(s.stages[1], nullptr);
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.max_speed, 1e-4);
  EXPECT_NEAR(r.t_start, d.t_end, 1e-12);  // the clock runs on
  EXPECT_GT(r.t_end, r.t_start);
  EXPECT_LT(r.t_end, r.t_start + 10.0);    // it stopped before its time limit
  EXPECT_EQ(sim.base_velocity(), Vec2::Zero());
  // Held where it was (base_end was taken at t_n of the last dynamic step, with its velocity).
  EXPECT_LT((sim.base_displacement() - base_end).norm(), 1e-6);
}

TEST(Stages, MonitorDisplacementIsRelativeToTheMovingBase) {
  // A slow displacement ramp of the base: the stiff layer follows it rigidly, so the
  // monitor's displacement relative to the base stays near zero while the base moves.
  MotionSpec m;
  m.type = MotionType::kSine;
  m.quantity = MotionQuantity::kDisplacement;
  m.amplitude = 0.2;
  m.frequency = 0.25;
  Scene s = layer_scene(0.5, m);
  s.stages = {stage(StageType::kDynamic, 0.5)};
  Simulation sim(s);
  sim.run_stage(s.stages[0], nullptr);
  const double base = sim.base_displacement().x();
  EXPECT_GT(base, 0.1);
  // Relative = absolute - base, exactly; and small since the layer moves with the base.
  const std::size_t i = sim.monitors()[0].particle;
  const auto& ps = sim.particles();
  const Vec2 absolute = ps.x[i] - sim.time_step().dt * ps.v[i] - ps.x_ref[i];
  EXPECT_NEAR(sim.monitor_displacement(0).x(), absolute.x() - base, 1e-12);
  EXPECT_LT(std::abs(sim.monitor_displacement(0).x()), 0.05 * base);
  SnapshotFields f;
  sim.snapshot_fields(f);
  EXPECT_LT(std::abs(f.displacement[2 * i]), 0.05 * base);
}

TEST(Stages, SyntheticMotionDrivesTheWallWithTheSeededRecord) {
  MotionSpec m;
  m.type = MotionType::kSynthetic;
  m.pga_g = 0.2;
  m.duration = 2.0;
  Scene s = layer_scene(0.5, m);
  s.stages = {stage(StageType::kDynamic, 2.5)};
  seismic::resolve_motions(s);
  Simulation sim(s);
  double peak = 0.0;
  struct Peak : Observer {
    double* p;
    void on_history(const Simulation& sm) override { *p = std::max(*p, std::abs(sm.base_acceleration().x())); }
  } obs;
  obs.p = &peak;
  sim.run_stage(s.stages[0], &obs);
  // The wall samples the record linearly interpolated at its own steps: its peak is the
  // record's 0.2 g up to the interpolation between samples.
  EXPECT_NEAR(peak, 0.2 * 9.80665, 0.02 * 0.2 * 9.80665);
  EXPECT_LT(std::abs(sim.base_velocity().x()), 1e-3);  // the record ends at rest
}

// The solver reads no files: a record is read when the scene's motions are resolved, and a
// solver given an unresolved one refuses to build.
TEST(Stages, UnreadableRecordIsAnInputErrorWhenTheMotionsAreResolved) {
  MotionSpec m;
  m.type = MotionType::kRecord;
  m.file = "/nonexistent/record.AT2";
  Scene s = layer_scene(0.5, m);
  EXPECT_THROW(seismic::resolve_motions(s), InputError);
  EXPECT_THROW(Simulation sim(s), std::logic_error);
}

TEST(Stages, DetachedBodyHasNoBondsToTheWall) {
  MotionSpec fixed;
  Scene s = layer_scene(0.5, fixed);
  s.bodies[0].detached = true;
  Simulation sim(s);
  ASSERT_NE(sim.contact(), nullptr);  // contact mode auto turns on
  const auto& ps = sim.particles();
  const auto& off = sim.elastic().offset();
  std::size_t cross = 0, inner = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (auto q = off[i]; q < off[i + 1]; ++q) {
      const auto j = static_cast<std::size_t>(sim.elastic().bonds()[static_cast<std::size_t>(q)].j);
      (ps.is_soil(i) != ps.is_soil(j) ? cross : inner) += 1;
    }
  }
  EXPECT_EQ(cross, 0u);
  EXPECT_GT(inner, 0u);
  // The same scene attached: bonds across.
  s.bodies[0].detached = false;
  Simulation attached(s);
  EXPECT_GT(attached.elastic().bond_count(), sim.elastic().bond_count());
}

TEST(CompliantBase, AMatchedHalfSpaceAbsorbsTheWaveThatARigidBaseTraps) {
  // A Ricker pulse up a 3 m layer and back: on a rigid base it rings on (no damping); on a
  // compliant base of the layer's own impedance the returning wave leaves through the
  // dashpot, so little energy stays in the layer.
  MotionSpec m;
  m.type = MotionType::kRicker;
  m.amplitude = 2.0;
  m.frequency = 10.0;
  m.t0 = 0.15;
  const auto energy_left = [&](bool compliant) {
    Scene s = layer_scene(0.25, m);
    s.damping.ratio = 0.0;
    if (compliant) {
      const double vs = std::sqrt(2e7 / (2.0 * 1.3) / 1800.0);
      s.walls[0].compliant.halfspace_vs = vs;
      s.walls[0].compliant.halfspace_density = 1800.0;
    }
    s.stages = {stage(StageType::kDynamic, 1.0)};
    Simulation sim(s);
    sim.run_stage(s.stages[0], nullptr);
    if (compliant) {
      EXPECT_NE(sim.input_acceleration(), sim.base_acceleration());
    }
    return sim.energy().kinetic + sim.energy().strain;
  };
  const double rigid = energy_left(false), absorbed = energy_left(true);
  EXPECT_GT(rigid, 0.0);
  EXPECT_LT(absorbed, 0.05 * rigid) << "rigid " << rigid << " J/m, compliant " << absorbed << " J/m";
}

TEST(CompliantBase, TheStaticReactionDoesNotMakeTheBaseCreep) {
  // A layer against a fixed side wall on its left: under gravity the soil pushes on that
  // wall and the base carries the opposite horizontal reaction. With no input, the
  // compliant base must stay where the geostatic stage left it.
  MotionSpec fixed;
  Scene s = layer_scene(0.5, fixed);
  s.physics.gravity = {0.0, -9.81};
  WallSpec side = s.walls[0];
  side.name = "side";
  side.x_min = -3.0 - 4.0 * 0.5;
  side.x_max = -3.0;
  side.y_min = -4.0 * 0.5;
  side.y_max = 3.0;
  s.walls[0].x_min = -3.0;
  s.walls.push_back(side);
  s.walls[0].compliant.halfspace_vs = 200.0;
  StageSpec geo = stage(StageType::kGeostatic, 0.0);
  geo.force_tolerance = 1e-6;
  s.stages = {geo, stage(StageType::kDynamic, 1.0)};
  Simulation sim(s);
  for (const auto& st : s.stages) sim.run_stage(st, nullptr);
  EXPECT_LT(std::abs(sim.base_displacement().x()), 1e-6) << sim.base_displacement().x();
}

}  // namespace
}  // namespace embank::solver
