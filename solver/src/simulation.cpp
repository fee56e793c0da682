#include "embank/solver/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>

#include "embank/core/error.h"
#include "embank/geometry/lattice.h"
#include "embank/geometry/particle_lattice.h"
#include "embank/seismic/base_motion.h"

namespace embank::solver {
namespace {

constexpr std::size_t kBlock = 1024;  ///< reduction block: fixed, so sums do not depend on threads

/// Seconds since `t`, and `t` moved to now: the phases of a step are timed back to back.
double lap(std::chrono::steady_clock::time_point& t) {
  const auto now = std::chrono::steady_clock::now();
  const double d = std::chrono::duration<double>(now - t).count();
  t = now;
  return d;
}

/// Highest natural frequency of the lattice operator for one material, by power iteration
/// of M^-1 K (translations and spins) on a free patch: the highest mode is a
/// particle-scale mode of the interior, so a small patch gives it.
double max_frequency(LatticeType type, double l0, double re, double n0, const ElasticConstants& m,
                     double density) {
  ParticleSet ps;
  const int cells = static_cast<int>(std::ceil(6.0 * re / l0)) + 4;
  const double dy = geometry::row_spacing(type, l0);
  const auto sites = geometry::sites_in_rectangle(type, l0, 0.0, cells * l0, 0.0, cells * dy);
  const double vol = geometry::site_area(type, l0);
  for (const auto& s : sites) {
    ps.add(Vec2(s.x, s.y), ParticleKind::kSoil, 0, 0, -1, vol, density * vol,
           density * vol * l0 * l0 / 6.0);
  }
  // The full network (s = 1): a network share s < 1 replaces part of the network's energy
  // by the particle-strain energy it bounds from above (U_net >= 1/2 sum V eps_i : C eps_i,
  // Plasticity.NetworkEnergyBoundsParticleStrainEnergy), so this frequency is an upper bound.
  const MpsElasticOperator op(ps, {ElasticConstants{m.lambda, m.mu, 1.0}}, re, n0, PeriodicX{});
  const std::size_t n = ps.size();
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> q(3 * n);
  for (auto& e : q) e = uni(rng);
  ForceField f;
  double lambda = 0.0;
  const double eps = 1e-9 * l0;
  for (int it = 0; it < 300; ++it) {
    double norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      norm = std::max({norm, std::abs(q[3 * i]), std::abs(q[3 * i + 1]), std::abs(q[3 * i + 2] * l0)});
    }
    for (auto& e : q) e /= norm;
    for (std::size_t i = 0; i < n; ++i) {
      ps.x[i] = ps.x0[i] + eps * Vec2(q[3 * i], q[3 * i + 1]);
      ps.theta[i] = eps * q[3 * i + 2];
    }
    op.compute(ps, 0.0, f);
    // Rayleigh quotient q.Kq / q.Mq and the next iterate M^-1 K q.
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double kx = -f.force[i].x() / eps, ky = -f.force[i].y() / eps, kt = -f.torque[i] / eps;
      num += q[3 * i] * kx + q[3 * i + 1] * ky + q[3 * i + 2] * kt;
      den += ps.mass[i] * (q[3 * i] * q[3 * i] + q[3 * i + 1] * q[3 * i + 1]) +
             ps.inertia[i] * q[3 * i + 2] * q[3 * i + 2];
      q[3 * i] = kx / ps.mass[i];
      q[3 * i + 1] = ky / ps.mass[i];
      q[3 * i + 2] = kt / ps.inertia[i];
    }
    lambda = num / den;
  }
  return std::sqrt(std::max(lambda, 0.0));
}

std::string vec_str(const Vec2& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x() << ", " << v.y() << ")";
  return s.str();
}

}  // namespace

double EnergyState::balance_error() const {
  const double work = work_gravity + work_walls;
  const double held = kinetic + strain + contact_energy - initial + damping_loss + local_damping_loss +
                      plastic_loss + fracture_loss + contact_loss;
  const double scale = std::max({std::abs(work), std::abs(initial), std::abs(strain), std::abs(kinetic), 1e-300});
  return std::abs(work - held) / scale;
}

Simulation::Simulation(const Scene& scene)
    : Simulation(scene, geometry::rectangles_lattice(scene)) {}

Simulation::Simulation(const Scene& scene, const geometry::ParticleLattice& lattice) : scene_(scene) {
  validate_scene(scene_);
  for (const auto& m : scene_.materials) {
    elastic_.push_back(ElasticConstants::from_young(m.youngs_modulus, m.poisson_ratio,
                                                    m.model == "linear_elastic" ? 1.0 : m.network_share));
  }
  periodic_ = PeriodicX{scene_.domain.periodic_x, scene_.domain.x_min,
                        scene_.domain.x_max - scene_.domain.x_min};
  const double re = scene_.lattice.re_ratio * scene_.lattice.l0;
  if (periodic_.enabled && periodic_.length < 2.0 * re) {
    throw InputError(scene_.source.string(), 0, "domain.x_max",
                     "a periodic domain must be at least 2 re = " + std::to_string(2.0 * re) +
                         " m wide, got " + std::to_string(periodic_.length) + " m");
  }
  gravity_ = Vec2(scene_.physics.gravity[0], scene_.physics.gravity[1]);
  local_alpha_ = scene_.geostatic.local_damping;
  build_particles(lattice);
  build_materials();
  build_sides();
  const double n0 = geometry::interior_number_density(scene_.lattice.type, scene_.lattice.l0, re);
  // Detached bodies: the bond list is built with each such body moved out of reach (a
  // rigid shift leaves its own bonds as they are), then the particles go back.
  bool any_detached = false;
  for (const auto& b : scene_.bodies) any_detached = any_detached || b.detached;
  if (any_detached) {
    const double shift_unit = (scene_.domain.y_max - scene_.domain.y_min) + 4.0 * re;
    for (std::size_t i = 0; i < ps_.size(); ++i) {
      const auto z = static_cast<std::size_t>(ps_.zone[i]);
      if (ps_.is_soil(i) && z < scene_.bodies.size() && scene_.bodies[z].detached) {
        ps_.x0[i].y() += static_cast<double>(z + 1) * shift_unit;
      }
    }
  }
  op_ = std::make_unique<MpsElasticOperator>(ps_, elastic_, re, n0, periodic_,
                                             OperatorForm::kCorrected, scene_.lattice.n0);
  if (any_detached) {
    const double shift_unit = (scene_.domain.y_max - scene_.domain.y_min) + 4.0 * re;
    for (std::size_t i = 0; i < ps_.size(); ++i) {
      const auto z = static_cast<std::size_t>(ps_.zone[i]);
      if (ps_.is_soil(i) && z < scene_.bodies.size() && scene_.bodies[z].detached) {
        ps_.x0[i].y() -= static_cast<double>(z + 1) * shift_unit;
        ps_.x0[i] = ps_.x[i];  // exactly the lattice position again
      }
    }
  }

  // Record and synthetic motions become acceleration rows (seismic/base_motion.h).
  for (std::size_t k = 0; k < scene_.walls.size(); ++k) {
    MotionSpec& m = scene_.walls[k].motion;
    if (!seismic::needs_resolution(m) || !m.table.empty()) continue;
    const bool section_base = scene_.geometry.source != GeometrySource::kRectangles &&
                              scene_.walls[k].name == "base";
    seismic::resolve_motion(m, scene_.source.string(),
                            section_base ? "geometry.base.motion" : "walls[" + std::to_string(k) + "].motion");
  }
  for (const auto& w : scene_.walls) walls_.emplace_back(w.motion);
  // Compliant walls move under the soil's force and their dashpot; their motion is the input.
  for (std::size_t k = 0; k < scene_.walls.size(); ++k) {
    const CompliantSpec& cs = scene_.walls[k].compliant;
    if (!cs.enabled()) continue;
    double x_lo = std::numeric_limits<double>::max(), x_hi = -x_lo, m = 0.0, v = 0.0;
    for (std::size_t i : wall_particles_) {
      if (static_cast<std::size_t>(ps_.wall[i]) != k) continue;
      x_lo = std::min(x_lo, ps_.x0[i].x());
      x_hi = std::max(x_hi, ps_.x0[i].x());
      m += ps_.mass[i];
      v += ps_.volume[i];
    }
    if (v <= 0.0) continue;
    const double rho_w = m / v;
    const double width = x_hi - x_lo + scene_.lattice.l0;
    const double rho_r = cs.halfspace_density > 0.0 ? cs.halfspace_density : rho_w;
    Compliant c{k, rho_r * cs.halfspace_vs * width,
                0.5 * rho_w * width * geometry::row_spacing(scene_.lattice.type, scene_.lattice.l0),
                WallDriver(scene_.walls[k].motion)};
    walls_[k].make_free();
    compliant_.push_back(std::move(c));
  }
  // Damping reference: the named wall, else the only moving wall.
  if (!scene_.damping.reference_wall.empty()) {
    for (std::size_t k = 0; k < scene_.walls.size(); ++k)
      if (scene_.walls[k].name == scene_.damping.reference_wall) reference_wall_ = static_cast<int>(k);
  } else {
    for (std::size_t k = 0; k < walls_.size(); ++k)
      if (walls_[k].moves()) reference_wall_ = reference_wall_ < 0 ? static_cast<int>(k) : -2;
    if (reference_wall_ == -2) reference_wall_ = -1;  // validate_scene rejects this when damped
  }
  damping_ = ViscousDamping::from_spec(scene_.damping);
  if (damping_.maxwell_rate > 0.0) {
    maxwell_z_.assign(ps_.size(), Vec2::Zero());
    maxwell_spin_.assign(ps_.size(), 0.0);
  }
  const bool contact_on = scene_.contact.mode == ContactMode::kOn ||
                          (scene_.contact.mode == ContactMode::kAuto && (cutting_enabled_ || any_detached));
  if (contact_on) {
    std::vector<double> youngs;
    for (const auto& m : scene_.materials) youngs.push_back(m.youngs_modulus);
    contact_ = std::make_unique<ContactModel>(scene_.contact, youngs, scene_.lattice.l0, periodic_, ps_);
  }
  build_monitors();
  choose_time_step();
  x_stage_.assign(ps_.x.begin(), ps_.x.end());
  x_bonded_ = ps_.x;
}

void Simulation::build_particles(const geometry::ParticleLattice& lat) {
  const double l0 = scene_.lattice.l0;
  for (std::size_t k = 0; k < lat.size(); ++k) {
    const auto mat = static_cast<std::size_t>(lat.material[k]);
    const double rho = scene_.materials[mat].density;
    const double vol = lat.site_area;
    const auto kind = lat.kind[k] == 0 ? ParticleKind::kSoil : ParticleKind::kWall;
    ps_.add(Vec2(lat.position[k][0], lat.position[k][1]), kind, lat.material[k], lat.zone[k],
            lat.wall[k], vol, rho * vol, rho * vol * l0 * l0 / 6.0);
    if (kind == ParticleKind::kSoil) {
      ++soil_count_;
    } else {
      wall_particles_.push_back(k);
    }
  }
}

void Simulation::build_materials() {
  hook_.models.assign(scene_.materials.size(), nullptr);
  for (std::size_t m = 0; m < scene_.materials.size(); ++m) {
    const MaterialSpec& spec = scene_.materials[m];
    MaterialParameters p;
    p.model = spec.model;
    p.youngs_modulus = spec.youngs_modulus;
    p.poisson_ratio = spec.poisson_ratio;
    p.cohesion = spec.cohesion;
    p.friction_angle = spec.friction_angle;
    p.dilatancy_angle = spec.dilatancy_angle;
    p.fit = spec.fit == YieldFit::kOuter ? DpFit::kOuter : spec.fit == YieldFit::kInner ? DpFit::kInner
                                                                                        : DpFit::kPlaneStrain;
    models_.push_back(make_material_model(p));
    relax_fraction_.push_back(0.0);
    if (!models_.back()->elastic()) {
      hook_.models[m] = models_.back().get();
      plastic_enabled_ = true;
      cutting_enabled_ = cutting_enabled_ || spec.cutting;
      relax_fraction_[m] = spec.flow_relaxation;
      relaxing_ = relaxing_ || spec.flow_relaxation > 0.0;
    }
  }
  if (plastic_enabled_) {
    plastic_.resize(ps_.size());
    hook_.state = &plastic_;
  }
}

void Simulation::build_sides() {
  const SideBoundary left = scene_.geometry.left.type, right = scene_.geometry.right.type;
  const auto acts = [](SideBoundary t) {
    return t == SideBoundary::kRoller || t == SideBoundary::kDashpot || t == SideBoundary::kFreeField;
  };
  if (!acts(left) && !acts(right)) return;
  // The outermost soil particle of each lattice row: within 3/4 l0 of the soil's x extent
  // (a row's sites are l0 apart; hexagonal rows are offset by l0/2).
  const double l0 = scene_.lattice.l0;
  double x_lo = std::numeric_limits<double>::max(), x_hi = -x_lo;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (!ps_.is_soil(i)) continue;
    x_lo = std::min(x_lo, ps_.x0[i].x());
    x_hi = std::max(x_hi, ps_.x0[i].x());
  }
  std::vector<std::size_t> on_left, on_right;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (!ps_.is_soil(i)) continue;
    if (ps_.x0[i].x() < x_lo + 0.75 * l0) on_left.push_back(i);
    if (ps_.x0[i].x() > x_hi - 0.75 * l0) on_right.push_back(i);
  }
  const double dy = geometry::row_spacing(scene_.lattice.type, l0);
  const auto add = [&](const std::vector<std::size_t>& ids, SideBoundary t) {
    if (t != SideBoundary::kRoller && t != SideBoundary::kDashpot) return;
    for (std::size_t i : ids) {
      SideParticle sp;
      sp.i = i;
      if (t == SideBoundary::kDashpot) {
        // Lysmer and Kuhlemeyer (1969): rho Vp and rho Vs per unit area; a side particle
        // carries one row spacing of the side.
        const MaterialSpec& m = scene_.materials[static_cast<std::size_t>(ps_.material[i])];
        const double e = m.youngs_modulus, nu = m.poisson_ratio;
        const double mu = e / (2.0 * (1.0 + nu)), lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        sp.dashpot = true;
        sp.cn = std::sqrt((lambda + 2.0 * mu) * m.density) * dy;
        sp.ct = std::sqrt(mu * m.density) * dy;
      }
      side_.push_back(sp);
    }
  };
  add(on_left, left);
  add(on_right, right);
  if (left == SideBoundary::kFreeField && right == SideBoundary::kFreeField) {
    // Pair the rows' end particles by height.
    const auto by_y = [&](std::size_t a, std::size_t b) { return ps_.x0[a].y() < ps_.x0[b].y(); };
    std::sort(on_left.begin(), on_left.end(), by_y);
    std::sort(on_right.begin(), on_right.end(), by_y);
    const double tol = 1e-6 * l0;
    std::size_t a = 0, b = 0;
    while (a < on_left.size() && b < on_right.size()) {
      const double ya = ps_.x0[on_left[a]].y(), yb = ps_.x0[on_right[b]].y();
      if (std::abs(ya - yb) <= tol) {
        if (on_left[a] != on_right[b]) tied_.emplace_back(on_left[a], on_right[b]);
        ++a;
        ++b;
      } else if (ya < yb) {
        ++a;
      } else {
        ++b;
      }
    }
  }
}

void Simulation::apply_sides(bool geostatic, const Vec2& ref_v_old, const Vec2& ref_acc) {
  if (side_.empty() && tied_.empty()) return;
  const double dt = dt_.dt;
  const bool damped = !forces_.force_damp.empty();
  const double c = geostatic ? 0.0 : 0.5 * damping_.alpha * dt;
  // The x force that the update turns into the wanted x velocity: the total force F
  // (elastic + contact + gravity + stiffness damping) is what the update integrates.
  const auto damp_x = [&](std::size_t i) { return damped ? forces_.force_damp[i].x() : 0.0; };
  for (SideParticle& sp : side_) {
    const std::size_t i = sp.i;
    const double m = ps_.mass[i];
    sp.v_old = ps_.v[i];
    Vec2& f = forces_.force[i];
    const Vec2 before = f;
    if (geostatic || !sp.dashpot) {
      // Roller: held at the base's horizontal velocity (zero in geostatic stages), free
      // vertically. Geostatic: v+ = v- + dt F / m (local damping is zero at v- = 0);
      // dynamic: the relative update of the mass-proportional damping with v_rel+ = 0.
      const double f_total = geostatic ? -m * sp.v_old.x() / dt
                                       : m * (ref_acc.x() - (1.0 - c) * (sp.v_old.x() - ref_v_old.x()) / dt);
      f.x() = f_total - m * gravity_.x() - damp_x(i);
    } else {
      // Dashpot: the static reaction plus rho V A on the velocity relative to the base at
      // n - 1/2 (explicit; c dt / m = V dt / l0 is below the Courant number).
      const Vec2 vr = sp.v_old - ref_v_old;
      f.x() += sp.f_static - sp.cn * vr.x();
      f.y() -= sp.ct * vr.y();
    }
    sp.reaction = f - before;
  }
  const auto damp = [&](std::size_t i) { return damped ? forces_.force_damp[i] : Vec2(Vec2::Zero()); };
  for (const auto& [i, j] : tied_) {
    // One velocity for the pair: its total force shared in proportion to the mass. Both
    // components: the missing shear tractions of the two faces, equal and opposite in a
    // laterally uniform field, cancel only when the vertical motion is shared too.
    const double mi = ps_.mass[i], mj = ps_.mass[j];
    const Vec2 f = forces_.force[i] + forces_.force[j] + damp(i) + damp(j) + (mi + mj) * gravity_;
    forces_.force[i] = mi / (mi + mj) * f - mi * gravity_ - damp(i);
    forces_.force[j] = mj / (mi + mj) * f - mj * gravity_ - damp(j);
  }
}

double Simulation::side_work(double dt) const {
  // Tied pairs exchange equal and opposite forces at one velocity: no work.
  double w = 0.0;
  for (const SideParticle& sp : side_) w += dt * sp.reaction.dot(0.5 * (sp.v_old + ps_.v[sp.i]));
  return w;
}

void Simulation::build_monitors() {
  for (const auto& m : scene_.monitors) {
    const Vec2 p(m.position[0], m.position[1]);
    MonitorPoint mp;
    mp.name = m.name;
    double best = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i < ps_.size(); ++i) {
      if (!ps_.is_soil(i)) continue;
      const double d = (ps_.x0[i] - p).norm();
      if (d < best) {
        best = d;
        mp.particle = i;
      }
    }
    mp.snap_distance = best;
    monitors_.push_back(mp);
  }
  monitor_v_prev_.assign(monitors_.size(), Vec2::Zero());
  monitor_acc_.assign(monitors_.size(), Vec2::Zero());
}

ViscousDamping ViscousDamping::from_spec(const DampingSpec& d) {
  ViscousDamping v;
  if (!(d.ratio > 0.0)) return v;
  const double w1 = 2.0 * std::numbers::pi * d.f1;
  const double w2 = 2.0 * std::numbers::pi * d.f2;
  v.alpha = 2.0 * d.ratio * w1 * w2 / (w1 + w2);
  v.beta = 2.0 * d.ratio / (w1 + w2);
  if (!(d.cutoff > 0.0)) return v;
  v.maxwell_rate = 2.0 * std::numbers::pi * d.cutoff;
  // h = alpha g0(w) + beta g1(w) at w1 and w2, g1 depending on beta through kappa only
  // weakly (kappa r^2 <= kappa / 9 at a cutoff of 3 f2): a fixed point from Rayleigh's.
  for (int it = 0; it < 100; ++it) {
    const auto g1 = [&](double w) {
      const double r = w / v.maxwell_rate;
      return 0.5 * w / (1.0 + (1.0 + v.beta * v.maxwell_rate) * r * r);
    };
    const double a1 = 0.5 / w1, b1 = g1(w1), a2 = 0.5 / w2, b2 = g1(w2);
    const double det = a1 * b2 - a2 * b1;
    const double alpha = d.ratio * (b2 - b1) / det, beta = d.ratio * (a1 - a2) / det;
    const bool done = std::abs(beta - v.beta) <= 1e-15 * beta;
    v.alpha = alpha;
    v.beta = beta;
    if (done) break;
  }
  return v;
}

double ViscousDamping::ratio(double w) const {
  const double r = maxwell_rate > 0.0 ? w / maxwell_rate : 0.0;
  return alpha / (2.0 * w) + 0.5 * beta * w / (1.0 + (1.0 + kappa()) * r * r);
}

void Simulation::choose_time_step() {
  const double l0 = scene_.lattice.l0;
  const double re = scene_.lattice.re_ratio * l0;
  const double n0 = op_->n0();
  double cp_max = 0.0, omega_max = 0.0;
  for (std::size_t k = 0; k < elastic_.size(); ++k) {
    const double rho = scene_.materials[k].density;
    cp_max = std::max(cp_max, std::sqrt((elastic_[k].lambda + 2.0 * elastic_[k].mu) / rho));
    omega_max = std::max(omega_max,
                         max_frequency(scene_.lattice.type, l0, re, n0, elastic_[k], rho));
  }
  dt_.omega_max = omega_max;
  dt_.dt_courant = scene_.time.courant * l0 / cp_max;
  if (damping_.maxwell_rate > 0.0) {
    // The spring adds kappa K at most: the limit of the undamped scheme at
    // omega_max sqrt(1 + kappa) (the stretch's own update is exact, so it adds no limit;
    // checked on the amplification matrix of one mode, docs/formulation.md).
    dt_.dt_stability = 0.9 * (2.0 / omega_max) / std::sqrt(1.0 + damping_.kappa());
  } else {
    const double xi = 0.5 * damping_.beta * omega_max;
    dt_.dt_stability = 0.9 * (2.0 / omega_max) * (std::sqrt(1.0 + xi * xi) - xi);
  }
  dt_.courant_critical = 2.0 / omega_max * cp_max / l0;
  dt_.dt_contact = contact_ ? contact_->stable_dt(ps_) : 0.0;
  if (scene_.time.dt) {
    dt_.dt = *scene_.time.dt;
    dt_.limit = "fixed";
  } else {
    dt_.dt = dt_.dt_courant;
    dt_.limit = "courant";
    if (dt_.dt_stability < dt_.dt) {
      dt_.dt = dt_.dt_stability;
      dt_.limit = "stability";
    }
    if (contact_ && dt_.dt_contact < dt_.dt) {
      dt_.dt = dt_.dt_contact;
      dt_.limit = "contact";
    }
  }
}

void Simulation::begin_stage(const std::string& name, bool continue_clock) {
  stage_ = name;
  if (!continue_clock) {
    time_ = 0.0;
    hold_walls_ = false;
    for (auto& w : walls_) w.reset(dt_.dt);
    for (auto& c : compliant_) c.input.reset(dt_.dt);
  }
  steps_ = 0;
  work_walls_ = loss_rayleigh_ = loss_local_ = 0.0;
  for (std::size_t i : wall_particles_) {
    const auto& w = walls_[static_cast<std::size_t>(ps_.wall[i])];
    ps_.x[i] = ps_.x0[i] + w.displacement();
    ps_.v[i] = w.velocity();
  }
  x_stage_.assign(ps_.x.begin(), ps_.x.end());
  double ke = 0.0;
  for (std::size_t i = 0; i < ps_.size(); ++i) {
    if (!ps_.is_soil(i)) continue;
    ke += 0.5 * (ps_.mass[i] * ps_.v[i].squaredNorm() + ps_.inertia[i] * ps_.omega[i] * ps_.omega[i]);
  }
  initial_energy_ = ke + op_->strain_energy(ps_, plastic_ptr()) + (contact_ ? contact_->spring_energy() : 0.0);
  contact_at_stage_ = contact_ ? contact_->dissipated() : 0.0;
  loss_fracture_ = 0.0;
  plastic_at_stage_ = plastic_dissipation();
  energy_ = EnergyState{};
  energy_.kinetic = ke;
  energy_.strain = initial_energy_ - ke;
  energy_.initial = initial_energy_;
  for (std::size_t k = 0; k < monitors_.size(); ++k) {
    monitor_v_prev_[k] = ps_.v[monitors_[k].particle];
    monitor_acc_[k].setZero();
  }
}

void Simulation::step(bool geostatic, bool record_energy) {
  const double dt = dt_.dt;
  const double beta = geostatic ? 0.0 : damping_.beta;
  const double alpha = geostatic ? 0.0 : damping_.alpha;
  const double alpha_local = local_alpha_;

  auto clock = std::chrono::steady_clock::now();
  // Energies at t_n need positions before the update.
  double strain_n = 0.0, work_gravity_n = 0.0;
  if (record_energy) {
    strain_n = op_->strain_energy(ps_, plastic_ptr());
    work_gravity_n = gravity_work();
    times_.energy += lap(clock);
  }

  // Phase: forces at x_n, theta_n (damping on the rates at n - 1/2, or on the Maxwell
  // stretch at n: z_n = e^(-w_c dt) z_(n-1) + (1 - e^(-w_c dt)) / w_c v_(n-1/2), exact for
  // the rate held over the step).
  const double material_before = op_->material_seconds();
  if (beta > 0.0 && damping_.maxwell_rate > 0.0) {
    const double wc = damping_.maxwell_rate;
    const double decay = std::exp(-wc * dt), gain = -std::expm1(-wc * dt) / wc;
    const auto np = static_cast<std::int64_t>(ps_.size());
#pragma omp parallel for schedule(static) if (np >= kParallelMin)
    for (std::int64_t i = 0; i < np; ++i) {
      maxwell_z_[i] = decay * maxwell_z_[i] + gain * ps_.v[i];
      maxwell_spin_[i] = decay * maxwell_spin_[i] + gain * ps_.omega[i];
    }
    const DampedField stretch{maxwell_z_.data(), maxwell_spin_.data()};
    op_->compute(ps_, damping_.kappa(), forces_, plastic_enabled_ ? &hook_ : nullptr, &stretch);
  } else {
    op_->compute(ps_, beta, forces_, plastic_enabled_ ? &hook_ : nullptr);
  }
  const double material = op_->material_seconds() - material_before;
  times_.plasticity += material;
  times_.bonds += lap(clock) - material;
  const bool damped = !forces_.force_damp.empty();
  // Phase: contact between unbonded particles, added to the elastic force.
  if (contact_) {
    const double rebuild_before = contact_->rebuild_seconds();
    contact_->compute(ps_, *op_, dt, forces_.force);
    const double rebuild = contact_->rebuild_seconds() - rebuild_before;
    times_.neighbours += rebuild;
    times_.contact += lap(clock) - rebuild;
  }

  // The plastic loss of this step's energy row: the return map's, before the relaxation.
  const double plastic_n = record_energy ? plastic_dissipation() : 0.0;
  // Phase: plastic flow, at x_n after the forces: bonds of pairs in flow forget the
  // deformation whose forces have just acted (relaxed before the forces, a pair's
  // deformation since the last step would be booked as released without ever having
  // acted); those of pairs that moved apart beyond re end.
  if (relaxing_) {
    bool any = false;
    for (std::size_t i = 0; i < ps_.size() && !any; ++i) any = plastic_.yielding[i] != 0;
    if (any) {
      const MpsElasticOperator::Relaxation r = op_->relax_flowing_bonds(ps_, hook_, relax_fraction_);
      bool changed = r.cut > 0;
      bonds_cut_ += r.cut;
      // New neighbours of flowing particles are bonded once some flowing particle has moved
      // by a tenth of l0 since the last time (a pair enters at re with zero weight).
      double moved = 0.0;
      for (std::size_t i = 0; i < ps_.size(); ++i)
        if (plastic_.yielding[i]) moved = std::max(moved, (ps_.x[i] - x_bonded_[i]).squaredNorm());
      if (moved > 0.01 * scene_.lattice.l0 * scene_.lattice.l0) {
        changed = op_->bond_new_pairs(ps_, hook_, contact_ ? contact_->contact_distance() : 0.0) > 0 || changed;
        x_bonded_ = ps_.x;
      }
      if (changed && contact_) contact_->invalidate();
    }
    times_.plasticity += lap(clock);
  }

  // Phase: walls to n + 1.
  Vec2 ref_v_old = Vec2::Zero(), ref_v_new = Vec2::Zero();
  if (reference_wall_ >= 0) ref_v_old = walls_[static_cast<std::size_t>(reference_wall_)].velocity();
  std::vector<Vec2>& wall_v_old = scratch_.wall_v_old;
  wall_v_old.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    wall_v_old[w] = walls_[w].velocity();
    if (!geostatic && !hold_walls_) walls_[w].advance(time_, dt);
  }
  // Compliant walls: rigid in x under the soil's force F and the dashpot to the half-space
  // driven by the outcrop velocity (Joyner and Chen 1975), centred in time:
  // M (v+ - v-) / dt = F + C (v_out(t_n) - (v+ + v-) / 2).
  if (!geostatic && !hold_walls_) {
    for (auto& c : compliant_) {
      const Vec2 vin_old = c.input.velocity();
      c.input.advance(time_, dt);
      const double v_out = 0.5 * (vin_old.x() + c.input.velocity().x());
      double f = 0.0;
      for (std::size_t i : wall_particles_) {
        if (static_cast<std::size_t>(ps_.wall[i]) != c.wall) continue;
        f += forces_.force[i].x() + (damped ? forces_.force_damp[i].x() : 0.0);
      }
      const double v_old = walls_[c.wall].velocity().x();
      const double h = 0.5 * c.c * dt;
      // The static reaction of the geostatic stage is the half-space's: only the change
      // drives the base, so an asymmetric section does not creep.
      const double v_new = ((c.mass - h) * v_old + dt * (f - c.f_static + c.c * v_out)) / (c.mass + h);
      walls_[c.wall].impose_velocity(Vec2(v_new, 0.0), dt);
    }
  }
  if (reference_wall_ >= 0) {
    ref_v_new = walls_[static_cast<std::size_t>(reference_wall_)].velocity();
    base_acc_ = walls_[static_cast<std::size_t>(reference_wall_)].acceleration();
  }
  const Vec2 ref_acc = (ref_v_new - ref_v_old) / dt;
  // Phase: lateral sides acting on soil particles (nothing unless a side uses them).
  apply_sides(geostatic, ref_v_old, ref_acc);

  // Phase: update soil particles, in fixed blocks for deterministic sums.
  const std::size_t n = ps_.size();
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  std::vector<double>& blk_ray = scratch_.ray;
  std::vector<double>& blk_loc = scratch_.loc;
  std::vector<double>& blk_ke = scratch_.ke;
  std::vector<double>& blk_unb = scratch_.unb;
  std::vector<std::int64_t>& blk_bad = scratch_.bad;
  for (auto* v : {&blk_ray, &blk_loc, &blk_ke, &blk_unb}) v->assign(nb, 0.0);
  blk_bad.assign(nb, -1);
  const DomainSpec& dom = scene_.domain;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t b = 0; b < nb; ++b) {
    double ray = 0.0, loc = 0.0, ke = 0.0, unb = 0.0;
    std::int64_t bad = -1;
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      if (ps_.kind[i] != ParticleKind::kSoil) continue;
      const double m = ps_.mass[i], inert = ps_.inertia[i];
      Vec2 f = forces_.force[i] + m * gravity_;
      double tq = forces_.torque[i];
      const Vec2 v_old = ps_.v[i];
      const double w_old = ps_.omega[i];
      Vec2 v_new;
      double w_new;
      if (geostatic) {
        unb = std::max(unb, f.norm());
        // Cundall's local damping: a force opposing the velocity, proportional to |F|.
        const Vec2 fl(-alpha_local * std::abs(f.x()) * (v_old.x() > 0 ? 1.0 : v_old.x() < 0 ? -1.0 : 0.0),
                      -alpha_local * std::abs(f.y()) * (v_old.y() > 0 ? 1.0 : v_old.y() < 0 ? -1.0 : 0.0));
        const double tl = -alpha_local * std::abs(tq) * (w_old > 0 ? 1.0 : w_old < 0 ? -1.0 : 0.0);
        v_new = v_old + dt / m * (f + fl);
        w_new = w_old + dt / inert * (tq + tl);
        const Vec2 vc = 0.5 * (v_old + v_new);
        loc -= dt * (fl.dot(vc) + tl * 0.5 * (w_old + w_new));
      } else {
        if (damped) {
          f += forces_.force_damp[i];
          tq += forces_.torque_damp[i];
        }
        // Mass-proportional damping on the velocity relative to the reference wall,
        // centred in time: dv_rel/dt = F/m - a_ref - alpha v_rel.
        const Vec2 vr_old = v_old - ref_v_old;
        const double c = 0.5 * alpha * dt;
        const Vec2 vr_new = ((1.0 - c) * vr_old + dt * (f / m - ref_acc)) / (1.0 + c);
        v_new = vr_new + ref_v_new;
        w_new = ((1.0 - c) * w_old + dt * tq / inert) / (1.0 + c);
        const Vec2 vc = 0.5 * (v_old + v_new);
        const double wc = 0.5 * (w_old + w_new);
        // Power of the damping forces on the particle, booked as a loss.
        double p = -alpha * m * (0.5 * (vr_old + vr_new)).dot(vc) - alpha * inert * wc * wc;
        if (damped) p += forces_.force_damp[i].dot(vc) + forces_.torque_damp[i] * wc;
        ray -= dt * p;
      }
      if (record_energy) {
        ke += 0.5 * (m * v_old.dot(v_new) + inert * w_old * w_new);
      }
      ps_.v[i] = v_new;
      ps_.omega[i] = w_new;
      ps_.x[i] += dt * v_new;
      ps_.theta[i] += dt * w_new;
      const Vec2& xn = ps_.x[i];
      const bool finite = std::isfinite(xn.x()) && std::isfinite(xn.y()) &&
                          std::isfinite(ps_.theta[i]) && std::isfinite(w_new);
      const bool inside = xn.y() >= dom.y_min && xn.y() <= dom.y_max &&
                          (dom.periodic_x || (xn.x() >= dom.x_min && xn.x() <= dom.x_max));
      if ((!finite || !inside) && bad < 0) bad = static_cast<std::int64_t>(i);
    }
    blk_ray[b] = ray;
    blk_loc[b] = loc;
    blk_ke[b] = ke;
    blk_unb[b] = unb;
    blk_bad[b] = bad;
  }
  double ray = 0.0, loc = 0.0, ke = 0.0, unb = 0.0;
  std::int64_t bad = -1;
  for (std::size_t b = 0; b < nb; ++b) {
    ray += blk_ray[b];
    loc += blk_loc[b];
    ke += blk_ke[b];
    unb = std::max(unb, blk_unb[b]);
    if (bad < 0) bad = blk_bad[b];
  }
  const double loss_rayleigh_prev = loss_rayleigh_, loss_local_prev = loss_local_;
  loss_rayleigh_ += ray;
  loss_local_ += loc;
  max_unbalanced_ = unb;

  // Walls: work of the prescribed motion against the particle forces, then move.
  double work = 0.0;
  for (std::size_t i : wall_particles_) {
    const auto w = static_cast<std::size_t>(ps_.wall[i]);
    const Vec2 v_new = walls_[w].velocity();
    const Vec2 vc = 0.5 * (wall_v_old[w] + v_new);
    Vec2 f = forces_.force[i];
    if (damped) {
      f += forces_.force_damp[i];
      // The damping force on a wall particle dissipates too (its reaction is the motor's).
      loss_rayleigh_ -= dt * forces_.force_damp[i].dot(vc);
    }
    work -= dt * f.dot(vc);
    ps_.v[i] = v_new;
    ps_.x[i] = ps_.x0[i] + walls_[w].displacement();
  }
  if (!side_.empty()) work += side_work(dt);
  const double work_walls_prev = work_walls_;
  work_walls_ += work;

  // Monitors: acceleration of this step.
  for (std::size_t k = 0; k < monitors_.size(); ++k) {
    const Vec2 v_new = ps_.v[monitors_[k].particle];
    monitor_acc_[k] = (v_new - monitor_v_prev_[k]) / dt;
    monitor_v_prev_[k] = v_new;
  }
  if (record_energy) {
    // The step's increments are centred on t_n: half of each belongs before t_n.
    EnergyState& e = energy_;
    e.time = time_;
    e.kinetic = ke;
    e.strain = strain_n;
    e.work_gravity = work_gravity_n;
    e.work_walls = 0.5 * (work_walls_prev + work_walls_);
    e.damping_loss = 0.5 * (loss_rayleigh_prev + loss_rayleigh_);
    e.local_damping_loss = 0.5 * (loss_local_prev + loss_local_);
    e.plastic_loss = plastic_n - plastic_at_stage_;
    e.fracture_loss = loss_fracture_;
    if (contact_) {
      e.contact_energy = contact_->spring_energy();
      e.contact_loss = contact_->dissipated() - contact_at_stage_;
    }
    e.initial = initial_energy_;
  }

  time_ += dt;
  ++steps_;
  ++total_steps_;
  times_.update += lap(clock);
  if (bad >= 0) check_state(bad);

  // Phase: fracture. Particles whose return went to the apex cut their stretched bonds;
  // the bonds' strain energy is booked as dissipated.
  if (cutting_enabled_) {
    bool any = false;
    for (std::size_t i = 0; i < ps_.size() && !any; ++i) any = plastic_.tensile[i] != 0;
    if (any) {
      std::vector<std::uint8_t> failing(plastic_.tensile);
      for (std::size_t i = 0; i < ps_.size(); ++i) {
        const auto m = static_cast<std::size_t>(ps_.material[i]);
        if (!scene_.materials[m].cutting) failing[i] = 0;
      }
      const double before = op_->strain_energy(ps_, &plastic_);
      const std::size_t cut = op_->cut_stretched_bonds(ps_, failing, &hook_, contact_ ? contact_->contact_distance() : 0.0);
      if (cut > 0) {
        bonds_cut_ += cut;
        if (contact_) contact_->invalidate();
        loss_fracture_ += before - op_->strain_energy(ps_, &plastic_);
      }
    }
    times_.fracture += lap(clock);
  }
}

void Simulation::set_wall_path(std::size_t k, std::function<Vec2(double)> path) {
  walls_.at(k) = WallDriver(std::move(path));
}

const PlasticState* Simulation::plastic_ptr() const { return plastic_enabled_ ? &plastic_ : nullptr; }

double Simulation::plastic_dissipation() const {
  return plastic_enabled_ ? deterministic_sum(plastic_.dissipation) : 0.0;
}

void Simulation::check_state(std::int64_t first_bad) const {
  const auto i = static_cast<std::size_t>(first_bad);
  const Vec2& x = ps_.x[i];
  std::ostringstream s;
  s.precision(6);
  s << "run unstable at step " << total_steps_ << " (stage " << stage_ << ", t = " << time_
    << " s): particle " << i << " at " << vec_str(x) << " ";
  if (!std::isfinite(x.x()) || !std::isfinite(x.y()) || !std::isfinite(ps_.theta[i]) ||
      !std::isfinite(ps_.omega[i])) {
    s << "has a non-finite position or rotation (velocity " << vec_str(ps_.v[i]) << ", theta "
      << ps_.theta[i] << ")";
  } else {
    const DomainSpec& d = scene_.domain;
    s << "left the domain [" << d.x_min << ", " << d.x_max << "] x [" << d.y_min << ", " << d.y_max
      << "] (velocity " << vec_str(ps_.v[i]) << ")";
  }
  s << "; dt = " << dt_.dt << " s (" << dt_.limit << " limit; the operator's stable Courant number is "
    << dt_.courant_critical << ")";
  throw RunError(s.str());
}

double Simulation::gravity_work() const {
  std::vector<double> wg(ps_.size(), 0.0);
  for (std::size_t i = 0; i < ps_.size(); ++i)
    if (ps_.is_soil(i)) wg[i] = ps_.mass[i] * gravity_.dot(ps_.x[i] - x_stage_[i]);
  return deterministic_sum(wg);
}

StageResult Simulation::run_stage(const StageSpec& stage, Observer* obs) {
  // Observer calls are the output phase of phase_times().
  const auto observe = [&](auto call) {
    auto clock = std::chrono::steady_clock::now();
    call(*obs);
    times_.output += lap(clock);
  };
  StageResult r;
  r.name = stage.name;
  r.type = stage.type;
  if (stage.type == StageType::kGeostatic) {
    begin_stage(stage.name);
    local_alpha_ = stage.local_damping;
    double mean_weight = 0.0;
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (ps_.is_soil(i)) mean_weight += ps_.mass[i] * gravity_.norm();
    mean_weight /= static_cast<double>(std::max<std::size_t>(soil_count_, 1));
    if (mean_weight <= 0.0) mean_weight = 1.0;
    constexpr int kCheckEvery = 25;
    r.converged = false;
    while (r.steps < stage.max_steps) {
      const bool check = (r.steps + 1) % kCheckEvery == 0;
      step(true, check);
      ++r.steps;
      if (obs && r.steps % 500 == 0) observe([&](Observer& o) { o.on_progress(*this, 0.0); });
      if (check) {
        const EnergyState e = energy();
        r.force_ratio = max_unbalanced_ / mean_weight;
        r.kinetic_ratio = e.kinetic / std::max(std::abs(e.work_gravity), 1e-300);
        if (r.force_ratio < stage.force_tolerance && r.kinetic_ratio < stage.kinetic_tolerance) {
          r.converged = true;
          break;
        }
      }
    }
    if (obs) observe([&](Observer& o) { o.on_snapshot(*this); });
    // Keep positions, rotations, bonds and stresses; restart motion and displacements.
    for (std::size_t i = 0; i < ps_.size(); ++i) {
      ps_.x_ref[i] = ps_.x[i];
      if (ps_.is_soil(i)) {
        ps_.v[i].setZero();
        ps_.omega[i] = 0.0;
      }
    }
    std::fill(maxwell_z_.begin(), maxwell_z_.end(), Vec2::Zero());
    std::fill(maxwell_spin_.begin(), maxwell_spin_.end(), 0.0);
    base_d_ref_ = reference_wall_ >= 0 ? walls_[static_cast<std::size_t>(reference_wall_)].displacement()
                                       : Vec2(Vec2::Zero());
    // Dashpot sides keep the rollers' horizontal reaction of the last step.
    for (auto& sp : side_) sp.f_static = sp.reaction.x();
    // Compliant bases keep the static horizontal reaction (the forces of the last step).
    for (auto& c : compliant_) {
      c.f_static = 0.0;
      for (std::size_t i : wall_particles_) {
        if (static_cast<std::size_t>(ps_.wall[i]) == c.wall) c.f_static += forces_.force[i].x();
      }
    }
    return r;
  }

  const bool settle = stage.type == StageType::kSettle;
  const bool first = !clock_started_;
  begin_stage(stage.name, !first);
  clock_started_ = true;
  if (settle) {
    hold_walls_ = true;
    for (auto& w : walls_) w.hold();
    for (std::size_t i : wall_particles_) ps_.v[i].setZero();
  } else {
    hold_walls_ = false;
  }
  r.t_start = time_;
  const double t_end = time_ + stage.duration;
  const double dt = dt_.dt;
  const auto n_steps = static_cast<std::int64_t>(std::ceil(stage.duration / dt - 1e-9));
  const double h_int = scene_.output.history_interval;
  const double s_int = scene_.output.snapshot_interval;
  const double big = std::numeric_limits<double>::max();
  const auto next_multiple = [&](double interval) {
    return interval > 0.0 ? (std::floor(time_ / interval + 1e-9) + 1.0) * interval : big;
  };
  double next_history = next_multiple(h_int), next_snapshot = next_multiple(s_int);
  if (obs && first) {
    observe([&](Observer& o) { o.on_history(*this); });
    observe([&](Observer& o) { o.on_snapshot(*this); });
  }
  constexpr int kSettleCheck = 25;
  for (std::int64_t k = 0; k < n_steps; ++k) {
    const double t_next = time_ + dt;
    bool last = k + 1 == n_steps;
    const bool check = settle && (k + 1) % kSettleCheck == 0;
    const bool history_due = h_int <= 0.0 || t_next >= next_history - 1e-12 * dt;
    step(false, last || history_due || check);
    ++r.steps;
    if (check) {
      double vmax = 0.0;
      for (std::size_t i = 0; i < ps_.size(); ++i)
        if (ps_.is_soil(i)) vmax = std::max(vmax, ps_.v[i].norm());
      r.max_speed = vmax;
      if (vmax < stage.velocity_tolerance) last = true;
    }
    if (obs && (last || history_due)) {
      observe([&](Observer& o) { o.on_history(*this); });
      while (next_history <= time_ + 1e-12 * dt) next_history += h_int > 0.0 ? h_int : dt;
    }
    if (obs && !last && time_ >= next_snapshot - 1e-12 * dt) {
      observe([&](Observer& o) { o.on_snapshot(*this); });
      while (next_snapshot <= time_ + 1e-12 * dt) next_snapshot += s_int;
    }
    if (obs && (k % 256 == 255)) observe([&](Observer& o) { o.on_progress(*this, t_end); });
    if (last) break;
  }
  if (settle) {
    double vmax = 0.0;
    for (std::size_t i = 0; i < ps_.size(); ++i)
      if (ps_.is_soil(i)) vmax = std::max(vmax, ps_.v[i].norm());
    r.max_speed = vmax;
    r.converged = vmax < stage.velocity_tolerance;
  }
  r.t_end = time_;
  if (obs && (r.steps > 0 || !first)) observe([&](Observer& o) { o.on_snapshot(*this); });
  return r;
}

std::vector<StageResult> Simulation::run_stages(Observer* obs) {
  std::vector<StageResult> out;
  for (const StageSpec& st : scene_.run_stages()) out.push_back(run_stage(st, obs));
  return out;
}

GeostaticResult Simulation::run_geostatic(Observer* obs) {
  GeostaticResult g;
  if (!scene_.geostatic.enabled) {
    begin_stage("geostatic");
    return g;
  }
  StageSpec st;
  st.type = StageType::kGeostatic;
  st.name = "geostatic";
  st.local_damping = scene_.geostatic.local_damping;
  st.force_tolerance = scene_.geostatic.force_tolerance;
  st.kinetic_tolerance = scene_.geostatic.kinetic_tolerance;
  st.max_steps = scene_.geostatic.max_steps;
  const StageResult r = run_stage(st, obs);
  g.steps = r.steps;
  g.converged = r.converged;
  g.force_ratio = r.force_ratio;
  g.kinetic_ratio = r.kinetic_ratio;
  return g;
}

void Simulation::run_dynamic(Observer* obs) {
  StageSpec st;
  st.type = StageType::kDynamic;
  st.name = "dynamic";
  st.duration = scene_.time.duration;
  clock_started_ = false;
  run_stage(st, obs);
}

// Monitor values refer to t_n = time() - dt, the centre of the last step, like the energies.
Vec2 Simulation::monitor_displacement(std::size_t k) const {
  const std::size_t i = monitors_[k].particle;
  return ps_.x[i] - (steps_ > 0 ? Vec2(dt_.dt * ps_.v[i]) : Vec2(Vec2::Zero())) - ps_.x_ref[i] -
         base_displacement();
}
Vec2 Simulation::base_displacement() const {
  if (reference_wall_ < 0) return Vec2::Zero();
  const WallDriver& w = walls_[static_cast<std::size_t>(reference_wall_)];
  return w.displacement() - (steps_ > 0 ? Vec2(dt_.dt * w.velocity()) : Vec2(Vec2::Zero())) - base_d_ref_;
}
Vec2 Simulation::base_velocity() const {
  return reference_wall_ >= 0 ? walls_[static_cast<std::size_t>(reference_wall_)].velocity() : Vec2(Vec2::Zero());
}
Vec2 Simulation::monitor_velocity(std::size_t k) const {
  return ps_.v[monitors_[k].particle] - 0.5 * dt_.dt * monitor_acc_[k];
}
Vec2 Simulation::monitor_acceleration(std::size_t k) const { return monitor_acc_[k]; }
Vec2 Simulation::base_acceleration() const { return base_acc_; }
Vec2 Simulation::input_acceleration() const {
  return compliant_.empty() ? base_acc_ : compliant_.front().input.acceleration();
}

void Simulation::snapshot_fields(SnapshotFields& out) const {
  const std::size_t n = ps_.size();
  out.position.resize(2 * n);
  out.displacement.resize(2 * n);
  out.velocity.resize(2 * n);
  out.rotation.resize(n);
  // Displacements relative to the damping reference wall (the base) at this instant.
  const Vec2 base_d = reference_wall_ >= 0
                          ? Vec2(walls_[static_cast<std::size_t>(reference_wall_)].displacement() - base_d_ref_)
                          : Vec2(Vec2::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    out.position[2 * i] = ps_.x[i].x();
    out.position[2 * i + 1] = ps_.x[i].y();
    const Vec2 d = ps_.x[i] - ps_.x_ref[i] - base_d;
    out.displacement[2 * i] = d.x();
    out.displacement[2 * i + 1] = d.y();
    out.velocity[2 * i] = ps_.v[i].x();
    out.velocity[2 * i + 1] = ps_.v[i].y();
    out.rotation[i] = ps_.theta[i];
  }
  op_->strain_stress(ps_, out.strain, out.stress, plastic_ptr());
  if (plastic_enabled_) {
    out.plastic_strain.assign(plastic_.equivalent.begin(), plastic_.equivalent.end());
    out.cut_bonds.assign(op_->cut_count().begin(), op_->cut_count().end());
  } else {
    out.plastic_strain.clear();
    out.cut_bonds.clear();
  }
  if (contact_) {
    out.contacts.assign(contact_->contact_count().begin(), contact_->contact_count().end());
  } else {
    out.contacts.clear();
  }
}

}  // namespace embank::solver
