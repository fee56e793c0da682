#include "embank/solver/strength_reduction.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "embank/core/error.h"
#include "embank/solver/simulation.h"

namespace embank::solver {

Scene reduce_strength(const Scene& scene, double srf, const std::vector<std::string>& materials) {
  Scene s = scene;
  const double deg = std::numbers::pi / 180.0;
  for (auto& m : s.materials) {
    if (m.model != "drucker_prager") continue;
    if (!materials.empty() && std::find(materials.begin(), materials.end(), m.name) == materials.end()) continue;
    m.cohesion /= srf;
    m.friction_angle = std::atan(std::tan(m.friction_angle * deg) / srf) / deg;
    m.dilatancy_angle = std::min(m.dilatancy_angle, m.friction_angle);
  }
  return s;
}

namespace {

/// Stops a run (by throwing Runaway) once a soil particle has moved farther than `limit`.
struct Runaway {};
class RunawayWatch final : public Observer {
 public:
  explicit RunawayWatch(double limit) : limit_(limit) {}
  void on_progress(const Simulation& sim, double) override {
    const auto& ps = sim.particles();
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.is_soil(i) && (ps.x[i] - ps.x0[i]).squaredNorm() > limit_ * limit_) throw Runaway{};
  }

 private:
  double limit_;
};

StrengthReductionRun run_one(const Scene& base, const geometry::ParticleLattice& lattice, double srf,
                             const StrengthReductionOptions& opt, StrengthReductionResult* mechanism) {
  // mechanism is never null: the caller's result collects the failure mechanism.
  Scene s = reduce_strength(base, srf, opt.materials);
  s.geostatic.enabled = true;
  if (opt.max_steps > 0) s.geostatic.max_steps = opt.max_steps;
  Simulation sim(s, lattice);
  StrengthReductionRun r;
  r.srf = srf;
  const auto& ps = sim.particles();
  double y_lo = 1e300, y_hi = -1e300;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.is_soil(i)) continue;
    y_lo = std::min(y_lo, ps.x0[i].y());
    y_hi = std::max(y_hi, ps.x0[i].y());
  }
  RunawayWatch watch(opt.runaway_fraction * std::max(y_hi - y_lo, 1e-300));
  const std::int64_t steps_before = sim.total_steps();
  try {
    const GeostaticResult g = sim.run_geostatic(opt.runaway_fraction > 0.0 ? &watch : nullptr);
    r.failed = !g.converged;
  } catch (const Runaway&) {
    r.failed = true;
    r.runaway = true;
  }
  r.steps = sim.total_steps() - steps_before;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.is_soil(i)) r.max_displacement = std::max(r.max_displacement, (ps.x[i] - ps.x0[i]).norm());
  // Each failed run is closer to the factor of safety than the previous failed one (the
  // bisection narrows), so the last one kept is the mechanism nearest to failure onset.
  if (r.failed) {
    mechanism->mechanism_displacement.resize(ps.size());
    for (std::size_t i = 0; i < ps.size(); ++i) mechanism->mechanism_displacement[i] = (ps.x[i] - ps.x0[i]).norm();
    mechanism->mechanism_plastic_strain = sim.plastic() ? sim.plastic_state().equivalent : std::vector<double>(ps.size(), 0.0);
  }
  mechanism->particles = ps.size();
  return r;
}

}  // namespace

StrengthReductionResult strength_reduction(const Scene& scene, const geometry::ParticleLattice& lattice,
                                           const StrengthReductionOptions& opt) {
  bool any = false;
  for (const auto& m : scene.materials) {
    if (m.model != "drucker_prager") continue;
    if (opt.materials.empty() || std::find(opt.materials.begin(), opt.materials.end(), m.name) != opt.materials.end())
      any = true;
  }
  if (!any) {
    throw InputError(scene.source.string(), 0, "materials",
                     "strength reduction needs at least one drucker_prager material to reduce");
  }
  StrengthReductionResult res;
  res.criterion =
      "non-convergence of the geostatic stage (force ratio and kinetic ratio not under their "
      "tolerances within max_steps)";
  if (opt.runaway_fraction > 0.0)
    res.criterion += ", or runaway displacement (a soil particle moves more than " +
                     std::to_string(opt.runaway_fraction) + " x the soil height)";
  auto run = [&](double srf) {
    StrengthReductionRun r = run_one(scene, lattice, srf, opt, &res);
    res.total_steps += r.steps;
    res.runs.push_back(r);
    return r;
  };
  double lo = opt.srf_low, hi = opt.srf_high;
  if (run(lo).failed) {
    throw InputError(scene.source.string(), 0, "srf_low",
                     "the section already fails at SRF = " + std::to_string(lo) + ": lower srf_low");
  }
  if (!run(hi).failed) {
    throw InputError(scene.source.string(), 0, "srf_high",
                     "the section is still stable at SRF = " + std::to_string(hi) + ": raise srf_high");
  }
  while (hi - lo > opt.resolution) {
    const double mid = 0.5 * (lo + hi);
    if (run(mid).failed) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  res.srf_stable = lo;
  res.srf_failed = hi;
  res.fos = 0.5 * (lo + hi);
  return res;
}

}  // namespace embank::solver
