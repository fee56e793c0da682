#include "contact_forces.h"

namespace embank::solver {

void ContactForces::post_force(SolverState& s, StepContext& c) {
  ContactModel& contact = *s.contact;
  const double rebuild_before = contact.rebuild_seconds();
  contact.compute(s.ps, *s.op, c.dt, s.forces.force, s.forces.torque);
  const double rebuild = contact.rebuild_seconds() - rebuild_before;
  s.times.neighbours += rebuild;
  s.times.contact += c.lap() - rebuild;
}

void ContactForces::post_update(SolverState& s, StepContext& c) {
  s.contact->book_dashpots(s.ps, c.dt);  // booked with the update's time
}

void ContactForces::begin_stage(SolverState& s, bool) {
  dissipated_at_stage_ = s.contact->dissipated();
}

void ContactForces::limit_time_step(const SolverState& s, TimeStepChoice& c) const {
  c.dt_contact = s.contact->stable_dt(s.ps);
}

double ContactForces::stored_energy(const SolverState& s) const {
  return s.contact->spring_energy();
}

void ContactForces::add_energy(const SolverState& s, EnergyState& e) const {
  e.contact_energy = s.contact->spring_energy();
  // Centred on t_n like the ledger's losses: half the dashpots' loss of the step that
  // started at t_n belongs after it.
  e.contact_loss = s.contact->dissipated() - dissipated_at_stage_ - 0.5 * s.contact->last_dashpot_loss();
}

void ContactForces::save(const SolverState&, StateWriter& w) const { w.io(dissipated_at_stage_); }

void ContactForces::load(SolverState&, StateReader& r) { r.io(dissipated_at_stage_); }

}  // namespace embank::solver
