// Scenario benchmark of the system-level calibration: c, phi of the levee fill
// and the damping ratio h fitted to embank's own noisy observations of the coarse levee
// (scenes/levee/levee.toml at l0 = 0.5 m, fill made drucker_prager, 5 s runs: a 4 s sine
// burst at 2 Hz at two PGA levels), from starts 30 % off. Prints one JSON object with the
// fit, the simulations used and the wall time. Usage:
//   embank_bench_calibration [--threads N] [--levels 1|2]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>

#include "embank/calibration/system.h"
#include "embank/core/scene.h"

#ifndef EMBANK_SOURCE_DIR
#define EMBANK_SOURCE_DIR "."
#endif

using namespace embank;
using namespace embank::calibration;

int main(int argc, char** argv) {
  int threads = 2, levels = 2;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--levels")) levels = std::atoi(argv[i + 1]);
  }
  const double c = 10e3, phi = 30.0, h = 0.05, noise = 1e-4;
  Scene s = load_scene(std::string(EMBANK_SOURCE_DIR) + "/scenes/levee/levee.toml");
  s.lattice.l0 = 0.5;
  auto& fill = s.materials[static_cast<std::size_t>(s.material_index("fill"))];
  fill.model = "drucker_prager";
  fill.cohesion = c;
  fill.friction_angle = phi;
  fill.cutting = false;
  s.damping.ratio = h;
  s.geometry.base.motion = MotionSpec{};
  s.geometry.base.motion.type = MotionType::kSine;
  s.geometry.base.motion.amplitude = 0.2 * 9.81;
  s.geometry.base.motion.frequency = 2.0;
  s.geometry.base.motion.duration = 4.0;
  // The levee's stages, shortened: geostatic, then a 5 s dynamic stage (no settle).
  std::vector<StageSpec> stages;
  for (const StageSpec& st : s.stages) {
    if (st.type == StageType::kSettle) continue;
    stages.push_back(st);
    if (st.type == StageType::kDynamic) stages.back().duration = 5.0;
  }
  s.stages = stages;
  s.output.history_interval = 0.02;
  s.output.snapshot_interval = 0.0;
  validate_scene(s);

  SystemProblem p;
  p.parameters = {{ParameterKind::kCohesion, "fill", 1000.0, 50e3},
                  {ParameterKind::kFriction, "fill", 10.0, 45.0},
                  {ParameterKind::kDamping, "", 0.005, 0.3}};
  const double scales[2] = {1.0, 1.75};  // 0.2 g and 0.35 g
  for (int r = 0; r < levels; ++r) {
    p.runs.push_back({s, scales[r], r == 0 ? "0.2 g" : "0.35 g"});
    Observation hist;
    hist.type = ObservationType::kHistory;
    hist.run = static_cast<std::size_t>(r);
    hist.monitor = "crest_center";
    for (int i = 1; i <= 50; ++i) hist.at.push_back(0.1 * i);
    hist.value.assign(hist.at.size(), 0.0);
    hist.sigma_m = noise;
    Observation res;
    res.type = ObservationType::kResidual;
    res.run = static_cast<std::size_t>(r);
    res.monitor = "crest_center";
    res.component = 1;
    res.value = {0.0};
    res.sigma_m = noise;
    Observation prof;
    prof.type = ObservationType::kProfile;
    prof.run = static_cast<std::size_t>(r);
    prof.at = {-12.0, -9.0, -6.0, -3.0, 0.0, 3.0, 6.0, 9.0, 12.0};
    prof.value.assign(prof.at.size(), 0.0);
    prof.sigma_m = noise;
    p.observations.insert(p.observations.end(), {hist, res, prof});
  }
  const auto t0 = std::chrono::steady_clock::now();
  const auto clean = simulate_observations(p, {c, phi, h}, 0.0, threads);
  const double synth_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(8);
  std::normal_distribution<double> g(0.0, noise);
  std::size_t off = 0;
  for (auto& o : p.observations)
    for (auto& v : o.value) v = clean[off++] + g(rng);
  p.starts = {{1.3 * c, 1.3 * phi, 1.3 * h}};
  SystemOptions opt;
  opt.threads = threads;
  opt.final_check = false;
  const auto r = calibrate_system(p, opt);
  nlohmann::json j = to_json(r);
  j.erase("observed_vs_fitted");
  j["truth"] = {{"fill.c_pa", c}, {"fill.phi_deg", phi}, {"h", h}};
  j["levels"] = levels;
  j["threads"] = threads;
  j["synthesis_wall_s"] = synth_s;
  std::cout << j.dump() << std::endl;
  return 0;
}
