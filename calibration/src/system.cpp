#include "embank/calibration/system.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <mutex>
#include <thread>

#include "embank/core/error.h"
#include "embank/geometry/build.h"
#include "embank/seismic/base_motion.h"
#include "embank/solver/simulation.h"
#include "fit_util.h"

namespace embank::calibration {
namespace {

using Clock = std::chrono::steady_clock;

/// Linear interpolation in (xs, ys), xs increasing; clamped at the ends.
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty()) return std::nan("");
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  const auto j = static_cast<std::size_t>(it - xs.begin());
  const double s = (x - xs[j - 1]) / (xs[j] - xs[j - 1]);
  return ys[j - 1] + s * (ys[j] - ys[j - 1]);
}

/// Records the displacement histories of the monitors the observations need, relative to
/// the base (a particle of the first moving wall; absolute without one), all at the same
/// time level (positions at step n).
class HistoryRecorder : public solver::Observer {
 public:
  HistoryRecorder(std::vector<std::size_t> particles, long base) : particles_(std::move(particles)), base_(base) {
    values_.resize(particles_.size());
  }
  void on_history(const solver::Simulation& sim) override {
    const double t = sim.time();
    if (!time_.empty() && t <= time_.back()) return;  // the stage end repeats the last row
    time_.push_back(t);
    const auto& ps = sim.particles();
    const solver::Vec2 b = base_ >= 0 ? solver::Vec2(ps.x[static_cast<std::size_t>(base_)] -
                                                     ps.x_ref[static_cast<std::size_t>(base_)])
                                      : solver::Vec2::Zero();
    for (std::size_t k = 0; k < particles_.size(); ++k) {
      const solver::Vec2 d = ps.x[particles_[k]] - ps.x_ref[particles_[k]] - b;
      values_[k][0].push_back(d.x());
      values_[k][1].push_back(d.y());
    }
  }
  const std::vector<double>& time() const { return time_; }
  const std::vector<double>& series(std::size_t k, int comp) const { return values_[k][static_cast<std::size_t>(comp)]; }

 private:
  std::vector<std::size_t> particles_;
  long base_;
  std::vector<double> time_;
  std::vector<std::array<std::vector<double>, 2>> values_;
};

/// One case built at one resolution (in the calling thread: gmsh is not thread-safe).
struct Prepared {
  geometry::BuiltScene built;
  std::vector<std::size_t> observations;  ///< indices into problem.observations of this run
};

void apply_parameters(const SystemProblem& p, const std::vector<double>& x, Scene& s) {
  for (std::size_t k = 0; k < p.parameters.size(); ++k) {
    const auto& par = p.parameters[k];
    if (par.kind == ParameterKind::kDamping) {
      s.damping.ratio = x[k];
      continue;
    }
    auto& m = s.materials[static_cast<std::size_t>(s.material_index(par.material))];
    if (par.kind == ParameterKind::kCohesion) m.cohesion = x[k];
    if (par.kind == ParameterKind::kFriction) {
      m.friction_angle = x[k];
      m.dilatancy_angle = std::min(m.dilatancy_angle, x[k]);  // psi <= phi
    }
  }
}

/// Runs the simulations of many parameter vectors at one resolution.
class Evaluator {
 public:
  Evaluator(const SystemProblem& p, double l0, int threads, bool verbose)
      : problem_(p), threads_(std::max(threads, 1)), verbose_(verbose) {
    for (std::size_t r = 0; r < p.runs.size(); ++r) {
      Scene s = p.runs[r].scene;
      if (l0 > 0.0) s.lattice.l0 = l0;
      for (auto& w : s.walls) scale_motion(w.motion, p.runs[r].motion_scale);
      scale_motion(s.geometry.base.motion, p.runs[r].motion_scale);
      Prepared prep{geometry::build_scene(s), {}};
      // Record and synthetic motions once per run, not per simulation: the solver reads no files.
      seismic::resolve_motions(prep.built.scene);
      for (std::size_t i = 0; i < p.observations.size(); ++i) {
        if (p.observations[i].run != r) continue;
        prep.observations.push_back(i);
        if (p.observations[i].type == ObservationType::kProfile) continue;
        // Monitors are known only now: a section adds its named points.
        bool found = false;
        std::string names;
        for (const auto& m : prep.built.scene.monitors) {
          found = found || m.name == p.observations[i].monitor;
          names += (names.empty() ? "" : ", ") + m.name;
        }
        if (!found) {
          throw InputError(p.runs[r].scene.source.string(), 0, "observations[" + std::to_string(i) + "].monitor",
                           "no monitor '" + p.observations[i].monitor + "' in the scene of run '" + p.runs[r].label +
                               "' (monitors: " + names + ")");
        }
      }
      prepared_.push_back(std::move(prep));
    }
    for (const auto& o : p.observations) total_ += o.type == ObservationType::kResidual ? 1 : o.value.size();
  }

  std::size_t size() const { return total_; }
  std::int64_t simulations() const { return simulations_.load(); }

  /// Simulated observations of each x (concatenated in observation order). Throws the first
  /// failure (RunError for an unstable run).
  std::vector<std::vector<double>> simulate(const std::vector<std::vector<double>>& xs) {
    const std::size_t nr = prepared_.size(), tasks = xs.size() * nr;
    std::vector<std::vector<std::vector<double>>> part(xs.size(), std::vector<std::vector<double>>(nr));
    std::atomic<std::size_t> next{0};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&] {
      omp_set_num_threads(1);  // this thread's ICV: each simulation runs single-threaded
      for (std::size_t t = next++; t < tasks; t = next++) {
        try {
          part[t / nr][t % nr] = run_one(t % nr, xs[t / nr]);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      }
    };
    const auto nthreads = std::min<std::size_t>(static_cast<std::size_t>(threads_), tasks);
    std::vector<std::thread> pool;
    for (std::size_t k = 1; k < nthreads; ++k) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    simulations_ += static_cast<std::int64_t>(tasks);
    if (error) std::rethrow_exception(error);
    std::vector<std::vector<double>> out(xs.size(), std::vector<double>(total_));
    for (std::size_t j = 0; j < xs.size(); ++j) {
      for (std::size_t r = 0; r < nr; ++r) {
        std::size_t q = 0;
        for (std::size_t i : prepared_[r].observations) {
          const std::size_t off = offset(i), len = length(i);
          for (std::size_t m = 0; m < len; ++m) out[j][off + m] = part[j][r][q++];
        }
      }
    }
    return out;
  }

  std::size_t offset(std::size_t obs) const {
    std::size_t off = 0;
    for (std::size_t i = 0; i < obs; ++i) off += length(i);
    return off;
  }
  std::size_t length(std::size_t obs) const {
    const auto& o = problem_.observations[obs];
    return o.type == ObservationType::kResidual ? 1 : o.value.size();
  }

 private:
  static void scale_motion(MotionSpec& m, double s) {
    m.amplitude *= s;
    for (auto& row : m.table) row.second *= s;
  }

  std::vector<double> run_one(std::size_t r, const std::vector<double>& x) const {
    const auto t0 = Clock::now();
    const Prepared& prep = prepared_[r];
    Scene s = prep.built.scene;
    apply_parameters(problem_, x, s);
    solver::Simulation sim(s, prep.built.lattice);
    auto monitor_index = [&](const std::string& name) {
      for (std::size_t k = 0; k < sim.monitors().size(); ++k)
        if (sim.monitors()[k].name == name) return k;
      throw InputError("", 0, name, "no monitor '" + name + "' in the scene");
    };
    std::vector<std::size_t> mons;
    for (std::size_t i : prep.observations) {
      if (problem_.observations[i].type != ObservationType::kProfile) {
        mons.push_back(sim.monitors()[monitor_index(problem_.observations[i].monitor)].particle);
      }
    }
    const auto& ps = sim.particles();
    long base = -1;
    for (std::size_t i = 0; i < ps.size() && base < 0; ++i) {
      if (!ps.is_soil(i) && s.walls[static_cast<std::size_t>(ps.wall[i])].motion.type != MotionType::kFixed) {
        base = static_cast<long>(i);
      }
    }
    HistoryRecorder rec(mons, base);
    // Surface particles at the start of the first dynamic stage: the highest soil particle
    // of each l0-wide column.
    std::vector<std::size_t> surface;
    const auto take_surface = [&] {
      const double l0 = s.lattice.l0;
      std::map<long, std::size_t> top;
      for (std::size_t i = 0; i < ps.size(); ++i) {
        if (!ps.is_soil(i)) continue;
        const long bin = std::lround(std::floor(ps.x[i].x() / l0));
        auto it = top.find(bin);
        if (it == top.end() || ps.x[i].y() > ps.x[it->second].y()) top[bin] = i;
      }
      for (const auto& [bin, i] : top) surface.push_back(i);
    };
    // The scene's stages ([[stages]], or [geostatic] then [time]); the histories are
    // recorded from the first dynamic stage on, on its clock.
    bool surface_taken = false;
    for (const StageSpec& st : s.run_stages()) {
      const bool geostatic = st.type == StageType::kGeostatic;
      if (!geostatic && !surface_taken) {
        take_surface();
        surface_taken = true;
      }
      sim.run_stage(st, geostatic ? nullptr : &rec);
    }
    if (!surface_taken) take_surface();

    std::vector<double> out;
    std::size_t m = 0;
    for (std::size_t i : prep.observations) {
      const auto& o = problem_.observations[i];
      if (o.type == ObservationType::kProfile) {
        std::vector<double> xs, uy;
        for (std::size_t k : surface) {
          xs.push_back(ps.x_ref[k].x());
          const double by = base >= 0 ? ps.x[static_cast<std::size_t>(base)].y() -
                                            ps.x_ref[static_cast<std::size_t>(base)].y()
                                      : 0.0;
          uy.push_back(ps.x[k].y() - ps.x_ref[k].y() - by);
        }
        for (double xq : o.at) out.push_back(interpolate(xs, uy, xq));
        continue;
      }
      const auto& series = rec.series(m++, o.component);
      if (o.type == ObservationType::kResidual) {
        out.push_back(series.back());
      } else {
        for (double tq : o.at) out.push_back(interpolate(rec.time(), series, tq));
      }
    }
    if (verbose_) {
      std::string xs;
      for (double v : x) {
        char b[32];
        std::snprintf(b, sizeof b, "%s%.6g", xs.empty() ? "" : ", ", v);
        xs += b;
      }
      std::fprintf(stderr, "calibrate: run %zu (%s) at [%s]: %zu particles, %.2f s\n", r,
                   problem_.runs[r].label.c_str(), xs.c_str(), ps.size(),
                   std::chrono::duration<double>(Clock::now() - t0).count());
    }
    return out;
  }

  const SystemProblem& problem_;
  int threads_;
  bool verbose_;
  std::vector<Prepared> prepared_;
  std::size_t total_ = 0;
  std::atomic<std::int64_t> simulations_{0};
};

std::vector<double> measured_of(const SystemProblem& p, std::vector<double>* sigma) {
  std::vector<double> out;
  for (const auto& o : p.observations) {
    for (double v : o.value) {
      out.push_back(v);
      if (sigma) sigma->push_back(o.sigma_m);
    }
  }
  return out;
}

/// Residuals (sim - measured) / sigma with the Jacobian by central differences, the
/// perturbed simulations run concurrently. Simulated values are cached per x, so that the
/// covariance step at the optimum does not rerun what the last iteration ran.
class SystemCost : public ceres::CostFunction {
 public:
  SystemCost(Evaluator& ev, const SystemProblem& p, const SystemOptions& opt) : ev_(ev), problem_(p), opt_(opt) {
    measured_ = measured_of(p, &sigma_);
    set_num_residuals(static_cast<int>(measured_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(p.parameters.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::size_t np = problem_.parameters.size();
    const std::vector<double> x(parameters[0], parameters[0] + np);
    std::vector<std::vector<double>> xs{x};
    std::vector<double> lo(np), hi(np);
    const bool jac = jacobians != nullptr && jacobians[0] != nullptr;
    if (jac) {
      for (std::size_t k = 0; k < np; ++k) {
        const auto& par = problem_.parameters[k];
        const double typical = 0.5 * (std::abs(par.lower) + std::abs(par.upper));
        const double h = opt_.relative_step * std::max(std::abs(x[k]), typical > 0.0 ? typical : 1.0);
        lo[k] = std::max(par.lower, x[k] - h);
        hi[k] = std::min(par.upper, x[k] + h);
        auto a = x, b = x;
        a[k] = hi[k];
        b[k] = lo[k];
        xs.push_back(a);
        xs.push_back(b);
      }
    }
    std::vector<std::vector<double>> sims;
    try {
      sims = simulate_cached(xs);
    } catch (const RunError& e) {
      std::fprintf(stderr, "calibrate: a run failed (%s); Ceres rejects this step\n", e.what());
      return false;
    }
    for (std::size_t i = 0; i < measured_.size(); ++i) residuals[i] = (sims[0][i] - measured_[i]) / sigma_[i];
    if (jac) {
      for (std::size_t k = 0; k < np; ++k) {
        for (std::size_t i = 0; i < measured_.size(); ++i) {
          jacobians[0][i * np + k] = (sims[1 + 2 * k][i] - sims[2 + 2 * k][i]) / (sigma_[i] * (hi[k] - lo[k]));
        }
      }
    }
    return true;
  }

  std::vector<std::vector<double>> simulate_cached(const std::vector<std::vector<double>>& xs) const {
    std::vector<std::vector<double>> todo;
    for (const auto& x : xs)
      if (!cache_.count(x) && std::find(todo.begin(), todo.end(), x) == todo.end()) todo.push_back(x);
    if (!todo.empty()) {
      const auto got = ev_.simulate(todo);
      for (std::size_t j = 0; j < todo.size(); ++j) cache_[todo[j]] = got[j];
    }
    std::vector<std::vector<double>> out;
    for (const auto& x : xs) out.push_back(cache_.at(x));
    return out;
  }

 private:
  Evaluator& ev_;
  const SystemProblem& problem_;
  const SystemOptions& opt_;
  std::vector<double> measured_, sigma_;
  mutable std::map<std::vector<double>, std::vector<double>> cache_;
};

double half_sum_squares(const std::vector<double>& sim, const std::vector<double>& meas,
                        const std::vector<double>& sigma) {
  double c = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) c += 0.5 * std::pow((sim[i] - meas[i]) / sigma[i], 2);
  return c;
}

}  // namespace

std::string SystemParameter::name() const {
  if (kind == ParameterKind::kDamping) return "h";
  return material + (kind == ParameterKind::kCohesion ? ".c_pa" : ".phi_deg");
}

void check_system_problem(const SystemProblem& p) {
  if (p.parameters.empty()) throw InputError("", 0, "parameters", "at least one parameter to fit");
  if (p.runs.empty()) throw InputError("", 0, "runs", "at least one run (scene)");
  if (p.observations.empty()) throw InputError("", 0, "observations", "at least one observation");
  for (std::size_t k = 0; k < p.parameters.size(); ++k) {
    const auto& par = p.parameters[k];
    const std::string key = "parameters[" + std::to_string(k) + "]";
    if (!(par.upper > par.lower)) throw InputError("", 0, key, "expected upper > lower");
    if (par.kind == ParameterKind::kDamping) {
      if (par.lower < 0.0 || par.upper >= 1.0) throw InputError("", 0, key, "h bounds must lie in [0, 1)");
      continue;
    }
    if (par.kind == ParameterKind::kCohesion && par.lower < 0.0) throw InputError("", 0, key, "c must be >= 0");
    if (par.kind == ParameterKind::kFriction && (par.lower < 0.0 || par.upper >= 90.0)) {
      throw InputError("", 0, key, "phi bounds must lie in [0, 90)");
    }
    for (const auto& run : p.runs) {
      const int mi = run.scene.material_index(par.material);
      if (mi < 0 || run.scene.materials[static_cast<std::size_t>(mi)].model != "drucker_prager") {
        throw InputError("", 0, key + ".material",
                         "'" + par.material + "' is not a drucker_prager material of the scene " +
                             run.scene.source.string());
      }
    }
  }
  for (std::size_t s = 0; s < p.starts.size(); ++s) {
    if (p.starts[s].size() != p.parameters.size()) throw InputError("", 0, "starts", "one value per parameter");
    for (std::size_t k = 0; k < p.parameters.size(); ++k) {
      if (p.starts[s][k] < p.parameters[k].lower || p.starts[s][k] > p.parameters[k].upper) {
        throw InputError("", 0, "parameters[" + std::to_string(k) + "].start",
                         "start " + std::to_string(s) + " lies outside the bounds");
      }
    }
  }
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    const auto& o = p.observations[i];
    const std::string key = "observations[" + std::to_string(i) + "]";
    if (o.run >= p.runs.size()) throw InputError("", 0, key + ".run", "no such run");
    if (!(o.sigma_m > 0.0)) throw InputError("", 0, key + ".sigma", "expected > 0");
    if (o.type == ObservationType::kResidual && o.value.size() != 1) throw InputError("", 0, key, "one value");
    if (o.type != ObservationType::kResidual && (o.value.empty() || o.value.size() != o.at.size())) {
      throw InputError("", 0, key, "as many values as points");
    }
  }
}

std::vector<double> simulate_observations(const SystemProblem& problem, const std::vector<double>& x, double l0,
                                          int threads) {
  Evaluator ev(problem, l0, threads, false);
  return ev.simulate({x})[0];
}

SystemResult calibrate_system(const SystemProblem& problem, const SystemOptions& opt) {
  check_system_problem(problem);
  if (problem.starts.empty()) throw InputError("", 0, "starts", "at least one starting point");
  const auto t0 = Clock::now();
  SystemResult out;
  out.l0_iterations = opt.l0_iterations > 0.0 ? opt.l0_iterations : problem.runs[0].scene.lattice.l0;
  out.l0_final = opt.l0_final > 0.0 ? opt.l0_final : problem.runs[0].scene.lattice.l0;
  Evaluator ev(problem, opt.l0_iterations, opt.threads, opt.verbose);
  std::vector<double> sigma;
  const auto measured = measured_of(problem, &sigma);
  const std::size_t np = problem.parameters.size();
  std::vector<std::string> names;
  for (const auto& par : problem.parameters) names.push_back(par.name());

  int best = -1;
  std::vector<double> before;
  for (std::size_t s = 0; s < problem.starts.size(); ++s) {
    std::vector<double> x = problem.starts[s];
    auto* cost = new SystemCost(ev, problem, opt);
    ceres::Problem cp;
    cp.AddResidualBlock(cost, nullptr, x.data());
    for (std::size_t k = 0; k < np; ++k) {
      cp.SetParameterLowerBound(x.data(), static_cast<int>(k), problem.parameters[k].lower);
      cp.SetParameterUpperBound(x.data(), static_cast<int>(k), problem.parameters[k].upper);
    }
    auto so = detail::solver_options(opt.max_iterations);
    so.function_tolerance = 1e-8;
    so.parameter_tolerance = 1e-6;
    so.gradient_tolerance = 1e-12;
    FitResult fit;
    fit.names = names;
    fit.start = x;
    for (const auto& par : problem.parameters) {
      fit.lower.push_back(par.lower);
      fit.upper.push_back(par.upper);
    }
    if (s == 0) before = cost->simulate_cached({x})[0];
    ceres::Solver::Summary summary;
    ceres::Solve(so, &cp, &summary);
    detail::fill_summary(summary, fit);
    fit.values = x;
    detail::fill_covariance(cp, x.data(), static_cast<int>(np), static_cast<int>(measured.size()),
                            summary.final_cost, fit);
    std::fprintf(stderr, "calibrate: start %zu: cost %.6g -> %.6g in %d iterations (%s)\n", s, fit.cost_initial,
                 fit.cost_final, fit.iterations, summary.message.c_str());
    out.starts.push_back(fit);
    if (best < 0 || fit.cost_final < out.starts[static_cast<std::size_t>(best)].cost_final) best = static_cast<int>(s);
  }
  out.best = out.starts[static_cast<std::size_t>(best)];
  if (problem.starts.size() > 1) {
    // Starts that end at different optima with similar costs mean the fit is not unique.
    for (const auto& f : out.starts) {
      for (std::size_t k = 0; k < np; ++k) {
        const double se = k < out.best.std_error.size() ? out.best.std_error[k] : 0.0;
        if (f.cost_final <= 1.5 * out.best.cost_final + 1e-12 && se > 0.0 &&
            std::abs(f.values[k] - out.best.values[k]) > 3.0 * se) {
          out.best.warnings.push_back("starts end at different optima of similar cost for " + names[k] +
                                      ": the fit is not unique");
          k = np;
        }
      }
    }
  }
  Evaluator ev_after(problem, opt.l0_iterations, opt.threads, false);
  const auto after = ev_after.simulate({out.best.values})[0];
  out.rms_iterations = std::sqrt(2.0 * half_sum_squares(after, measured, sigma) / static_cast<double>(measured.size()));
  std::vector<double> fine;
  if (opt.final_check) {
    Evaluator ev_fine(problem, opt.l0_final, opt.threads, opt.verbose);
    fine = ev_fine.simulate({out.best.values})[0];
    out.cost_final_check = half_sum_squares(fine, measured, sigma);
    out.rms_final_check = std::sqrt(2.0 * out.cost_final_check / static_cast<double>(measured.size()));
    out.simulations += ev_fine.simulations();
  }
  out.simulations += ev.simulations() + ev_after.simulations();
  // Observed against fitted, per observation.
  out.observed_vs_fitted = nlohmann::json::array();
  std::size_t off = 0;
  for (const auto& o : problem.observations) {
    const std::size_t len = o.type == ObservationType::kResidual ? 1 : o.value.size();
    auto slice = [&](const std::vector<double>& v) {
      return v.empty() ? std::vector<double>{} : std::vector<double>(v.begin() + static_cast<long>(off),
                                                                     v.begin() + static_cast<long>(off + len));
    };
    const char* type = o.type == ObservationType::kHistory ? "history"
                       : o.type == ObservationType::kResidual ? "residual" : "profile";
    nlohmann::json j = {{"label", o.label},     {"type", type},
                        {"run", o.run},         {"monitor", o.monitor},
                        {"sigma_m", o.sigma_m}, {"measured_m", o.value},
                        {"before_m", slice(before)}, {"after_m", slice(after)}};
    if (o.type == ObservationType::kHistory) j["t_s"] = o.at;
    if (o.type == ObservationType::kProfile) j["x_m"] = o.at;
    if (o.type != ObservationType::kProfile) j["component"] = o.component == 0 ? "ux" : "uy";
    if (!fine.empty()) j["final_check_m"] = slice(fine);
    out.observed_vs_fitted.push_back(j);
    off += len;
  }
  out.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

nlohmann::json to_json(const SystemResult& r) {
  nlohmann::json j = to_json(r.best);
  j["simulations"] = r.simulations;
  j["wall_s"] = r.wall_s;
  j["l0_iterations_m"] = r.l0_iterations;
  j["l0_final_m"] = r.l0_final;
  j["cost_final_check"] = r.cost_final_check;
  j["rms_final_check"] = r.rms_final_check;
  j["rms_iterations"] = r.rms_iterations;
  j["starts"] = nlohmann::json::array();
  for (const auto& s : r.starts) {
    nlohmann::json sj = {{"start", nlohmann::json::object()}, {"parameters", nlohmann::json::object()}};
    for (std::size_t k = 0; k < s.names.size(); ++k) {
      sj["start"][s.names[k]] = s.start[k];
      sj["parameters"][s.names[k]] = s.values[k];
    }
    sj["cost_initial"] = s.cost_initial;
    sj["cost_final"] = s.cost_final;
    sj["iterations"] = s.iterations;
    sj["termination"] = s.termination;
    j["starts"].push_back(sj);
  }
  j["observed_vs_fitted"] = r.observed_vs_fitted;
  return j;
}

}  // namespace embank::calibration
