// The hard seismic cases through the public Simulation API (so they run the
// solver's current numerics): a 1.0 g record, a foundation 100 times stiffer than the fill,
// nu = 0.45, a 60 s record, and a weak loose fill that fails; a small embankment of rectangles at l0 =
// 0.5 m through geostatic, dynamic and settle stages: no NaN, energy balance of the
// dynamic stage within 2 %. Each with Rayleigh's dashpot and with the Maxwell element.
// Label slow (about 4 min on one idle core, most of it the two 60 s records).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "embank/core/error.h"
#include "embank/seismic/base_motion.h"
#include "embank/solver/simulation.h"
#include "test_scenes.h"

namespace embank::solver {
namespace {

using testing::make_material;

using testing::stage;


// ---- Hard cases: a small embankment of rectangles on a foundation, coarse ----------------

struct Hard {
  std::string foundation_model = "drucker_prager";
  double pga_g = 0.4;
  double e_fill = 20e6, e_found = 50e6, nu = 0.3;
  double c_fill = 10e3, phi_fill = 30.0;
  double l0 = 0.5;
  double shaking_s = 1.5;  ///< record and dynamic stage length
  double cutoff_hz = 0.0;  ///< damping.cutoff: 0 Rayleigh's dashpot, else the Maxwell element
};

Scene hard_scene(const Hard& h) {
  Scene s;
  s.lattice.l0 = h.l0;
  s.materials.push_back(make_material("fill", "drucker_prager", h.e_fill, h.nu, 1800.0, h.c_fill, h.phi_fill));
  s.materials.push_back(make_material("foundation", h.foundation_model, h.e_found, h.nu, 1900.0, 20e3, 35.0));
  s.domain = {-30.0, 30.0, -10.0, 15.0, false};
  BodySpec f;
  f.name = "foundation";
  f.material = "foundation";
  f.x_min = -7.0;
  f.x_max = 7.0;
  f.y_min = -3.0;
  f.y_max = 0.0;
  s.bodies.push_back(f);
  BodySpec e = f;
  e.name = "fill";
  e.material = "fill";
  e.x_min = -3.0;
  e.x_max = 3.0;
  e.y_min = 0.0;
  e.y_max = 3.0;
  s.bodies.push_back(e);
  WallSpec w;
  w.name = "base";
  w.material = "foundation";
  w.x_min = -7.0;
  w.x_max = 7.0;
  w.y_min = -3.0 - 4.0 * h.l0;
  w.y_max = -3.0;
  w.motion.type = MotionType::kSynthetic;
  w.motion.pga_g = h.pga_g;
  w.motion.duration = h.shaking_s;
  w.motion.seed = 3;
  s.walls.push_back(w);
  MonitorSpec m;
  m.name = "crest";
  m.position = {0.0, 3.0};
  s.monitors.push_back(m);
  s.damping.ratio = 0.05;
  s.damping.f1 = 2.0;
  s.damping.f2 = 15.0;
  s.damping.cutoff = h.cutoff_hz;
  StageSpec geo = stage(StageType::kGeostatic, 0.0);
  geo.force_tolerance = 1e-4;
  geo.kinetic_tolerance = 1e-8;
  geo.max_steps = 6000;
  StageSpec settle = stage(StageType::kSettle, 0.5);
  s.stages = {geo, stage(StageType::kDynamic, h.shaking_s), settle};
  seismic::resolve_motions(s);  // the synthetic record, before the solver is built
  return s;
}

// Each hard case runs with both forms of the stiffness-proportional damping: Rayleigh's
// dashpot and the Maxwell element of the standard levee (cutoff 5 f2 = 75 Hz).
class SeismicHardCases : public ::testing::TestWithParam<double> {
 protected:
  static Hard hard() {
    Hard h;
    h.cutoff_hz = GetParam();
    return h;
  }
};

/// Runs every stage; returns the dynamic stage's energy balance error.
double run_hard(Simulation& sim) {
  double dyn_error = 0.0;
  for (const auto& st : sim.scene().stages) {
    sim.run_stage(st, nullptr);
    if (st.type == StageType::kDynamic) dyn_error = sim.energy().balance_error();
  }
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    EXPECT_TRUE(std::isfinite(sim.particles().x[i].x()) && std::isfinite(sim.particles().x[i].y()));
  }
  EXPECT_TRUE(std::isfinite(sim.monitor_displacement(0).y()));
  // The figure docs/performance.md quotes; gtest prints it only on failure otherwise.
  std::printf("dynamic stage: energy balance error %.3g, dt %.3g s, bonds cut %zu\n", dyn_error,
              sim.time_step().dt, sim.bonds_cut());
  return dyn_error;
}

TEST_P(SeismicHardCases, OneGRecord) {
  Hard h = hard();
  h.pga_g = 1.0;
  Simulation sim(hard_scene(h));
  EXPECT_LT(run_hard(sim), 0.02);
}

TEST_P(SeismicHardCases, FoundationHundredTimesStifferThanTheFill) {
  Hard h = hard();
  h.e_found = 100.0 * h.e_fill;
  h.shaking_s = 0.5;  // dt is 10 times smaller than in the other cases
  Simulation sim(hard_scene(h));
  EXPECT_LT(run_hard(sim), 0.02);
}

// A 60 s record (the long-duration case: drift, accumulated plastic strain and round-off
// over 1.2e5 steps).
TEST_P(SeismicHardCases, SixtySecondRecord) {
  Hard h = hard();
  h.shaking_s = 60.0;
  Simulation sim(hard_scene(h));
  EXPECT_LT(run_hard(sim), 0.02);
  EXPECT_LT(std::abs(sim.monitor_displacement(0).y()), 0.5);  // settles, does not run away
}

TEST_P(SeismicHardCases, PoissonRatio045) {
  Hard h = hard();
  h.nu = 0.45;
  Simulation sim(hard_scene(h));
  EXPECT_LT(run_hard(sim), 0.02);
}

TEST_P(SeismicHardCases, WeakLooseFillFailsThroughContact) {
  Hard h = hard();
  h.e_fill = 5e6;
  h.c_fill = 0.5e3;
  h.phi_fill = 15.0;
  h.pga_g = 0.6;
  Simulation sim(hard_scene(h));
  ASSERT_NE(sim.contact(), nullptr);
  EXPECT_LT(run_hard(sim), 0.02);
  EXPECT_GT(sim.bonds_cut(), 100u);  // the fill failed: bonds cut, contact carried it
  EXPECT_GT(-sim.monitor_displacement(0).y(), 0.01);  // the crest came down
}

INSTANTIATE_TEST_SUITE_P(Damping, SeismicHardCases, ::testing::Values(0.0, 75.0),
                         [](const ::testing::TestParamInfo<double>& p) {
                           return p.param == 0.0 ? std::string("Dashpot") : std::string("Maxwell75Hz");
                         });

}  // namespace
}  // namespace embank::solver
