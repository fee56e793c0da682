#include "run_driver.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>

#include "embank/core/error.h"
#include "embank/core/version.h"
#include "embank/geometry/build.h"
#include "embank/postproc/results_writer.h"
#include "embank/solver/simulation.h"

namespace embank::app {
namespace {

using Clock = std::chrono::steady_clock;

/// Writes histories and snapshots, and shows progress on stderr.
class RunObserver : public solver::Observer {
 public:
  RunObserver(postproc::ResultsWriter& w, const solver::Simulation& sim, bool progress)
      : writer_(w), tty_(progress && isatty(STDERR_FILENO)), log_(progress), start_(Clock::now()) {
    energy_ = writer_.add_series({"energy",
                                  {"kinetic", "strain", "work_gravity", "work_walls", "damping_loss",
                                   "local_damping_loss", "plastic_loss", "fracture_loss", "contact_loss",
                                   "contact_energy", "balance_error"},
                                  {"J/m", "J/m", "J/m", "J/m", "J/m", "J/m", "J/m", "J/m", "J/m", "J/m", "-"}});
    for (const auto& m : sim.monitors()) {
      monitor_series_.push_back(writer_.add_series(
          {"monitors/" + m.name, {"ux", "uy", "vx", "vy", "ax", "ay"},
           {"m", "m", "m/s", "m/s", "m/s2", "m/s2"}}));
    }
    base_ = writer_.add_series({"base", {"ax", "ay"}, {"m/s2", "m/s2"}});
  }

  void on_history(const solver::Simulation& sim) override {
    const auto& e = sim.energy();
    writer_.append(energy_, e.time,
                   {e.kinetic, e.strain, e.work_gravity, e.work_walls, e.damping_loss,
                    e.local_damping_loss, e.plastic_loss, e.fracture_loss, e.contact_loss,
                    e.contact_energy, e.balance_error()});
    const double t = sim.history_time();
    for (std::size_t k = 0; k < monitor_series_.size(); ++k) {
      const auto d = sim.monitor_displacement(k), v = sim.monitor_velocity(k),
                 a = sim.monitor_acceleration(k);
      writer_.append(monitor_series_[k], t, {d.x(), d.y(), v.x(), v.y(), a.x(), a.y()});
    }
    const auto b = sim.base_acceleration();
    writer_.append(base_, t, {b.x(), b.y()});
    last_energy_error_ = e.balance_error();
  }

  void on_snapshot(const solver::Simulation& sim) override {
    sim.snapshot_fields(fields_);
    postproc::Snapshot s;
    s.time = sim.time();
    s.step = sim.total_steps();
    s.stage = sim.stage();
    s.count = sim.particles().size();
    s.position = fields_.position.data();
    s.displacement = fields_.displacement.data();
    s.velocity = fields_.velocity.data();
    s.stress = fields_.stress.data();
    s.strain = fields_.strain.data();
    s.rotation = fields_.rotation.data();
    if (!fields_.plastic_strain.empty()) {
      s.extra.push_back({"plastic_strain", "-", fields_.plastic_strain.data()});
      s.extra.push_back({"cut_bonds", "-", fields_.cut_bonds.data()});
    }
    if (!fields_.contacts.empty()) s.extra.push_back({"contacts", "-", fields_.contacts.data()});
    writer_.write_snapshot(s);
    ++snapshots_;
  }

  void on_progress(const solver::Simulation& sim, double t_end) override {
    if (!log_) return;
    const auto now = Clock::now();
    const double since = std::chrono::duration<double>(now - last_print_).count();
    if (since < (tty_ ? 0.2 : 5.0)) return;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    const double rate = static_cast<double>(sim.total_steps()) / std::max(elapsed, 1e-9);
    last_print_ = now;
    if (t_end <= 0.0) {  // geostatic: no known end
      std::fprintf(stderr, "%sgeostatic: step %lld, %.0f steps/s%s", tty_ ? "\r" : "",
                   static_cast<long long>(sim.step_count()), rate, tty_ ? "   " : "\n");
      return;
    }
    const double frac = std::min(1.0, sim.time() / t_end);
    const double remaining = (t_end - sim.time()) / sim.time_step().dt / std::max(rate, 1e-9);
    if (tty_) {
      const int width = 30, done = static_cast<int>(frac * width);
      std::string bar(static_cast<std::size_t>(done), '#');
      bar.resize(width, '.');
      std::fprintf(stderr, "\r[%s] t = %.3f / %.3f s  %.0f steps/s  ETA %.0f s   ", bar.c_str(),
                   sim.time(), t_end, rate, remaining);
    } else {
      std::fprintf(stderr, "t = %.3f / %.3f s (%.0f%%), %.0f steps/s, ETA %.0f s\n", sim.time(), t_end,
                   100.0 * frac, rate, remaining);
    }
  }

  void finish() {
    if (tty_) std::fprintf(stderr, "\n");
  }
  int snapshots() const { return snapshots_; }
  double energy_error() const { return last_energy_error_; }

 private:
  postproc::ResultsWriter& writer_;
  bool tty_, log_;
  Clock::time_point start_, last_print_{};
  int energy_ = 0, base_ = 0;
  std::vector<int> monitor_series_;
  solver::SnapshotFields fields_;
  int snapshots_ = 0;
  double last_energy_error_ = 0.0;
};


}  // namespace

postproc::RunHeader run_header(const Scene& scene, const geometry::ParticleLattice& lattice) {
  postproc::RunHeader h;
  h.code_version = git_describe();
  h.scene_toml = scene_to_toml(scene);
  h.scene_json = scene_to_json(scene).dump(2);
  for (const auto& m : scene.materials) h.material_names.push_back(m.name);
  h.zone_names = lattice.zone_names;
  for (std::size_t i = 0; i < lattice.size(); ++i) {
    h.kind.push_back(lattice.kind[i]);
    h.material.push_back(lattice.material[i]);
    h.zone.push_back(lattice.zone[i]);
    h.x0.push_back(lattice.position[i][0]);
    h.x0.push_back(lattice.position[i][1]);
    h.volume.push_back(lattice.site_area);
    h.mass.push_back(lattice.site_area *
                     scene.materials[static_cast<std::size_t>(lattice.material[i])].density);
  }
  return h;
}

nlohmann::json run_scene(const Scene& scene, const RunOptions& opt) {
  const auto t0 = Clock::now();
  std::filesystem::create_directories(opt.out_dir);
  // The geometry module turns the scene's rectangles or section into particles (and adds a
  // section's walls and named monitors to the scene the solver runs).
  const geometry::BuiltScene built = geometry::build_scene(scene);
  solver::Simulation sim(built.scene, built.lattice);
  const auto& dt = sim.time_step();
  std::fprintf(stderr,
               "embank run: %zu particles (%zu soil), %zu bonds; dt = %.4g s (%s limit; courant %.4g s, "
               "stability %.4g s, stable C = %.3f)\n",
               sim.particles().size(), sim.soil_count(), sim.elastic().bond_count() / 2, dt.dt,
               dt.limit.c_str(), dt.dt_courant, dt.dt_stability, dt.courant_critical);
  if (dt.limit == "fixed" && dt.dt > dt.dt_stability / 0.9) {
    std::fprintf(stderr,
                 "embank run: warning: the fixed dt = %.4g s exceeds the stability limit %.4g s of "
                 "this lattice and material; the run will likely go unstable\n",
                 dt.dt, dt.dt_stability / 0.9);
  }
  for (const auto& m : sim.monitors()) {
    std::fprintf(stderr, "  monitor %s -> particle %zu (%.3g m away)\n", m.name.c_str(), m.particle,
                 m.snap_distance);
  }
  const auto h5 = opt.out_dir / "results.h5";
  postproc::ResultsWriter writer(h5, run_header(scene, built.lattice));
  {
    // Which particle each monitor follows, for the post-processing (postproc/residual.h).
    nlohmann::json mp = nlohmann::json::object();
    for (const auto& m : sim.monitors()) mp[m.name] = m.particle;
    writer.set_attribute("monitor_particles", mp.dump());
  }
  RunObserver obs(writer, sim, opt.progress);
  // The lattice before gravity; without a geostatic stage the dynamic stage's first
  // snapshot is that state already.
  if (scene.geostatic.enabled) obs.on_snapshot(sim);

  nlohmann::json summary;
  summary["scene"] = scene.source.string();
  summary["code_version"] = git_describe();
  summary["particles"] = sim.particles().size();
  summary["soil_particles"] = sim.soil_count();
  summary["bonds"] = sim.elastic().bond_count() / 2;
  summary["dt_s"] = dt.dt;
  summary["dt"] = dt.dt;
  summary["dt_limit"] = dt.limit;
  summary["plastic"] = sim.plastic();
  summary["contact"] = sim.contact() != nullptr;
  summary["results"] = h5.string();
  summary["xdmf"] = writer.xdmf_path().string();
  const auto t_steps = Clock::now();
  try {
    if (scene.geostatic.enabled) {
      const auto g = sim.run_geostatic(&obs);
      summary["geostatic"] = {{"steps", g.steps},
                              {"converged", g.converged},
                              {"force_ratio", g.force_ratio},
                              {"kinetic_ratio", g.kinetic_ratio}};
      std::fprintf(stderr, "%sgeostatic: %lld steps, force ratio %.2e, kinetic ratio %.2e%s\n",
                   isatty(STDERR_FILENO) ? "\n" : "", static_cast<long long>(g.steps), g.force_ratio,
                   g.kinetic_ratio, g.converged ? "" : " (NOT converged: max_steps reached)");
    }
    sim.run_dynamic(&obs);
    obs.finish();
    writer.set_attribute("status", "completed");
  } catch (const RunError& e) {
    obs.finish();
    // Keep what happened: the last state, the histories and the diagnosis.
    try {
      obs.on_snapshot(sim);
    } catch (...) {
    }
    writer.set_attribute("status", "failed");
    writer.set_attribute("diagnosis", e.what());
    writer.close();
    throw;
  }
  const double step_wall = std::chrono::duration<double>(Clock::now() - t_steps).count();
  writer.close();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  summary["steps"] = sim.total_steps();
  summary["wall_s"] = wall;
  summary["snapshots"] = obs.snapshots();
  summary["energy_balance_error"] = obs.energy_error();
  summary["bonds_cut"] = sim.bonds_cut();
  summary["setup_wall_s"] = std::chrono::duration<double>(t_steps - t0).count();
  summary["stages_wall_s"] = step_wall;  // time stepping and output, without setup
  summary["particle_steps_per_s"] =
      static_cast<double>(sim.particles().size()) * static_cast<double>(sim.total_steps()) / step_wall;
  nlohmann::json mon = nlohmann::json::object();
  for (std::size_t k = 0; k < sim.monitors().size(); ++k) {
    const auto d = sim.monitor_displacement(k), v = sim.monitor_velocity(k);
    mon[sim.monitors()[k].name] = {{"ux_m", d.x()}, {"uy_m", d.y()}, {"vx_mps", v.x()}, {"vy_mps", v.y()},
                                   {"particle", sim.monitors()[k].particle},
                                   {"snap_distance_m", sim.monitors()[k].snap_distance}};
  }
  summary["monitors"] = mon;
  std::ofstream(opt.out_dir / "summary.json") << summary.dump(2) << "\n";
  return summary;
}

}  // namespace embank::app
