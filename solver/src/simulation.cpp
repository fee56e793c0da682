#include "embank/solver/simulation.h"

#include <cmath>
#include <sstream>

#include "compliant_base.h"
#include "component.h"
#include "components.h"
#include "liquefaction.h"
#include "damping.h"
#include "embank/core/error.h"
#include "embank/geometry/lattice.h"
#include "embank/geometry/particle_lattice.h"
#include "energy.h"
#include "fracture.h"
#include "integrator.h"
#include "monitors.h"
#include "sides.h"
#include "time_step.h"
#include "walls.h"

namespace embank::solver {
namespace {

static_assert(kPhaseCount == 7, "Simulation::phase_ holds one list per phase");

/// The index of phase p in Simulation::phase_.
constexpr std::size_t index_of(Phase p) {
  std::size_t k = 0;
  while ((1u << k) != static_cast<unsigned>(p)) ++k;
  return k;
}

std::string vec_str(const Vec2& v) {
  std::ostringstream s;
  s.precision(6);
  s << "(" << v.x() << ", " << v.y() << ")";
  return s.str();
}

}  // namespace

Simulation::Simulation(const Scene& scene)
    : Simulation(scene, geometry::rectangles_lattice(scene)) {}

Simulation::Simulation(const Scene& scene, const geometry::ParticleLattice& lattice)
    : state_(build_solver_state(scene, lattice)),
      local_alpha_(state_->scene.geostatic.local_damping) {
  SolverState& s = *state_;
  components_ = std::make_unique<Components>(register_components(s));
  for (unsigned k = 0; k < phase_.size(); ++k)
    phase_[k] = components_->joining(static_cast<Phase>(1u << k));
  integrator_ = std::make_unique<Integrator>();
  s.dt = choose_time_step(s, components_->all);
}

Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;
Simulation::~Simulation() = default;

void Simulation::begin_stage(const std::string& name, bool continue_clock) {
  SolverState& s = *state_;
  s.stage = name;
  if (!continue_clock) {
    s.time = 0.0;
    hold_walls_ = false;
  }
  s.steps = 0;
  for (const auto& k : components_->all) k->begin_stage(s, continue_clock);
}

void Simulation::step(bool geostatic, bool record_energy) {
  SolverState& s = *state_;
  StepContext c;
  c.dt = s.dt.dt;
  c.t = s.time;
  c.geostatic = geostatic;
  c.record_energy = record_energy;
  c.walls_held = hold_walls_;
  c.local_alpha = local_alpha_;
  const auto& joining = [this](Phase p) -> const std::vector<Component*>& {
    return phase_[index_of(p)];
  };

  // Step start: energies at t_n (positions before the update).
  for (Component* k : joining(kStepStart)) k->step_start(s, c);
  // Pre-force: the Maxwell stretch to n; the stiffness damping of the operator.
  for (Component* k : joining(kPreForce)) k->pre_force(s, c);
  // Forces at x_n, theta_n: bonds, material return maps, stiffness damping on the rates
  // at n - 1/2 (or on the Maxwell stretch at n).
  const double material_before = s.op->material_seconds();
  s.op->compute(s.ps, c.stiffness_damping, s.forces, s.materials->hook(), c.damped_rates, record_energy);
  const double material = s.op->material_seconds() - material_before;
  s.times.plasticity += material;
  s.times.bonds += c.lap() - material;
  s.materials->mark_shear_failures(s.ps);
  if (record_energy) c.plastic_dissipation = s.materials->dissipation();
  // Post-force: contact between unbonded particles, added to the elastic force; the
  // relaxation of flowing bonds, once their forces have acted.
  for (Component* k : joining(kPostForce)) k->post_force(s, c);
  // Walls to n + 1: prescribed motions, then compliant walls.
  for (Component* k : joining(kMoveWalls)) k->move_walls(s, c);
  // Pre-update: the reference wall's motion; the sides' forces on soil particles.
  for (Component* k : joining(kPreUpdate)) k->pre_update(s, c);
  // Update: soil particles to n + 1, in fixed blocks for deterministic sums.
  const UpdateSums u = integrator_->update(s, c);
  s.ledger.open_step(u.damping_loss, u.local_damping_loss);
  max_unbalanced_ = u.max_unbalanced;
  max_unbalanced_at_ = u.max_unbalanced_at;
  c.kinetic = u.kinetic;
  // Post-update: wall particles and the walls' work, monitors, the energy record.
  for (Component* k : joining(kPostUpdate)) k->post_update(s, c);
  s.time += c.dt;
  ++s.steps;
  ++s.total_steps;
  s.times.update += c.lap();
  if (u.first_bad >= 0) check_state(u.first_bad);
  // End of step: bonds cut at the apex.
  for (Component* k : joining(kEndOfStep)) k->end_of_step(s, c);
}

void Simulation::set_wall_path(std::size_t k, std::function<Vec2(double)> path) {
  components_->walls->set_path(k, std::move(path));
}

void Simulation::check_state(std::int64_t first_bad) const {
  const SolverState& st = *state_;
  const ParticleSet& ps = st.ps;
  const auto i = static_cast<std::size_t>(first_bad);
  const Vec2& x = ps.x[i];
  std::ostringstream s;
  s.precision(6);
  s << "run unstable at step " << st.total_steps << " (stage " << st.stage << ", t = " << st.time
    << " s): particle " << i << " at " << vec_str(x) << " ";
  if (!std::isfinite(x.x()) || !std::isfinite(x.y()) || !std::isfinite(ps.theta[i]) ||
      !std::isfinite(ps.omega[i])) {
    s << "has a non-finite position or rotation (velocity " << vec_str(ps.v[i]) << ", theta "
      << ps.theta[i] << ")";
  } else {
    const DomainSpec& d = st.scene.domain;
    s << "left the domain [" << d.x_min << ", " << d.x_max << "] x [" << d.y_min << ", " << d.y_max
      << "] (velocity " << vec_str(ps.v[i]) << ")";
  }
  s << "; dt = " << st.dt.dt << " s (" << st.dt.limit
    << " limit; the operator's stable Courant number is " << st.dt.courant_critical << ")";
  throw RunError(s.str());
}

// State.
const Scene& Simulation::scene() const { return state_->scene; }
const ParticleSet& Simulation::particles() const { return state_->ps; }
ParticleSet& Simulation::particles() { return state_->ps; }
const MpsElasticOperator& Simulation::elastic() const { return *state_->op; }
const std::vector<MonitorPoint>& Simulation::monitors() const {
  static const std::vector<MonitorPoint> kNone;
  return components_->monitors ? components_->monitors->points() : kNone;
}
const TimeStepChoice& Simulation::time_step() const { return state_->dt; }
double Simulation::time() const { return state_->time; }
std::int64_t Simulation::step_count() const { return state_->steps; }
std::int64_t Simulation::total_steps() const { return state_->total_steps; }
const std::string& Simulation::stage() const { return state_->stage; }
const EnergyState& Simulation::energy() const { return components_->energy->state(); }
double Simulation::history_time() const {
  return state_->steps > 0 ? state_->time - state_->dt.dt : state_->time;
}
std::size_t Simulation::soil_count() const { return state_->soil_count; }
const ViscousDamping& Simulation::damping() const {
  static const ViscousDamping kUndamped;
  return components_->damping ? components_->damping->params() : kUndamped;
}
bool Simulation::plastic() const { return state_->materials->plastic(); }
bool Simulation::cutting() const { return state_->materials->cutting(); }
const PlasticState& Simulation::plastic_state() const { return state_->materials->state(); }
std::size_t Simulation::bonds_cut() const { return state_->bonds_cut; }
double Simulation::fracture_loss() const {
  return components_->fracture ? components_->fracture->loss() : 0.0;
}
const PhaseTimes& Simulation::phase_times() const { return state_->times; }
const ContactModel* Simulation::contact() const { return state_->contact.get(); }
std::size_t Simulation::side_particle_count() const {
  return components_->sides ? components_->sides->particle_count() : 0;
}
const std::vector<std::pair<std::size_t, std::size_t>>& Simulation::tied_pairs() const {
  static const std::vector<std::pair<std::size_t, std::size_t>> kNone;
  return components_->sides ? components_->sides->tied_pairs() : kNone;
}

// Monitor values refer to t_n = time() - dt, the centre of the last step, like the energies.
Vec2 Simulation::monitor_displacement(std::size_t k) const {
  const SolverState& s = *state_;
  const std::size_t i = monitors()[k].particle;
  return s.ps.x[i] - (s.steps > 0 ? Vec2(s.dt.dt * s.ps.v[i]) : Vec2(Vec2::Zero())) -
         s.ps.x_ref[i] - base_displacement();
}
Vec2 Simulation::base_displacement() const {
  return components_->walls->base_displacement(state_->steps > 0, state_->dt.dt);
}
Vec2 Simulation::base_velocity() const { return components_->walls->base_velocity(); }
Vec2 Simulation::monitor_velocity(std::size_t k) const {
  return state_->ps.v[monitors()[k].particle] - 0.5 * state_->dt.dt * monitor_acceleration(k);
}
Vec2 Simulation::monitor_acceleration(std::size_t k) const {
  return components_->monitors->acceleration(k);
}
bool Simulation::generates_pore_pressure() const { return components_->liquefaction != nullptr; }
double Simulation::monitor_pore_pressure_ratio(std::size_t k) const {
  const Liquefaction* l = components_->liquefaction;
  return l ? l->ratio_at(monitors()[k].particle) : 0.0;
}
Vec2 Simulation::base_acceleration() const { return components_->walls->base_acceleration(); }
Vec2 Simulation::input_acceleration() const {
  return components_->compliant ? components_->compliant->input_acceleration()
                                : base_acceleration();
}

void Simulation::snapshot_fields(SnapshotFields& out) const {
  const SolverState& s = *state_;
  const ParticleSet& ps = s.ps;
  const std::size_t n = ps.size();
  out.position.resize(2 * n);
  out.displacement.resize(2 * n);
  out.velocity.resize(2 * n);
  out.rotation.resize(n);
  // Displacements relative to the damping reference wall (the base) at this instant.
  const Vec2 base_d = components_->walls->base_displacement(false, s.dt.dt);
  for (std::size_t i = 0; i < n; ++i) {
    out.position[2 * i] = ps.x[i].x();
    out.position[2 * i + 1] = ps.x[i].y();
    const Vec2 d = ps.x[i] - ps.x_ref[i] - base_d;
    out.displacement[2 * i] = d.x();
    out.displacement[2 * i + 1] = d.y();
    out.velocity[2 * i] = ps.v[i].x();
    out.velocity[2 * i + 1] = ps.v[i].y();
    out.rotation[i] = ps.theta[i];
  }
  s.op->strain_stress(ps, out.strain, out.stress, s.materials->state_ptr());
  if (s.materials->plastic()) {
    out.plastic_strain.assign(s.materials->state().equivalent.begin(),
                              s.materials->state().equivalent.end());
    out.cut_bonds.assign(s.op->cut_count().begin(), s.op->cut_count().end());
  } else {
    out.plastic_strain.clear();
    out.cut_bonds.clear();
  }
  if (s.contact) {
    out.contacts.assign(s.contact->contact_count().begin(), s.contact->contact_count().end());
  } else {
    out.contacts.clear();
  }
  out.pore_pressure.clear();
  if (s.pore != nullptr) {
    out.pore_pressure.assign(n, 0.0);
    for (std::size_t i = 0; i < n; ++i)
      if (ps.is_soil(i)) out.pore_pressure[i] = s.pore->value(ps.x[i].x(), ps.x[i].y());
  }
  out.excess_pore_pressure.clear();
  out.ru.clear();
  out.t_liquefied.clear();
  out.cyclic_stress_ratio.clear();
  out.liquefaction_fs.clear();
  if (const Liquefaction* l = components_->liquefaction) {
    out.cyclic_stress_ratio = l->cyclic_stress_ratio(n);
    out.liquefaction_fs = l->safety_factor(n);
    out.excess_pore_pressure = l->excess_pore_pressure(n);
    for (std::size_t i = 0; i < n; ++i) out.pore_pressure[i] += out.excess_pore_pressure[i];
    out.ru = l->ratio(n);
    out.t_liquefied = l->liquefied_at(n);
  }
}

}  // namespace embank::solver
