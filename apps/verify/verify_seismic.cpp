// The seismic verification cases of issue 6: the soil column driven at its rigid base by a
// record (column_record, validation.md item 3) through the scene's record machinery.
#include <chrono>
#include <cmath>
#include <complex>
#include <numbers>

#include "embank/solver/simulation.h"
#include "verify.h"
#include "verify_column.h"
#include "verify_util.h"

namespace embank::verify {
namespace {

using solver::Simulation;
constexpr double kPi = std::numbers::pi;

// ---------------------------------------------------------------------------------------
// column_record: the column of `column` (H = 10 m, Vs = 100 m/s, h = 0.05, laterally
// periodic) on a rigid base driven by the project's synthetic record (a `synthetic`
// motion: seeded Kanai-Tajimi, f_g = 2.5 Hz, 0.1 g, 10 s), through Simulation::run_stage
// like `embank run`. Estimator: the ratio of the DFTs of the surface monitor's and the
// base's accelerations, both sampled every step from t = 0 until 6 s after the record
// ended (the response has decayed to about exp(-h w1 6 s) = 1 % by then), no smoothing,
// evaluated on a 0.005 Hz grid with a parabolic refinement of each peak. A linear system
// gives that ratio exactly at every frequency for a complete (rest-to-rest) response,
// whatever the input's spectrum. H is the height of the particle rows above the base wall
// (rows x dy, particles at row centres).
std::vector<Row> run_column_record(bool quick) {
  std::vector<Row> rows;
  const double h = 0.05;
  const std::complex<double> vs_star(1.0, h);
  const double peak_ref = 1.0 / std::abs(std::cos(kPi / 2.0 / vs_star));
  const double record_s = 10.0, decay_s = 6.0;
  const std::vector<int> resolutions = quick ? std::vector<int>{10} : std::vector<int>{10, 20, 40};
  for (int n : resolutions) {
    ColumnSetup c;
    c.rows = n;
    Scene s = column_scene(c);
    s.damping.ratio = h;
    s.damping.f1 = c.vs / (4.0 * c.height);
    s.damping.f2 = 3.0 * s.damping.f1;
    MotionSpec& m = s.walls[0].motion;
    m.type = MotionType::kSynthetic;
    m.direction = {1.0, 0.0};
    m.pga_g = 0.1;
    m.duration = record_s;
    m.seed = 1;
    StageSpec dyn;
    dyn.type = StageType::kDynamic;
    dyn.name = "dynamic";
    dyn.duration = record_s + decay_s;
    s.stages = {dyn};
    const auto t0 = std::chrono::steady_clock::now();
    Simulation sim(s);
    // Every step's surface and base accelerations, through the observer of the stage.
    struct Sampler : solver::Observer {
      std::vector<double> top, bot;
      void on_history(const Simulation& sm) override {
        if (sm.step_count() == 0) return;
        top.push_back(sm.monitor_acceleration(0).x());
        bot.push_back(sm.base_acceleration().x());
      }
    } obs;
    const solver::StageResult r = sim.run_stage(dyn, &obs);
    const double dt = sim.time_step().dt;
    const auto [f1, a1] = transfer_peak(obs.top, obs.bot, dt, 1.5, 4.0);
    const auto [f2, a2] = transfer_peak(obs.top, obs.bot, dt, 5.5, 9.5);
    (void)a2;
    const double wall = seconds_since(t0);
    const double l0 = s.lattice.l0;
    const std::size_t np = sim.particles().size();
    rows.push_back(make_row("column_record", "f1 [Hz] (rel)", l0, np, r.steps, wall, f1, c.vs / (4.0 * c.height), 0.03));
    rows.push_back(make_row("column_record", "f2/f1 (rel)", l0, np, r.steps, wall, f2 / f1, 3.0, 0.03));
    rows.push_back(
        make_row("column_record", "first peak amplification (rel)", l0, np, r.steps, wall, a1, peak_ref, 0.10));
  }
  return rows;
}

}  // namespace

std::vector<Case> seismic_cases() {
  return {
      {"column_record",
       "shear column H = 10 m, Vs = 100 m/s, h = 0.05 on a rigid base driven by the synthetic record "
       "(0.1 g, 10 s, seed 1) as a scene motion; DFT ratio surface/base (validation.md 3)",
       run_column_record},
  };
}

}  // namespace embank::verify
