// Calibration twin experiment: observations synthesised by embank itself with
// known c, phi, h plus seeded Gaussian noise, fitted by the system-level calibration
// (calibration/system.h) from starting points 30 % off. The slope is small and cheap
// (about 80 particles at l0 = 0.5 m, 130 at 0.4 m, 330 at 0.25 m) and runs through the public Simulation
// API, so the case follows the solver's plasticity numerics as they change. Each resolution
// is its own twin (data synthesised and fitted at that l0).
//
// Observations, for two base-motion levels (0.3 g and 0.5 g sine bursts, 4 Hz, 1 s) so that
// c and phi are separated (one slip response alone trades c against phi): the crest's
// horizontal displacement history relative to the base every 0.05 s (sensitive to h), its
// residual settlement, and the final surface settlement profile at 7 points.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "embank/calibration/system.h"
#include "embank/geometry/build.h"
#include "verify.h"
#include "verify_util.h"

namespace embank::verify {
namespace {

constexpr double kTrueC = 3000.0, kTruePhi = 30.0, kTrueH = 0.05;
constexpr double kNoise = 5e-5;  // m, standard deviation of the added noise (and the residual weight)
constexpr unsigned kSeed = 20261212;

Scene twin_slope(double l0) {
  Scene s;
  s.title = "calibration twin slope";
  s.lattice.l0 = l0;
  s.domain = {-10.0, 10.0, -3.0, 6.0, false};
  MaterialSpec m = material("fill", 10e6, 0.3, 1800.0);
  m.model = "drucker_prager";
  m.cohesion = kTrueC;
  m.friction_angle = kTruePhi;
  m.cutting = false;  // bond cutting makes the response jumpy in the parameters
  s.materials.push_back(m);
  s.geometry.source = GeometrySource::kSection;
  s.geometry.section.crest_width = 2.0;
  s.geometry.section.height = 2.0;
  s.geometry.section.slope_left = 2.0;
  s.geometry.section.slope_right = 2.0;
  s.geometry.section.material = "fill";
  s.geometry.base.material = "fill";
  s.geometry.base.motion.type = MotionType::kSine;
  s.geometry.base.motion.amplitude = 0.3 * 9.81;
  s.geometry.base.motion.frequency = 4.0;
  s.geometry.base.motion.duration = 1.0;
  s.geostatic.enabled = true;
  s.geostatic.force_tolerance = 1e-4;
  s.geostatic.kinetic_tolerance = 1e-8;
  s.damping.ratio = kTrueH;
  s.damping.f1 = 2.0;
  s.damping.f2 = 10.0;
  s.time.duration = 1.5;
  s.output.history_interval = 0.01;
  validate_scene(s);
  return s;
}

calibration::SystemProblem twin_problem(double l0) {
  using namespace calibration;
  SystemProblem p;
  p.parameters = {{ParameterKind::kCohesion, "fill", 500.0, 20000.0},
                  {ParameterKind::kFriction, "fill", 10.0, 45.0},
                  {ParameterKind::kDamping, "", 0.005, 0.3}};
  p.runs.push_back({twin_slope(l0), 1.0, "0.3 g"});
  p.runs.push_back({twin_slope(l0), 5.0 / 3.0, "0.5 g"});
  for (std::size_t r = 0; r < 2; ++r) {
    Observation hist;
    hist.type = ObservationType::kHistory;
    hist.run = r;
    hist.monitor = "crest_center";
    hist.component = 0;
    for (int i = 1; i <= 30; ++i) hist.at.push_back(0.05 * i);
    hist.value.assign(hist.at.size(), 0.0);
    hist.sigma_m = kNoise;
    hist.label = "crest ux history, " + p.runs[r].label;
    Observation res;
    res.type = ObservationType::kResidual;
    res.run = r;
    res.monitor = "crest_center";
    res.component = 1;
    res.value = {0.0};
    res.sigma_m = kNoise;
    res.label = "crest residual uy, " + p.runs[r].label;
    Observation prof;
    prof.type = ObservationType::kProfile;
    prof.run = r;
    prof.at = {-5.0, -3.5, -2.0, 0.0, 2.0, 3.5, 5.0};
    prof.value.assign(prof.at.size(), 0.0);
    prof.sigma_m = kNoise;
    prof.label = "surface uy profile, " + p.runs[r].label;
    p.observations.insert(p.observations.end(), {hist, res, prof});
  }
  return p;
}

std::vector<Row> run_calib_twin(bool quick) {
  std::vector<Row> rows;
  const std::vector<double> resolutions = quick ? std::vector<double>{0.5} : std::vector<double>{0.5, 0.4, 0.25};
  for (double l0 : resolutions) {
    const auto t0 = std::chrono::steady_clock::now();
    auto p = twin_problem(l0);
    const std::vector<double> truth{kTrueC, kTruePhi, kTrueH};
    const auto clean = calibration::simulate_observations(p, truth, 0.0, 2);
    std::mt19937 rng(kSeed);
    std::normal_distribution<double> noise(0.0, kNoise);
    std::size_t off = 0;
    for (auto& o : p.observations)
      for (auto& v : o.value) v = clean[off++] + noise(rng);
    p.starts = {{1.3 * kTrueC, 1.3 * kTruePhi, 1.3 * kTrueH}};
    if (!quick) p.starts.push_back({1.3 * kTrueC, 0.7 * kTruePhi, 0.7 * kTrueH});
    calibration::SystemOptions opt;
    opt.final_check = false;  // a twin: the data were made at this resolution
    opt.threads = 2;
    opt.verbose = false;
    const auto r = calibration::calibrate_system(p, opt);
    const double wall = seconds_since(t0);
    const auto& f = r.best;
    std::fprintf(stderr,
                 "calib_twin l0 = %g: c = %.1f +- %.1f Pa, phi = %.3f +- %.3f deg, h = %.4f +- %.4f; corr(c,phi) = %.3f, "
                 "corr(c,h) = %.3f, corr(phi,h) = %.3f; cost %.4g -> %.4g; %lld simulations, %.1f s\n",
                 l0, f.values[0], f.std_error.empty() ? NAN : f.std_error[0], f.values[1],
                 f.std_error.empty() ? NAN : f.std_error[1], f.values[2], f.std_error.empty() ? NAN : f.std_error[2],
                 f.correlation.empty() ? NAN : f.correlation[0][1], f.correlation.empty() ? NAN : f.correlation[0][2],
                 f.correlation.empty() ? NAN : f.correlation[1][2], f.cost_initial, f.cost_final,
                 static_cast<long long>(r.simulations), wall);
    for (const auto& w : f.warnings) std::fprintf(stderr, "calib_twin: %s\n", w.c_str());
    const std::size_t particles = geometry::build_scene(p.runs[0].scene).lattice.size();
    const std::int64_t steps = 0;  // many runs: the simulation count is in the log line
    const char* names[3] = {"c", "phi", "h"};
    const double tol[3] = {0.05, 0.05, 0.10};
    for (int k = 0; k < 3; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      rows.push_back(make_row("calib_twin", std::string(names[k]) + " fitted from 30 % off (rel)", l0, particles, steps, wall,
                              f.values[ks], truth[ks], tol[k]));
      const double z = f.std_error.empty() || !(f.std_error[ks] > 0.0)
                           ? INFINITY
                           : std::abs(f.values[ks] - truth[ks]) / f.std_error[ks];
      rows.push_back(make_row("calib_twin", std::string("|") + names[k] + " - truth| / std error (abs, <= 2)", l0,
                              particles, steps, wall, z, 0.0, 2.0, true));
    }
    rows.push_back(make_row("calib_twin", "|correlation(c, phi)| (abs, <= 0.95: c and phi separated)", l0, particles, steps,
                            wall, f.correlation.empty() ? 1.0 : std::abs(f.correlation[0][1]), 0.0, 0.95, true));
  }
  return rows;
}

}  // namespace

std::vector<Case> calibration_cases() {
  return {
      {"calib_twin",
       "twin experiment: c, phi, h of a small slope recovered from embank's own noisy observations at two PGA "
       "levels, starts 30 % off",
       run_calib_twin},
  };
}

}  // namespace embank::verify
