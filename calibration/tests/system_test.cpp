// System-level calibration with the solver in the loop, on a tiny slope (about 130
// particles at l0 = 0.4 m): deterministic simulated observations whatever the thread
// count, problem checks, and a one-parameter fit that recovers the truth.
#include <gtest/gtest.h>

#include <cmath>

#include "embank/calibration/system.h"
#include "embank/core/error.h"

namespace embank::calibration {
namespace {

Scene tiny_slope(double l0) {
  Scene s;
  s.title = "calibration test slope";
  s.lattice.l0 = l0;
  s.domain = {-10.0, 10.0, -3.0, 6.0, false};
  MaterialSpec m;
  m.name = "fill";
  m.model = "drucker_prager";
  m.youngs_modulus = 10e6;
  m.poisson_ratio = 0.3;
  m.density = 1800.0;
  m.cohesion = 3000.0;
  m.friction_angle = 30.0;
  m.cutting = false;
  s.materials.push_back(m);
  s.geometry.source = GeometrySource::kSection;
  s.geometry.section.crest_width = 2.0;
  s.geometry.section.height = 2.0;
  s.geometry.section.slope_left = 2.0;
  s.geometry.section.slope_right = 2.0;
  s.geometry.section.material = "fill";
  s.geometry.base.material = "fill";
  s.geometry.base.motion.type = MotionType::kSine;
  s.geometry.base.motion.amplitude = 3.0;
  s.geometry.base.motion.frequency = 3.0;
  s.geometry.base.motion.duration = 1.0;
  s.geostatic.enabled = true;
  s.geostatic.force_tolerance = 1e-4;
  s.geostatic.kinetic_tolerance = 1e-8;
  s.damping.ratio = 0.05;
  s.damping.f1 = 2.0;
  s.damping.f2 = 10.0;
  s.time.duration = 1.5;
  s.output.history_interval = 0.01;
  validate_scene(s);
  return s;
}

SystemProblem problem_with(const std::vector<SystemParameter>& pars) {
  SystemProblem p;
  p.parameters = pars;
  p.runs.push_back({tiny_slope(0.4), 1.0, "sine"});
  Observation hist;
  hist.type = ObservationType::kHistory;
  hist.monitor = "crest_center";
  hist.component = 0;
  for (int i = 1; i <= 15; ++i) hist.at.push_back(0.1 * i);
  hist.value.assign(hist.at.size(), 0.0);
  hist.sigma_m = 1e-3;
  p.observations.push_back(hist);
  Observation res;
  res.type = ObservationType::kResidual;
  res.monitor = "crest_center";
  res.component = 1;
  res.value = {0.0};
  p.observations.push_back(res);
  Observation prof;
  prof.type = ObservationType::kProfile;
  prof.at = {-5.0, -3.0, -1.0, 0.0, 1.0, 3.0, 5.0};
  prof.value.assign(prof.at.size(), 0.0);
  p.observations.push_back(prof);
  return p;
}

TEST(SystemCalibration, SimulatedObservationsDoNotDependOnThreads) {
  const auto p = problem_with({{ParameterKind::kCohesion, "fill", 0.0, 1e5}});
  const auto a = simulate_observations(p, {3000.0}, 0.0, 1);
  const auto b = simulate_observations(p, {3000.0}, 0.0, 2);
  ASSERT_EQ(a.size(), 15u + 1u + 7u);
  EXPECT_EQ(a, b);
  // The crest moves relative to the base during the shaking.
  double peak = 0.0;
  for (int i = 0; i < 15; ++i) peak = std::max(peak, std::abs(a[static_cast<std::size_t>(i)]));
  EXPECT_GT(peak, 1e-4);
}

// A scene with [[stages]] (as the standard levee has) is simulated through its stages:
// the same observations as the same stages given by [geostatic] and [time]; a settle stage
// after the dynamic one adds to the histories and moves the residual.
TEST(SystemCalibration, SceneStagesAreRun) {
  const auto p = problem_with({{ParameterKind::kCohesion, "fill", 0.0, 1e5}});
  const auto a = simulate_observations(p, {3000.0}, 0.0, 1);
  SystemProblem q = p;
  Scene& s = q.runs[0].scene;
  StageSpec geo;
  geo.type = StageType::kGeostatic;
  geo.name = "geostatic";
  geo.force_tolerance = s.geostatic.force_tolerance;
  geo.kinetic_tolerance = s.geostatic.kinetic_tolerance;
  StageSpec dyn;
  dyn.type = StageType::kDynamic;
  dyn.name = "dynamic";
  dyn.duration = s.time.duration;
  s.geostatic.enabled = false;
  s.time.duration = 0.0;
  s.stages = {geo, dyn};
  validate_scene(s);
  EXPECT_EQ(simulate_observations(q, {3000.0}, 0.0, 1), a);
  StageSpec settle;
  settle.type = StageType::kSettle;
  settle.name = "settle";
  settle.duration = 0.5;
  s.stages.push_back(settle);
  validate_scene(s);
  const auto c = simulate_observations(q, {3000.0}, 0.0, 1);
  ASSERT_EQ(c.size(), a.size());
  EXPECT_NE(c[15], a[15]);  // the residual is taken at the end of the settle stage
}

TEST(SystemCalibration, ProblemChecksNameTheKey) {
  auto p = problem_with({{ParameterKind::kCohesion, "nosuch", 0.0, 1e5}});
  p.starts = {{3000.0}};
  try {
    check_system_problem(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "parameters[0].material");
  }
  auto q = problem_with({{ParameterKind::kDamping, "", 0.0, 0.5}});
  q.starts = {{0.7}};
  EXPECT_THROW(check_system_problem(q), InputError);
}

TEST(SystemCalibration, OneParameterTwinRecoversTheTruth) {
  // Noise-free observations made with phi = 30 deg, fitted from 24 deg: the optimum is the
  // truth up to the optimiser's tolerance, the cost drops to round-off, and the count of
  // simulations is what the iterations imply (1 + 2 per Jacobian, cached re-evaluations).
  auto p = problem_with({{ParameterKind::kFriction, "fill", 10.0, 45.0}});
  const auto truth = simulate_observations(p, {30.0}, 0.0, 2);
  std::size_t off = 0;
  for (auto& o : p.observations) {
    for (auto& v : o.value) v = truth[off++];
  }
  p.starts = {{24.0}};
  SystemOptions opt;
  opt.final_check = false;
  opt.verbose = false;
  const auto r = calibrate_system(p, opt);
  EXPECT_NEAR(r.best.values[0], 30.0, 0.05);
  EXPECT_LT(r.best.cost_final, 1e-3 * r.best.cost_initial);
  EXPECT_GT(r.simulations, 3);
  EXPECT_EQ(r.best.names[0], "fill.phi_deg");
  ASSERT_EQ(r.observed_vs_fitted.size(), 3u);
}

}  // namespace
}  // namespace embank::calibration
