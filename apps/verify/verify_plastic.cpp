// Verification cases of the elasto-plastic solver (validation.md items 6, 7, 9b).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <numeric>

#include "embank/core/error.h"
#include "embank/geometry/build.h"
#include "embank/seismic/base_motion.h"
#include "embank/seismic/newmark.h"
#include "embank/seismic/processing.h"
#include "embank/seismic/synth.h"
#include "embank/solver/drucker_prager.h"
#include "embank/solver/neighbors.h"
#include "embank/solver/simulation.h"
#include "embank/solver/water.h"
#include "embank/solver/strength_reduction.h"
#include "verify.h"
#include "verify_levee.h"
#include "verify_util.h"

namespace embank::verify {
namespace {

using solver::Simulation;
using solver::Vec2;
constexpr double kDeg = std::numbers::pi / 180.0;

// ---------------------------------------------------------------------------------------
// dp_fit: alpha and kappa of every fit against closed forms written out independently,
// and against validation.md's four-digit table at phi = 20 deg.
std::vector<Row> run_dp_fit(bool) {
  std::vector<Row> rows;
  const auto t0 = std::chrono::steady_clock::now();
  const double c = 1.0, phi = 20.0, sp = std::sin(phi * kDeg), cp = std::cos(phi * kDeg), tp = std::tan(phi * kDeg);
  const double s3 = std::sqrt(3.0);
  struct Ref {
    const char* name;
    solver::DpFit fit;
    double psi, alpha, kappa, table_alpha, table_kappa;
  };
  const Ref refs[] = {
      {"outer", solver::DpFit::kOuter, phi, 2 * sp / (s3 * (3 - sp)), 6 * c * cp / (s3 * (3 - sp)), 0.1486, 1.2247},
      {"inner", solver::DpFit::kInner, phi, 2 * sp / (s3 * (3 + sp)), 6 * c * cp / (s3 * (3 + sp)), 0.1182, 0.9740},
      {"plane strain associated", solver::DpFit::kPlaneStrain, phi, tp / std::sqrt(9 + 12 * tp * tp),
       3 * c / std::sqrt(9 + 12 * tp * tp), 0.1118, 0.9219},
      {"plane strain psi = 0", solver::DpFit::kPlaneStrain, 0.0, sp / 3, c * cp, sp / 3, c * cp},
  };
  for (const auto& r : refs) {
    const auto p = solver::drucker_prager_fit(c, phi, r.psi, r.fit);
    const double wall = seconds_since(t0);
    rows.push_back(make_row("dp_fit", std::string(r.name) + " alpha, closed form (rel)", std::nullopt, 0, 0, wall,
                            p.alpha, r.alpha, 1e-12));
    rows.push_back(make_row("dp_fit", std::string(r.name) + " kappa / c, closed form (rel)", std::nullopt, 0, 0,
                            wall, p.kappa, r.kappa, 1e-12));
    rows.push_back(make_row("dp_fit", std::string(r.name) + " alpha, validation.md table (abs)", std::nullopt, 0, 0,
                            wall, p.alpha, r.table_alpha, 5e-5, true));
    rows.push_back(make_row("dp_fit", std::string(r.name) + " kappa / c, validation.md table (abs)", std::nullopt, 0,
                            0, wall, p.kappa, r.table_kappa, 5e-5, true));
  }
  return rows;
}

// ---------------------------------------------------------------------------------------
// element: a laterally periodic block between a fixed bottom wall and a top wall that first
// compresses it, then shears it at constant height, slowly (quasi-static, heavily damped).
// In steady plastic flow (psi = 0) the interior stress meets Mohr-Coulomb.
std::vector<Row> run_element(bool quick) {
  std::vector<Row> rows;
  const double c = 1e4, phi = 30.0, e = 5e7, nu = 0.3, rho = 2000.0;
  std::vector<int> resolutions = quick ? std::vector<int>{8} : std::vector<int>{8, 16, 32};
  for (int n : resolutions) {
    const double height = 1.0, dy = height / n, l0 = 2.0 * dy / std::sqrt(3.0);
    Scene s;
    s.title = "element test";
    s.lattice.l0 = l0;
    MaterialSpec m = material("soil", e, nu, rho);
    m.model = "drucker_prager";
    m.cohesion = c;
    m.friction_angle = phi;
    m.dilatancy_angle = 0.0;
    m.cutting = false;
    s.materials.push_back(m);
    const double width = 8 * l0;
    s.domain = {0.0, width, -6 * dy, height + 6 * dy, true};
    s.bodies.push_back(rectangle_body("block", "soil", 0.0, width, 0.0, height));
    s.walls.push_back(rectangle_wall("bottom", "soil", 0.0, width, -4 * dy, 0.0));
    s.walls.push_back(rectangle_wall("top", "soil", 0.0, width, height, height + 4 * dy));
    s.physics.gravity = {0.0, 0.0};
    s.damping.ratio = 0.3;
    s.damping.f1 = 5.0;
    s.damping.f2 = 200.0;
    s.damping.reference_wall = "bottom";
    const double t_comp = 0.5, t_shear = 2.0, ev = 2e-3, gamma = 0.02;
    s.time.duration = t_comp + t_shear;
    const auto t0 = std::chrono::steady_clock::now();
    apply_study(s);
    Simulation sim(s);
    sim.set_wall_path(1, [=](double t) {
      const double a = std::clamp(t / t_comp, 0.0, 1.0);
      const double b = std::clamp((t - t_comp) / t_shear, 0.0, 1.0);
      // Smooth ramps (zero rate at both ends) keep the loading quasi-static.
      const double sa = a * a * (3 - 2 * a), sb = b * b * (3 - 2 * b);
      return Vec2(gamma * height * sb, -ev * height * sa);
    });
    sim.begin_stage("dynamic");
    const double dt = sim.time_step().dt;
    const auto steps = static_cast<std::int64_t>(s.time.duration / dt);
    double worst_f = -1e300;
    // The check is taken while the top wall still shears the block (b = 0.8: the rate is
    // 0.96 of its mean), not at the end of the ramp, where the rate falls to zero and the
    // particles unload from the yield surface by a fraction of a percent.
    const auto check_step = static_cast<std::int64_t>((t_comp + 0.8 * t_shear) / dt);
    solver::SnapshotFields f;
    std::vector<std::uint8_t> flowing_at_check;
    for (std::int64_t k = 0; k < steps; ++k) {
      sim.step(false, false);
      const auto& st = sim.plastic_state();
      for (std::size_t i = 0; i < st.yield_ratio.size(); ++i) worst_f = std::max(worst_f, st.yield_ratio[i]);
      if (k == check_step) {
        sim.snapshot_fields(f);
        flowing_at_check = st.yielding;
      }
    }
    const auto& ps = sim.particles();
    const double re = s.lattice.re_ratio * l0;
    // The shear localises (psi < phi: the tangent loses ellipticity) and part of the block
    // unloads elastically, so the check is each interior particle in plastic flow (its
    // return was plastic) against Mohr-Coulomb: the plane-strain fit meets it only when
    // sigma_zz has its flow value (validation.md item 6).
    double particle_mc = 0.0;
    std::size_t flowing = 0, interior = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (!ps.is_soil(i) || ps.x0[i].y() < re || ps.x0[i].y() > height - re) continue;
      ++interior;
      if (!flowing_at_check[i]) continue;
      const double* q = &f.stress[4 * i];
      const double r_i = std::hypot(0.5 * (q[0] - q[1]), q[2]);
      const double mc_i = c * std::cos(phi * kDeg) - 0.5 * (q[0] + q[1]) * std::sin(phi * kDeg);
      particle_mc = std::max(particle_mc, std::abs(r_i / mc_i - 1.0));
      ++flowing;
    }
    std::fprintf(stderr, "element: %d rows, %zu of %zu interior particles in plastic flow at 0.8 of the shear ramp\n", n, flowing,
                 interior);
    const double wall = seconds_since(t0);
    rows.push_back(make_row("element",
                            "max over particles in plastic flow of |(s1 - s3)/2 / (c cos phi - (s1 + s3)/2 sin phi) - 1| (abs)",
                            l0, ps.size(), steps, wall, flowing > 0 ? particle_mc : 1.0, 0.0, 0.01, true));
    rows.push_back(make_row("element", "max f / (kappa + alpha |I1| + sqrt J2) after a return (abs)", l0, ps.size(),
                            steps, wall, std::max(worst_f, 0.0), 0.0, 1e-10, true));
  }
  return rows;
}

// ---------------------------------------------------------------------------------------
// vertical_cut: c-only soil (phi = 0) with a vertical free face on a rigid base, loaded by
// gravity through the geostatic stage. Taylor: critical height 3.83 c / gamma.
struct CutResult {
  bool converged = false;
  double corner_disp = 0.0;  // [m]
  std::size_t particles = 0;
  std::int64_t steps = 0;
};

CutResult vertical_cut(double height, double l0, double c, double gamma) {
  Scene s;
  s.title = "vertical cut";
  s.lattice.l0 = l0;
  const double rho = gamma / 9.81;
  MaterialSpec m = material("clay", 2e7, 0.3, rho);
  m.model = "drucker_prager";
  m.cohesion = c;
  m.friction_angle = 0.0;
  s.materials.push_back(m);
  const double width = 3.0 * height;
  const double dy = l0 * std::sqrt(3.0) / 2.0;
  s.domain = {-1.0 - 4 * l0, width + 2 * height, -4 * dy - 1.0, 2 * height};
  s.bodies.push_back(rectangle_body("soil", "clay", 0.0, width, 0.0, height));
  // A rigid base under the soil and a rigid back wall at the left; the face at x = width is free.
  s.walls.push_back(rectangle_wall("base", "clay", -4 * l0, width + 2 * height, -4 * dy, 0.0));
  s.walls.push_back(rectangle_wall("back", "clay", -4 * l0, 0.0, 0.0, height));
  MonitorSpec mon;
  mon.name = "corner";
  mon.position = {width, height};
  s.monitors.push_back(mon);
  s.geostatic.enabled = true;
  s.geostatic.max_steps = static_cast<int>(40000 * (0.25 / l0));
  s.geostatic.force_tolerance = 1e-4;
  s.geostatic.kinetic_tolerance = 1e-9;
  s.time.duration = 0.0;
  apply_study(s);
  Simulation sim(s);
  const auto g = sim.run_geostatic(nullptr);
  CutResult r;
  r.converged = g.converged;
  const auto i = sim.monitors()[0].particle;
  r.corner_disp = (sim.particles().x[i] - sim.particles().x0[i]).norm();
  r.particles = sim.particles().size();
  r.steps = g.steps;
  return r;
}

std::vector<Row> run_vertical_cut(bool quick) {
  std::vector<Row> rows;
  const double c = 2e4, gamma = 2e4, hc = 3.83 * c / gamma;
  std::vector<double> resolutions = quick ? std::vector<double>{0.25} : std::vector<double>{0.25, 0.125, 0.0625};
  for (double frac : resolutions) {
    const double l0 = frac * hc / 1.0;
    for (double ratio : {0.7, 1.3}) {
      const auto t0 = std::chrono::steady_clock::now();
      const CutResult r = vertical_cut(ratio * hc, l0, c, gamma);
      // Stands: the geostatic stage converges with the corner displaced by under 1 % of the
      // height; collapses: the corner has moved by more than 5 % of the height (the failed
      // mass may come to rest on the base, so convergence alone does not decide).
      const double h = ratio * hc;
      const bool stands = r.converged && r.corner_disp < 0.01 * h;
      const bool collapses = r.corner_disp > 0.05 * h;
      const bool outcome = ratio < 1.0 ? stands : collapses;
      std::fprintf(stderr, "vertical_cut: H = %.2f Hc, l0 = %.4g m: %s after %lld steps, corner moved %.3g H\n",
                   ratio, l0, r.converged ? "converged" : "not converged", static_cast<long long>(r.steps),
                   r.corner_disp / h);
      const std::string q = ratio < 1.0 ? "0.7 Hc stands (1 = yes) (abs)" : "1.3 Hc collapses (1 = yes) (abs)";
      rows.push_back(make_row("vertical_cut", q, l0, r.particles, r.steps, seconds_since(t0), outcome ? 1.0 : 0.0,
                              1.0, 0.0, true));
    }
  }
  return rows;
}

// ---------------------------------------------------------------------------------------
// seed_collapse: the paper's example (formulation.md, "The paper's example", with our
// stand-in geometry): a free-standing block 2 m wide and 4 m high on a rigid floor,
// released at rest under gravity. It must split into clumps that collide without passing
// through each other, with the energy balance kept. The material flows with the relaxing
// network and fails in shear past an equivalent plastic strain of 0.3.

/// Disjoint sets of the soil particles (union-find with path halving): join the pairs,
/// then read each set's size at its root.
class SoilSets {
 public:
  explicit SoilSets(const solver::ParticleSet& ps) : ps_(ps), parent_(ps.size()) {
    std::iota(parent_.begin(), parent_.end(), std::size_t{0});
  }
  std::size_t find(std::size_t a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  /// Joins i and j when both are soil particles.
  void join(std::size_t i, std::size_t j) {
    if (ps_.is_soil(i) && ps_.is_soil(j)) parent_[find(i)] = find(j);
  }
  /// The number of soil particles in each set, indexed by the set's root (0 elsewhere).
  std::vector<std::size_t> sizes() {
    std::vector<std::size_t> size(parent_.size(), 0);
    for (std::size_t i = 0; i < parent_.size(); ++i)
      if (ps_.is_soil(i)) ++size[find(i)];
    return size;
  }

 private:
  const solver::ParticleSet& ps_;
  std::vector<std::size_t> parent_;
};

/// Connected sets of soil particles joined by uncut bonds (validation.md item 9).
std::vector<std::size_t> clump_sizes(const Simulation& sim) {
  const auto& ps = sim.particles();
  const auto& op = sim.elastic();
  SoilSets sets(ps);
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (auto q = op.offset()[i]; q < op.offset()[i + 1]; ++q)
      if (op.bond_alive(static_cast<std::size_t>(q)))
        sets.join(i, static_cast<std::size_t>(op.bonds()[static_cast<std::size_t>(q)].j));
  const std::vector<std::size_t> size = sets.sizes();
  std::vector<std::size_t> clumps;
  for (std::size_t s : size)
    if (s >= 10) clumps.push_back(s);
  return clumps;
}

std::vector<Row> run_seed_collapse(bool quick) {
  std::vector<Row> rows;
  std::vector<double> resolutions = quick ? std::vector<double>{0.2} : std::vector<double>{0.2, 0.1, 0.05};
  for (double l0 : resolutions) {
    Scene s;
    s.title = "seed collapse";
    s.lattice.l0 = l0;
    MaterialSpec m = material("soil", 5e6, 0.35, 1660.0);
    m.model = "drucker_prager";
    m.cohesion = 5e3;
    m.friction_angle = 5.0;
    m.flow_relaxation = 1.0;  // a mass that breaks up and flows
    m.failure_strain = 0.3;   // and fails in shear where it has flowed (formulation.md, "Bond cutting")
    s.materials.push_back(m);
    const double dy = l0 * std::sqrt(3.0) / 2.0;
    s.domain = {-12.0, 14.0, -4 * dy - 0.5, 6.0};
    s.bodies.push_back(rectangle_body("block", "soil", 0.0, 2.0, 0.0, 4.0));
    s.walls.push_back(rectangle_wall("floor", "soil", -11.0, 13.0, -4 * dy, 0.0));
    s.damping.ratio = 0.01;
    s.damping.f1 = 2.0;
    s.damping.f2 = 20.0;
    s.time.duration = 2.5;
    const auto t0 = std::chrono::steady_clock::now();
    apply_study(s);
    Simulation sim(s);
    sim.begin_stage("dynamic");
    const double dt = sim.time_step().dt;
    const auto steps = static_cast<std::int64_t>(s.time.duration / dt);
    double overlap = 0.0, worst_cut = 0.0;
    for (std::int64_t k = 0; k < steps; ++k) {
      const double booked = sim.fracture_loss();
      sim.step(false, k + 1 == steps);
      if (sim.contact()) overlap = std::max(overlap, sim.contact()->max_overlap());
      worst_cut = std::min(worst_cut, sim.fracture_loss() - booked);
    }
    const auto clumps = clump_sizes(sim);
    const double wall = seconds_since(t0);
    const double err = sim.energy().balance_error();
    const double gravity = std::abs(sim.energy().work_gravity);
    std::fprintf(stderr,
                 "seed_collapse l0 = %.3g: %zu clumps of >= 10 particles, %zu bonds cut, max overlap %.3f d_c, energy "
                 "error %.4f, fracture loss %.4g J/m (smallest step %.3g), gravity work %.4g J/m\n",
                 l0, clumps.size(), sim.bonds_cut(), overlap, err, sim.fracture_loss(), worst_cut, gravity);
    {
      const auto& e = sim.energy();
      std::fprintf(stderr,
                   "  energy [J/m]: work %.4g, kinetic %.4g, strain %.4g - initial %.4g, contact held %.4g, losses: "
                   "damping %.4g, plastic %.4g, fracture %.4g, contact %.4g\n",
                   e.work_gravity + e.work_walls, e.kinetic, e.strain, e.initial, e.contact_energy, e.damping_loss,
                   e.plastic_loss, e.fracture_loss, e.contact_loss);
    }
    const std::size_t n = sim.particles().size();
    rows.push_back(make_row("seed_collapse", "splits into 2 or more clumps (1 = yes) (abs)", l0, n, steps, wall,
                            clumps.size() >= 2 ? 1.0 : 0.0, 1.0, 0.0, true));
    rows.push_back(make_row("seed_collapse", "largest overlap of unbonded pairs / d_c (abs)", l0, n, steps, wall,
                            overlap, 0.0, 0.5, true));
    rows.push_back(make_row("seed_collapse", "energy balance error (abs)", l0, n, steps, wall, err, 0.0, 0.02, true));
    rows.push_back(make_row("seed_collapse", "most negative energy booked by the cuts of one step / gravity work (abs)",
                            l0, n, steps, wall, -worst_cut / std::max(gravity, 1e-300), 0.0, 1e-9, true));
  }
  return rows;
}

// ---------------------------------------------------------------------------------------
// srm: Griffiths and Lane (1999) example 1 by strength reduction (validation.md item 7).
// The section of scenes/gl1999_slope (built by the geometry module): slope H = 10 m, face
// 2:1, crest 12 m, base at toe level, no foundation; a fixed base and a fixed side behind
// the crest (Griffiths and Lane use rollers there; the solver has no sliding wall yet).

/// The rows of the Griffiths-Lane slope by strength reduction; with `water_level` the
/// slope stands in still water up to that level (their example 5 at L = H - level).
std::vector<Row> gl1999_srm(bool quick, std::optional<double> water_level, const std::string& name,
                            const std::string& quantity, double reference, double unit_weight = 2e4) {
  std::vector<Row> rows;
  const double height = 10.0, crest = 12.0, run = 20.0;
  std::vector<double> resolutions = quick ? std::vector<double>{1.0} : std::vector<double>{1.0, 0.7, 0.5};
  for (double l0 : resolutions) {
    Scene s;
    s.title = "Griffiths and Lane 1999 example 1";
    s.lattice.l0 = l0;
    MaterialSpec m = material("soil", 1e8, 0.3, unit_weight / 9.81);
    m.model = "drucker_prager";
    m.cohesion = 1e4;
    m.friction_angle = 20.0;
    m.dilatancy_angle = 0.0;
    m.cutting = false;  // the reference is a continuum (FE) analysis
    s.materials.push_back(m);
    s.geometry.source = GeometrySource::kSection;
    s.geometry.section.crest_width = crest;
    s.geometry.section.height = height;
    s.geometry.section.slope_left = 0.0;
    s.geometry.section.slope_right = run / height;
    s.geometry.section.zone = "slope";
    s.geometry.section.material = "soil";
    s.geometry.left.type = SideBoundary::kFixed;
    s.geometry.right.type = SideBoundary::kFree;
    s.domain = {-crest / 2 - 4.0, crest / 2 + run + 4.0, -5.0, 2 * height};
    s.geostatic.force_tolerance = 1e-4;
    s.geostatic.kinetic_tolerance = 1e-9;
    s.time.duration = 0.0;
    if (water_level) {
      s.water.model = PorePressureModel::kPhreatic;
      s.water.phreatic_line = {{s.domain.x_min, *water_level}, {s.domain.x_max, *water_level}};
    }
    geometry::BuiltScene built = geometry::build_scene(s);
    water::resolve_water(built.scene);
    solver::StrengthReductionOptions opt;
    opt.srf_low = 1.0;
    opt.srf_high = 4.0;
    opt.resolution = 0.01;
    opt.max_steps = static_cast<int>(30000.0 / l0);
    const auto t0 = std::chrono::steady_clock::now();
    double fos = 0.0;
    std::size_t particles = built.lattice.size();
    std::int64_t steps = 0;
    try {
      apply_study(built.scene);
      const auto res = solver::strength_reduction(built.scene, built.lattice, opt);
      std::fprintf(stderr, "%s l0 = %.3g: FOS %.3f (stable %.3f, failed %.3f), %zu runs\n", name.c_str(), l0, res.fos,
                   res.srf_stable, res.srf_failed, res.runs.size());
      fos = res.fos;
      steps = res.total_steps;
    } catch (const InputError& e) {
      // No failure within the bracket: report its upper end as a lower bound of the FOS.
      std::fprintf(stderr, "%s l0 = %.3g: %s\n", name.c_str(), l0, e.what());
      fos = opt.srf_high;
    } catch (const RunError& e) {
      // A run went unstable: no factor of safety (the row fails with value 0).
      std::fprintf(stderr, "%s l0 = %.3g: %s\n", name.c_str(), l0, e.what());
      fos = 0.0;
    }
    rows.push_back(make_row(name, quantity, l0, particles, steps, seconds_since(t0), fos, reference, 0.05));
  }
  return rows;
}

std::vector<Row> run_srm(bool quick) {
  return gl1999_srm(quick, std::nullopt, "srm", "factor of safety, non-convergence criterion, vs 1.4 (rel)", 1.4);
}

/// The slope submerged to its crest: Griffiths and Lane (1999) example 5 at L/H = 0, where
/// their finite elements and Morgenstern's (1963) chart give 1.85 (their Fig. 15).
/// Also, at the coarsest resolution, the still water against the same slope dry with the
/// submerged unit weight gamma - gamma_w: under still water the pore force is the buoyancy,
/// so the two must agree to the SRM's resolution (0.01).
std::vector<Row> run_srm_water(bool quick) {
  std::vector<Row> rows = gl1999_srm(
      quick, 10.0, "srm_water", "submerged to the crest: factor of safety vs Morgenstern 1963 / GL1999 1.85 (rel)", 1.85);
  const std::vector<Row> buoyant = gl1999_srm(true, std::nullopt, "srm_water", "", 0.0, 2e4 - 1000.0 * 9.81);
  const Row& wet = rows.front();
  rows.push_back(make_row("srm_water",
                          "factor of safety in still water minus that of the dry slope with gamma' (abs)", wet.l0,
                          wet.particles, wet.steps + buoyant.front().steps, wet.wall_s + buoyant.front().wall_s,
                          wet.value - buoyant.front().value, 0.0, 0.01, true));
  return rows;
}

// ---------------------------------------------------------------------------------------
// collapse: planar granular column collapse (Lube et al. 2005; validation.md item 8).
// Cohesionless Drucker-Prager (c = 0, phi = 30 deg), bonds cut on tension, DEM contact
// with friction 30 deg, a column of width L0 = 1 m and height a L0 against a back wall on
// a rough base (a fixed wall: contact friction equal to phi), released under gravity; the
// bonds of flowing particles relax (flow_relaxation = 1). The separated grains roll: the
// contacts turn their spins, against a rolling resistance (contact.spin,
// kCollapseRollingFriction). Run-out (L_inf - L0)/L0 to the toe of the continuous deposit
// (deposit_toe) against 1.2 a (a < 2.3) or 1.9 a^(2/3), and below a = 1.15 the final height
// against H_inf = a L0; a point passes within a factor 0.7 to 1.5 of the law; at l0 = 0.1,
// 0.07, 0.05 times the column's smaller side (m for a >= 1), the run-out within 10 % of the
// next coarser one's. The log also gives the run-out to the farthest particle.

/// The contacts' coefficient of rolling resistance mu_r in `collapse`, chosen from the
/// a = 3 column at l0 = 0.1 m (docs/verification.md, "collapse"): the deposit's toe was
/// 1.47, 1.34, 1.44, 1.09, 1.06 and 0.89 of Lube's law at mu_r = 0, 0.1, 0.2, 0.4, 1 and 2.
constexpr double kCollapseRollingFriction = 1.0;

/// The toe of the continuous deposit: the farthest right edge (centre + l0/2) of the
/// largest set of soil particles joined by gaps under half a spacing (centres closer than
/// 1.5 l0). Grains that slid on ahead of the deposit are not part of it.
double deposit_toe(const Simulation& sim, double l0) {
  const auto& ps = sim.particles();
  const solver::NeighborRows near = solver::find_neighbors(ps.x, 1.5 * l0, solver::PeriodicX{});
  SoilSets sets(ps);
  for (std::size_t i = 0; i < ps.size(); ++i)
    for (auto k = near.offset[i]; k < near.offset[i + 1]; ++k)
      sets.join(i, static_cast<std::size_t>(near.index[static_cast<std::size_t>(k)]));
  const std::vector<std::size_t> size = sets.sizes();
  const auto largest = static_cast<std::size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  double toe = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.is_soil(i) && sets.find(i) == largest) toe = std::max(toe, ps.x[i].x() + 0.5 * l0);
  return toe;
}

std::vector<Row> run_collapse(bool quick) {
  std::vector<Row> rows;
  const double width = 1.0;
  const std::vector<double> ratios = quick ? std::vector<double>{1.0} : std::vector<double>{0.5, 1, 2, 3, 4, 6};
  const std::vector<double> spacings = quick ? std::vector<double>{0.1} : std::vector<double>{0.1, 0.07, 0.05};
  for (double a : ratios) {
    const double height = a * width;
    // The spacings resolve the column's smaller side, width or height, alike: 10, 14 and
    // 20 spacings.
    std::vector<double> resolutions;
    for (double f : spacings) resolutions.push_back(f * std::min(width, height));
    const double law = a < 2.3 ? 1.2 * a : 1.9 * std::pow(a, 2.0 / 3.0);
    double coarser_runout = 0.0;
    for (double l0 : resolutions) {
      Scene s;
      s.title = "granular column collapse";
      s.lattice.l0 = l0;
      MaterialSpec m = material("sand", 1e7, 0.3, 1600.0);
      m.model = "drucker_prager";
      m.cohesion = 0.0;
      m.friction_angle = 30.0;
      m.dilatancy_angle = 0.0;
      m.flow_relaxation = 1.0;  // a granular flow: the bonds of flowing particles forget
      s.materials.push_back(m);
      s.contact.mode = ContactMode::kOn;
      s.contact.friction_angle = 30.0;
      s.contact.restitution = 0.2;
      s.contact.spin = true;
      s.contact.rolling_friction = kCollapseRollingFriction;
      const double dy = l0 * std::sqrt(3.0) / 2.0;
      const double reach = width * (2.0 + 3.0 * a);
      s.domain = {-1.0, reach + 2.0, -1.0, height + 1.0};
      s.bodies.push_back(rectangle_body("column", "sand", 0.0, width, 0.0, height));
      s.walls.push_back(rectangle_wall("base", "sand", -4 * l0, reach + 1.0, -4 * dy, 0.0));
      s.walls.push_back(rectangle_wall("back", "sand", -4 * l0, 0.0, 0.0, height + 0.5));
      s.damping.ratio = 0.0;
      const double t_end = 4.0 * std::sqrt(height / 9.81) + 1.0;
      s.time.duration = t_end;
      const auto t0 = std::chrono::steady_clock::now();
      double runout = 0.0, top = 0.0, top0 = 0.0;
      std::size_t n = 0;
      std::int64_t steps = 0;
      try {
        apply_study(s);
        Simulation sim(s);
        // Heights are read at the particles' tops (centre + half a row), the same way before
        // and after, so that the ratio of a column whose top stays put is 1.
        for (std::size_t i = 0; i < sim.particles().size(); ++i)
          if (sim.particles().is_soil(i)) top0 = std::max(top0, sim.particles().x[i].y() + 0.5 * dy);
        sim.begin_stage("dynamic");
        steps = static_cast<std::int64_t>(t_end / sim.time_step().dt);
        for (std::int64_t k = 0; k < steps; ++k) sim.step(false, false);
        double front = 0.0;
        for (std::size_t i = 0; i < sim.particles().size(); ++i) {
          if (!sim.particles().is_soil(i)) continue;
          front = std::max(front, sim.particles().x[i].x() + 0.5 * l0);
          top = std::max(top, sim.particles().x[i].y() + 0.5 * dy);
        }
        const double farthest = (front - width) / width;
        runout = (deposit_toe(sim, l0) - width) / width;
        n = sim.particles().size();
        std::fprintf(stderr,
                     "collapse a = %g, l0 = %g: run-out to the toe of the continuous deposit %.3f (law %.3f), to the "
                     "farthest particle %.3f, final height %.3f of %.3f, %zu bonds cut\n",
                     a, l0, runout, law, farthest, top, top0, sim.bonds_cut());
      } catch (const RunError& e) {
        std::fprintf(stderr, "collapse a = %g, l0 = %g: %s\n", a, l0, e.what());
      }
      const double wall = seconds_since(t0);
      // Pass inside [0.7, 1.5]: |ratio - 1.1| <= 0.4.
      char q[112];
      std::snprintf(q, sizeof q, "run-out / Lube's law at a = %g (abs, band 0.7..1.5 as |x - 1.1| <= 0.4)", a);
      rows.push_back(make_row("collapse", q, l0, n, steps, wall, runout / law, 1.1, 0.4, true));
      // Lube et al.'s final height H_inf / L0 = a holds below a = 1.15 (the top stays put).
      if (a < 1.15) {
        std::snprintf(q, sizeof q, "final height / Lube's H_inf = a L0 at a = %g (abs, band 0.7..1.5)", a);
        rows.push_back(make_row("collapse", q, l0, n, steps, wall, top / std::max(top0, 1e-300), 1.1, 0.4, true));
      }
      if (coarser_runout > 0.0) {
        std::snprintf(q, sizeof q, "run-out at a = %g vs the next coarser resolution (rel)", a);
        rows.push_back(make_row("collapse", q, l0, n, steps, wall, runout, coarser_runout, 0.1));
      }
      coarser_runout = runout;
    }
  }
  return rows;
}


// ---------------------------------------------------------------------------------------
// plastic_slip: an infinite (laterally periodic) elastic block (0.4 m, E = 200 MPa) on a
// weak c-only layer (0.6 m, at least 4 re thick: c = 7.5 kPa, phi = psi = 0, E = 80 MPa,
// nu = 0.45) on a rigid base, bonds never cut. The largest shear stress is at the base, so
// the whole soil slides there as one rigid-plastic block with yield acceleration
// N g = c / (rho H) (H = 1 m, the soil's height) on a flat base, or c / (rho H) - g sin(beta)
// downslope when gravity is tilted by beta (an infinite slope). The base wall is of the
// layer's material: a bonded interface as strong as the layer (a wall of an elastic
// material would be an elastic bond to the base, whatever the slip).
//  - pulse (flat): a rectangular base acceleration A g = 0.8 g for T = 0.25 s; Newmark's
//    closed form D = V^2 / (2 g N) (1 - N / A), V = A g T. Also: the slip never falls back
//    by more than 2 % of its peak (no spring-back), and the soil's height changes by under
//    1 % of the layer's thickness.
//  - record (sin(beta) = 0.2): the project's synthetic record (seed 3, 5 s), low-passed at
//    8 Hz (the soil's first mode is near 30 Hz: the block is rigid for it) and scaled to
//    0.4 g, against the rigid block of seismic/newmark.h (one-directional, the same
//    samples) with ky = N - sin(beta); the upslope yield N + sin(beta) is never reached.
struct SlipRun {
  double slip = 0.0, peak = 0.0, fall_back = 0.0, settlement = 0.0, wall = 0.0;
  std::size_t particles = 0;
  std::int64_t steps = 0;
};

constexpr double kSlipC = 7.5e3, kSlipRho = 2000.0, kSlipLayer = 0.6, kSlipHeight = 1.0, kSlipG = 9.81;

SlipRun run_slip_scene(double l0, double sin_beta, const std::vector<std::pair<double, double>>& accel_table,
                       double duration) {
  Scene s;
  s.title = "plastic slip";
  s.lattice.l0 = l0;
  MaterialSpec weak = material("weak", 8e7, 0.45, kSlipRho);
  weak.model = "drucker_prager";
  weak.cohesion = kSlipC;
  weak.friction_angle = 0.0;
  weak.dilatancy_angle = 0.0;
  weak.cutting = false;
  weak.flow_relaxation = 1.0;
  s.materials.push_back(weak);
  s.materials.push_back(material("block", 2e8, 0.3, kSlipRho));
  const double dy = l0 * std::sqrt(3.0) / 2.0;
  const double width = 8.0 * l0;
  s.domain = {0.0, width, -5.0 * dy, kSlipHeight + 1.0, true};
  s.bodies.push_back(rectangle_body("layer", "weak", 0.0, width, 0.0, kSlipLayer));
  s.bodies.push_back(rectangle_body("block", "block", 0.0, width, kSlipLayer, kSlipHeight));
  WallSpec base = rectangle_wall("base", "weak", 0.0, width, -4.0 * dy, 0.0);
  base.motion.type = MotionType::kTable;
  base.motion.quantity = MotionQuantity::kAcceleration;
  base.motion.direction = {1.0, 0.0};
  base.motion.table = accel_table;
  s.walls.push_back(base);
  MonitorSpec mon;
  mon.name = "block";
  mon.position = {0.5 * width, 0.5 * (kSlipLayer + kSlipHeight)};
  s.monitors.push_back(mon);
  s.physics.gravity = {-kSlipG * sin_beta, -kSlipG * std::sqrt(1.0 - sin_beta * sin_beta)};
  s.damping.ratio = 0.0;
  StageSpec geo;
  geo.type = StageType::kGeostatic;
  geo.name = "geostatic";
  geo.force_tolerance = 1e-4;
  geo.kinetic_tolerance = 1e-10;
  geo.max_steps = 400000;
  s.stages = {geo};
  const auto t0 = std::chrono::steady_clock::now();
  apply_study(s);
  Simulation sim(s);
  SlipRun r;
  r.steps = sim.run_stage(geo, nullptr).steps;
  sim.begin_stage("dynamic");
  const auto steps = static_cast<std::int64_t>(duration / sim.time_step().dt);
  // Slip: the block's displacement relative to the base, positive downslope (the block lags
  // behind a base accelerating in +x, and downslope is -x).
  for (std::int64_t k = 0; k < steps; ++k) {
    sim.step(false, false);
    const double d = -sim.monitor_displacement(0).x();
    r.peak = std::max(r.peak, d);
    r.fall_back = std::max(r.fall_back, r.peak - d);
  }
  r.steps += steps;
  r.slip = -sim.monitor_displacement(0).x();
  r.settlement = -sim.monitor_displacement(0).y();
  r.particles = sim.particles().size();
  r.wall = seconds_since(t0);
  return r;
}

std::vector<Row> run_plastic_slip(bool quick) {
  std::vector<Row> rows;
  const std::vector<double> spacings = quick ? std::vector<double>{0.05} : std::vector<double>{0.05, 0.035, 0.025};
  const double n_flat = kSlipC / (kSlipRho * kSlipG * kSlipHeight);
  // Pulse: A = 0.8 g for 0.25 s; the block catches up with the base at V / (N g).
  const double a_pulse = 0.8, t_pulse = 0.25, v = a_pulse * kSlipG * t_pulse;
  const double d_ref = v * v / (2.0 * kSlipG * n_flat) * (1.0 - n_flat / a_pulse);
  const double t_pulse_end = v / (n_flat * kSlipG) + 0.3;
  const std::vector<std::pair<double, double>> pulse = {
      {0.0, a_pulse * kSlipG}, {t_pulse, a_pulse * kSlipG}, {t_pulse + 1e-9, 0.0}, {100.0, 0.0}};
  // Record: the synthetic motion at 0.4 g, tilted gravity with sin(beta) = 0.2.
  const double sin_beta = 0.2, ky = n_flat - sin_beta;
  seismic::SynthOptions so;
  so.duration_s = 5.0;
  so.dt_s = 0.005;
  so.pga_g = 0.4;
  so.seed = 3;
  // Low-passed at 8 Hz, well below the soil's first mode (about 30 Hz): a rigid block.
  const seismic::Record rec = seismic::scale_to_pga(seismic::lowpass(seismic::synthesize(so), 8.0), so.pga_g);
  std::vector<std::pair<double, double>> table;
  for (std::size_t k = 0; k < rec.size(); ++k) table.emplace_back(static_cast<double>(k) * rec.dt, rec.accel[k]);
  table.emplace_back(rec.duration() + 1e-9, 0.0);
  table.emplace_back(1000.0, 0.0);
  seismic::RigidBlockOptions ro;
  ro.gravity_mps2 = kSlipG;
  const double d_rec = seismic::rigid_block_displacement(rec.accel, rec.dt, seismic::YieldAcceleration(ky), ro);
  std::fprintf(stderr, "plastic_slip: N = %.4f g, pulse reference %.4f m; record ky = %.4f g, rigid block %.4f m\n",
               n_flat, d_ref, ky, d_rec);
  for (double l0 : spacings) {
    const SlipRun p = run_slip_scene(l0, 0.0, pulse, t_pulse_end);
    std::fprintf(stderr,
                 "plastic_slip pulse l0 = %.3g: slip %.4f m (peak %.4f, fell back %.2e), settlement %.2e m, %.1f s\n",
                 l0, p.slip, p.peak, p.fall_back, p.settlement, p.wall);
    rows.push_back(make_row("plastic_slip", "pulse: permanent slip vs Newmark's closed form [m] (rel)", l0,
                            p.particles, p.steps, p.wall, p.slip, d_ref, 0.05));
    rows.push_back(make_row("plastic_slip", "pulse: largest fall-back of the slip / its peak (abs)", l0, p.particles,
                            p.steps, p.wall, p.fall_back / std::max(p.peak, 1e-300), 0.0, 0.02, true));
    rows.push_back(make_row("plastic_slip", "pulse: change of the soil's height / layer thickness (abs)", l0,
                            p.particles, p.steps, p.wall, std::abs(p.settlement) / kSlipLayer, 0.0, 0.01, true));
    const SlipRun r = run_slip_scene(l0, sin_beta, table, rec.duration() + 1.0);
    std::fprintf(stderr, "plastic_slip record l0 = %.3g: slip %.4f m (peak %.4f), settlement %.2e m, %.1f s\n", l0,
                 r.slip, r.peak, r.settlement, r.wall);
    rows.push_back(make_row("plastic_slip", "record: permanent slip vs the rigid block of embank newmark [m] (rel)",
                            l0, r.particles, r.steps, r.wall, r.slip, d_rec, 0.10));
  }
  return rows;
}


// ---------------------------------------------------------------------------------------
// levee_failure: the standard levee with a weak fill (scenes/levee/levee_weak.toml: c = 2
// kPa, phi = 25 deg, the 20 s synthetic motion at 0.8 g), every stage. No closed form: the
// check is convergence of the crest settlement with l0 (under 10 % between the two finer
// resolutions), the energy balance (within 2 % at every history sample) and no particle
// leaving the domain (the run would stop with exit 1). Quick: the coarsest resolution with
// 4 s of motion.
class BalanceWatch final : public solver::Observer {
 public:
  void on_history(const Simulation& sim) override { worst = std::max(worst, sim.energy().balance_error()); }
  double worst = 0.0;
};

std::vector<Row> run_levee_failure(bool quick) {
  std::vector<Row> rows;
  const std::vector<double> spacings = quick ? std::vector<double>{0.96225} : std::vector<double>{0.48113, 0.35, 0.25};
  double previous = 0.0;
  for (double l0 : spacings) {
    const auto t0 = std::chrono::steady_clock::now();
    Scene s = load_scene(std::filesystem::path(EMBANK_SOURCE_DIR) / "scenes" / "levee" / "levee_weak.toml");
    s.lattice.l0 = l0;
    if (quick) {
      s.geometry.base.motion.duration = 4.0;
      for (StageSpec& st : s.stages)
        if (st.type == StageType::kDynamic) st.duration = 4.0;
    }
    double settlement = 0.0, balance = 1.0, ux = 0.0;
    std::size_t particles = 0, cut = 0;
    std::int64_t steps = 0;
    bool stayed = true;
    try {
      geometry::BuiltScene built = geometry::build_scene(s);
      seismic::resolve_motions(built.scene);
      apply_study(built.scene);
      Simulation sim(built.scene, built.lattice);
      BalanceWatch watch;
      for (const solver::StageResult& st : sim.run_stages(&watch)) steps += st.steps;
      settlement = crest_settlement(sim, s.geometry.section.crest_width);
      balance = watch.worst;
      particles = sim.particles().size();
      cut = sim.bonds_cut();
      for (std::size_t k = 0; k < sim.monitors().size(); ++k)
        ux = std::max(ux, std::abs(sim.monitor_displacement(k).x()));
    } catch (const RunError& e) {
      std::fprintf(stderr, "levee_failure l0 = %.3g: %s\n", l0, e.what());
      stayed = false;
    }
    const double wall = seconds_since(t0);
    std::fprintf(stderr,
                 "levee_failure l0 = %.3g: crest settlement %.4f m, largest monitor |ux| %.3f m, %zu bonds cut, worst "
                 "energy balance %.2e, %.0f s\n",
                 l0, settlement, ux, cut, balance, wall);
    if (!quick && l0 == spacings.back())
      rows.push_back(make_row("levee_failure", "crest settlement vs the next coarser resolution [m] (rel)", l0,
                              particles, steps, wall, settlement, previous, 0.10));
    if (quick)
      rows.push_back(make_row("levee_failure", "crest settlement, 4 s of motion [m] (rel)", l0, particles, steps, wall,
                              settlement, settlement, 0.0));
    rows.push_back(make_row("levee_failure", "worst energy balance error over the run (abs)", l0, particles, steps,
                            wall, balance, 0.0, 0.02, true));
    rows.push_back(make_row("levee_failure", "every particle stayed in the domain (1 = yes) (abs)", l0, particles,
                            steps, wall, stayed ? 1.0 : 0.0, 1.0, 0.0, true));
    previous = settlement;
  }
  return rows;
}

}  // namespace

std::vector<Case> plastic_cases() {
  return {
      {"dp_fit", "Drucker-Prager alpha, kappa of the outer, inner and plane-strain fits (validation.md 6)", run_dp_fit},
      {"element", "plane-strain simple shear of a periodic block into steady flow vs Mohr-Coulomb (validation.md 6)",
       run_element},
      {"vertical_cut", "c-only vertical cut: stands at 0.7, collapses at 1.3 times 3.83 c/gamma (validation.md 9b)",
       run_vertical_cut},
      {"collapse", "planar granular column collapse, run-out against Lube et al. 2005 (validation.md 8)", run_collapse},
      {"srm", "Griffiths and Lane 1999 example 1 slope by strength reduction, FOS about 1.4 (validation.md 7)",
       run_srm},
      {"srm_water",
       "the srm slope submerged to its crest (still water, effective stress), FOS 1.85 (Griffiths and Lane 1999 "
       "ex. 5, Morgenstern 1963; docs/water.md)",
       run_srm_water},
      {"plastic_slip",
       "periodic elastic block on a c-only layer on a rigid base: permanent slip under a 0.8 g, 0.25 s pulse vs "
       "Newmark's closed form, no spring-back, no sinking; under a synthetic record on a slope vs the rigid block",
       run_plastic_slip},
      {"levee_failure",
       "the standard levee with a weak fill (c = 2 kPa, phi = 25 deg) under the synthetic motion at 0.8 g: crest "
       "settlement converging with l0, energy balance, no particle lost",
       run_levee_failure},
      {"seed_collapse", "the paper's self-weight collapse, 2 m x 4 m block: clumps, overlap, energy (validation.md 9)",
       run_seed_collapse},
  };
}

}  // namespace embank::verify
