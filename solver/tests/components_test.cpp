// The time loop's components one by one (solver/src/component.h): each is built on the
// shared state of a small scene (build_solver_state) and driven through its hooks with a
// hand-made step context, without the rest of the step.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "compliant_base.h"
#include "component.h"
#include "components.h"
#include "contact_forces.h"
#include "damping.h"
#include "embank/geometry/particle_lattice.h"
#include "embank/solver/simulation.h"
#include "energy.h"
#include "flow_relaxation.h"
#include "fracture.h"
#include "integrator.h"
#include "liquefaction.h"
#include "monitors.h"
#include "pore_water.h"
#include "sides.h"
#include "test_scenes.h"
#include "walls.h"

namespace embank::solver {
namespace {

/// The shared soil layer at l0 = 0.5 m (c = 10 kPa, phi = 30 deg when plastic) on a base
/// moving at `base_velocity` in x (constant from t = 0), undamped, without gravity.
Scene layer(double base_velocity = 0.0, const std::string& model = "linear_elastic") {
  MotionSpec motion;
  if (base_velocity != 0.0) {
    motion.type = MotionType::kTable;
    motion.quantity = MotionQuantity::kVelocity;
    motion.table = {{0.0, base_velocity}, {100.0, base_velocity}};
  }
  return testing::soil_layer(
      0.5, testing::make_material("soil", model, 2e7, 0.3, 1800.0, 10e3, 30.0), motion);
}

std::unique_ptr<SolverState> state_of(const Scene& s) {
  auto st = build_solver_state(s, geometry::rectangles_lattice(s));
  st->dt.dt = 1e-4;
  st->forces.force.assign(st->ps.size(), Vec2::Zero());
  st->forces.torque.assign(st->ps.size(), 0.0);
  return st;
}

StepContext context(const SolverState& s, bool geostatic = false, bool record_energy = false) {
  StepContext c;
  c.dt = s.dt.dt;
  c.t = s.time;
  c.geostatic = geostatic;
  c.record_energy = record_energy;
  return c;
}

std::vector<std::string> names(const std::vector<Component*>& list) {
  std::vector<std::string> out;
  for (const Component* k : list) out.emplace_back(k->name());
  return out;
}

// ---- Registration -------------------------------------------------------------------------

// A scene pays only for what it uses: an elastic, undamped scene without sides, monitors or
// contact runs the walls and the energy book, nothing else.
TEST(Registration, ElasticUndampedSceneRegistersOnlyWallsAndEnergy) {
  auto s = state_of(layer());
  const Components r = register_components(*s);
  std::vector<Component*> all;
  for (const auto& k : r.all) all.push_back(k.get());
  EXPECT_EQ(names(all), (std::vector<std::string>{"walls", "energy"}));
  EXPECT_EQ(r.compliant, nullptr);
  EXPECT_EQ(r.sides, nullptr);
  EXPECT_EQ(r.damping, nullptr);
  EXPECT_EQ(r.monitors, nullptr);
  EXPECT_EQ(r.fracture, nullptr);
  EXPECT_TRUE(r.joining(kPreForce).empty());
  EXPECT_TRUE(r.joining(kPostForce).empty());
  EXPECT_TRUE(r.joining(kEndOfStep).empty());
}

// Every component, in the documented order, each in the phases it declares.
TEST(Registration, SceneUsingEverythingRegistersEveryComponentInOrder) {
  Scene sc = layer(0.1, "drucker_prager");
  sc.materials[0].cutting = true;
  sc.materials[0].flow_relaxation = 0.1;
  sc.walls[0].compliant.halfspace_vs = 300.0;
  sc.geometry.left.type = SideBoundary::kRoller;
  sc.geometry.right.type = SideBoundary::kDashpot;
  sc.damping.ratio = 0.05;
  sc.damping.f1 = 2.0;
  sc.damping.f2 = 20.0;
  sc.damping.cutoff = 100.0;
  MonitorSpec m;
  m.name = "top";
  m.position = {0.0, 3.0};
  sc.monitors.push_back(m);
  auto s = state_of(sc);
  ASSERT_NE(s->contact, nullptr);  // contact auto: bonds can be cut
  const Components r = register_components(*s);
  std::vector<Component*> all;
  for (const auto& k : r.all) all.push_back(k.get());
  EXPECT_EQ(names(all),
            (std::vector<std::string>{"walls", "compliant_base", "sides", "damping", "contact",
                                      "monitors", "flow_relaxation", "fracture", "energy"}));
  EXPECT_EQ(names(r.joining(kStepStart)), (std::vector<std::string>{"energy"}));
  EXPECT_EQ(names(r.joining(kPreForce)), (std::vector<std::string>{"damping"}));
  EXPECT_EQ(names(r.joining(kPostForce)),
            (std::vector<std::string>{"contact", "flow_relaxation"}));
  EXPECT_EQ(names(r.joining(kMoveWalls)), (std::vector<std::string>{"walls", "compliant_base"}));
  EXPECT_EQ(names(r.joining(kPreUpdate)), (std::vector<std::string>{"walls", "sides"}));
  EXPECT_EQ(names(r.joining(kPostUpdate)),
            (std::vector<std::string>{"walls", "sides", "contact", "monitors", "energy"}));
  EXPECT_EQ(names(r.joining(kEndOfStep)), (std::vector<std::string>{"fracture"}));
}

// ---- Walls --------------------------------------------------------------------------------

// The work of a prescribed motion is -dt F . v_c summed over the wall particles, F with the
// stiffness damping force; that force's own share is booked as damping loss. The wall
// particles end where the motion puts them.
TEST(Walls, BookTheWorkOfTheirMotionAndTheDampingLossOnWallParticles) {
  auto s = state_of(layer(0.2));
  Walls walls(*s);
  walls.choose_reference(s->scene);
  ASSERT_EQ(walls.reference(), 0);
  walls.begin_stage(*s, false);
  const std::size_t n = s->ps.size();
  s->forces.force_damp.assign(n, Vec2::Zero());
  for (std::size_t i : walls.particles()) {
    s->forces.force[i] = Vec2(2.0, -1.0);
    s->forces.force_damp[i] = Vec2(0.5, 0.25);
  }
  StepContext c = context(*s);
  const Vec2 v_old = walls.drivers()[0].velocity();
  walls.move_walls(*s, c);
  walls.pre_update(*s, c);
  const Vec2 v_new = walls.drivers()[0].velocity();
  EXPECT_EQ(v_new, Vec2(0.2, 0.0));
  EXPECT_EQ(c.ref_v_old, v_old);
  EXPECT_EQ(c.ref_v_new, v_new);
  EXPECT_EQ(c.ref_acc, Vec2((v_new - v_old) / c.dt));
  walls.post_update(*s, c);
  const Vec2 vc = 0.5 * (v_old + v_new);
  const double count = static_cast<double>(walls.particles().size());
  ASSERT_GT(count, 0.0);
  const double work = -count * c.dt * Vec2(2.5, -0.75).dot(vc),
               loss = -count * c.dt * Vec2(0.5, 0.25).dot(vc);
  EXPECT_NEAR(c.wall_work, work, 1e-12 * std::abs(work));
  EXPECT_NEAR(s->ledger.damping_loss, loss, 1e-12 * std::abs(loss));
  for (std::size_t i : walls.particles()) {
    EXPECT_EQ(s->ps.v[i], v_new);
    EXPECT_EQ(s->ps.x[i], Vec2(s->ps.x0[i] + walls.drivers()[0].displacement()));
  }
  EXPECT_NEAR(walls.drivers()[0].displacement().x(), c.dt * 0.2, 1e-18);
}

// Geostatic stages and held walls do not move them.
TEST(Walls, StandStillInGeostaticStagesAndWhenHeld) {
  auto s = state_of(layer(0.2));
  Walls walls(*s);
  walls.choose_reference(s->scene);
  walls.begin_stage(*s, false);
  StepContext geo = context(*s, true);
  walls.move_walls(*s, geo);
  EXPECT_EQ(walls.drivers()[0].displacement(), Vec2(Vec2::Zero()));
  StepContext held = context(*s);
  held.walls_held = true;
  walls.move_walls(*s, held);
  EXPECT_EQ(walls.drivers()[0].displacement(), Vec2(Vec2::Zero()));
}

// The solver reads no files: a record or synthetic motion must come resolved.
TEST(Walls, RefuseAnUnresolvedSyntheticMotion) {
  Scene sc = layer();
  sc.walls[0].motion.type = MotionType::kSynthetic;
  sc.walls[0].motion.pga_g = 0.1;
  sc.walls[0].motion.duration = 1.0;
  auto s = state_of(sc);
  EXPECT_THROW(Walls w(*s), std::logic_error);
}

// ---- Compliant base -----------------------------------------------------------------------

// With no soil force the base follows the outcrop velocity through its dashpot:
// v+ = ((M - h) v- + dt C v_out) / (M + h), h = C dt / 2; it stands still in geostatic
// stages.
TEST(CompliantBase, UnloadedBaseFollowsTheOutcropThroughItsDashpot) {
  Scene sc = layer(0.2);
  sc.walls[0].compliant.halfspace_vs = 300.0;
  auto s = state_of(sc);
  Walls walls(*s);
  CompliantBase base(*s, walls);
  ASSERT_FALSE(base.empty());
  ASSERT_TRUE(walls.drivers()[0].free());
  walls.begin_stage(*s, false);
  base.begin_stage(*s, false);
  StepContext geo = context(*s, true);
  base.move_walls(*s, geo);
  EXPECT_EQ(walls.drivers()[0].velocity(), Vec2(Vec2::Zero()));
  StepContext c = context(*s);
  base.move_walls(*s, c);
  const CompliantBase::Wall& w = base.walls()[0];
  const double v_out = 0.5 * (0.0 + 0.2);  // the outcrop's velocity from -dt/2 (at rest) to dt/2
  const double h = 0.5 * w.c * c.dt;
  EXPECT_DOUBLE_EQ(walls.drivers()[0].velocity().x(), c.dt * w.c * v_out / (w.mass + h));
  EXPECT_EQ(walls.drivers()[0].velocity().y(), 0.0);
  EXPECT_EQ(base.input_acceleration(), Vec2(Vec2(0.2, 0.0) / c.dt));
}

// ---- Sides --------------------------------------------------------------------------------

// A roller side holds its particles' x velocity at zero in a geostatic stage: the update
// stops them, and the work of the side's reaction is booked with the walls'.
TEST(Sides, RollerStopsItsParticlesInAGeostaticStageAndBooksTheWork) {
  Scene sc = layer();
  sc.geometry.left.type = SideBoundary::kRoller;
  auto s = state_of(sc);
  Sides sides(*s);
  ASSERT_GT(sides.particle_count(), 0u);
  EXPECT_TRUE(sides.tied_pairs().empty());
  for (std::size_t i = 0; i < s->ps.size(); ++i) s->ps.v[i] = Vec2(0.2, 0.1);
  StepContext c = context(*s, true);
  sides.pre_update(*s, c);
  std::vector<std::size_t> held;  // the particles whose force the side replaced
  for (std::size_t i = 0; i < s->ps.size(); ++i)
    if (s->forces.force[i].x() != 0.0) held.push_back(i);
  EXPECT_EQ(held.size(), sides.particle_count());
  Integrator().update(*s, c);
  double expected = 0.0;
  for (std::size_t i : held) {
    EXPECT_NEAR(s->ps.v[i].x(), 0.0, 1e-15);
    EXPECT_EQ(s->ps.v[i].y(), 0.1);  // free vertically
    expected += c.dt * (-s->ps.mass[i] * 0.2 / c.dt) * 0.5 * (0.2 + s->ps.v[i].x());
  }
  EXPECT_LT(expected, 0.0);
  sides.post_update(*s, c);
  EXPECT_NEAR(c.wall_work, expected, 1e-12 * std::abs(expected));
}

// ---- Damping ------------------------------------------------------------------------------

// The Maxwell element's bound is the undamped limit of the operator stiffened by its
// spring, 0.9 (2 / omega_max) / sqrt(1 + kappa); Rayleigh's dashpot's is
// 0.9 (2 / omega_max) (sqrt(1 + xi^2) - xi). Through Simulation too: the same number.
TEST(Damping, StepBoundIsTheStabilityLimitOfTheDampedScheme) {
  Scene sc = layer();
  sc.damping.ratio = 0.1;
  sc.damping.f1 = 10.0;
  sc.damping.f2 = 100.0;
  auto s = state_of(sc);
  const ViscousDamping dashpot = ViscousDamping::from_spec(sc.damping);
  sc.damping.cutoff = 300.0;
  const ViscousDamping maxwell = ViscousDamping::from_spec(sc.damping);
  ASSERT_GT(maxwell.kappa(), 0.0);
  TimeStepChoice c;
  c.omega_max = 2.0e4;
  Damping(*s, maxwell).limit_time_step(*s, c);
  EXPECT_EQ(c.dt_stability, 0.9 * (2.0 / c.omega_max) / std::sqrt(1.0 + maxwell.kappa()));
  Damping(*s, dashpot).limit_time_step(*s, c);
  const double xi = 0.5 * dashpot.beta * c.omega_max;
  EXPECT_EQ(c.dt_stability, 0.9 * (2.0 / c.omega_max) * (std::sqrt(1.0 + xi * xi) - xi));

  Simulation sim(sc);
  const TimeStepChoice& t = sim.time_step();
  EXPECT_EQ(sim.damping().maxwell_rate, maxwell.maxwell_rate);
  EXPECT_EQ(t.dt_stability, 0.9 * (2.0 / t.omega_max) / std::sqrt(1.0 + maxwell.kappa()));
}

// Pre-force: the Maxwell stretch advances exactly for the rate held over the step, and the
// operator gets kappa with the stretch; the dashpot gives beta; geostatic stages nothing.
TEST(Damping, GivesTheOperatorItsInputsAndAdvancesTheMaxwellStretch) {
  Scene sc = layer();
  sc.damping.ratio = 0.1;
  sc.damping.f1 = 10.0;
  sc.damping.f2 = 100.0;
  sc.damping.cutoff = 300.0;
  auto s = state_of(sc);
  for (std::size_t i = 0; i < s->ps.size(); ++i) {
    s->ps.v[i] = Vec2(0.01 * static_cast<double>(i % 7), -0.02);
    s->ps.omega[i] = 0.3;
  }
  const ViscousDamping d = ViscousDamping::from_spec(sc.damping);
  Damping damping(*s, d);
  StepContext geo = context(*s, true);
  damping.pre_force(*s, geo);
  EXPECT_EQ(geo.stiffness_damping, 0.0);
  EXPECT_EQ(geo.damped_rates, nullptr);
  EXPECT_EQ(geo.alpha, 0.0);
  StepContext c = context(*s);
  damping.pre_force(*s, c);
  EXPECT_EQ(c.alpha, d.alpha);
  EXPECT_EQ(c.stiffness_damping, d.kappa());
  ASSERT_NE(c.damped_rates, nullptr);
  const double gain = -std::expm1(-d.maxwell_rate * c.dt) / d.maxwell_rate;
  for (std::size_t i = 0; i < s->ps.size(); ++i) {
    EXPECT_EQ(c.damped_rates->v[i], Vec2(gain * s->ps.v[i]));
    EXPECT_EQ(c.damped_rates->omega[i], gain * 0.3);
  }
  damping.end_geostatic(*s);
  EXPECT_EQ(c.damped_rates->v[0], Vec2(Vec2::Zero()));

  sc.damping.cutoff = 0.0;
  Damping dashpot(*s, ViscousDamping::from_spec(sc.damping));
  StepContext r = context(*s);
  dashpot.pre_force(*s, r);
  EXPECT_EQ(r.stiffness_damping, ViscousDamping::from_spec(sc.damping).beta);
  EXPECT_EQ(r.damped_rates, nullptr);
}

// ---- Contact ------------------------------------------------------------------------------

TEST(ContactForces, BoundTheStepByTheContactSpringsAndHoldTheirEnergy) {
  Scene sc = layer();
  sc.contact.mode = ContactMode::kOn;
  auto s = state_of(sc);
  ASSERT_NE(s->contact, nullptr);
  ContactForces contact;
  TimeStepChoice c;
  contact.limit_time_step(*s, c);
  EXPECT_EQ(c.dt_contact, s->contact->stable_dt(s->ps));
  EXPECT_GT(c.dt_contact, 0.0);
  contact.begin_stage(*s, false);
  EnergyState e;
  contact.add_energy(*s, e);
  EXPECT_EQ(e.contact_energy, s->contact->spring_energy());
  EXPECT_EQ(e.contact_loss, 0.0);
  EXPECT_EQ(contact.stored_energy(*s), s->contact->spring_energy());
}

// With spin the tangential spring also turns the spins (inertia m l0^2 / 6, lever d_c / 2):
// w_t^2 = k_t (2/m + d_c^2 / (2 I)) = 2.5 k_n / m against the normal 2 k_n / m; the rolling
// spring adds 2 k_r / I = 2 x 2.25 k_n (d_c / 4)^2 mu_r^2 / I = 1.6875 mu_r^2 k_n / m. Without
// a dashpot (restitution 1) the step is 0.9 x 2 / w of the stiffest mode.
TEST(ContactForces, SpinAndRollingSpringsBoundTheStep) {
  Scene sc = layer();
  sc.contact.mode = ContactMode::kOn;
  sc.contact.restitution = 1.0;
  const double plain = state_of(sc)->contact->stable_dt(state_of(sc)->ps);
  sc.contact.spin = true;
  const double spin = state_of(sc)->contact->stable_dt(state_of(sc)->ps);
  EXPECT_NEAR(spin / plain, std::sqrt(2.0 / 2.5), 1e-12);
  sc.contact.rolling_friction = 1.0;
  const double rolling = state_of(sc)->contact->stable_dt(state_of(sc)->ps);
  EXPECT_NEAR(rolling / plain, std::sqrt(2.0 / (2.5 + 1.6875)), 1e-12);
}

// ---- Monitors -----------------------------------------------------------------------------

TEST(Monitors, AccelerationIsTheVelocityChangeOverTheStep) {
  Scene sc = layer();
  MonitorSpec m;
  m.name = "top";
  m.position = {0.1, 2.9};
  sc.monitors.push_back(m);
  auto s = state_of(sc);
  Monitors monitors(*s);
  ASSERT_EQ(monitors.points().size(), 1u);
  const std::size_t i = monitors.points()[0].particle;
  EXPECT_TRUE(s->ps.is_soil(i));
  EXPECT_EQ(monitors.points()[0].snap_distance, (s->ps.x0[i] - Vec2(0.1, 2.9)).norm());
  s->ps.v[i] = Vec2(1.0, 2.0);
  monitors.begin_stage(*s, false);
  EXPECT_EQ(monitors.acceleration(0), Vec2(Vec2::Zero()));
  s->ps.v[i] = Vec2(1.5, 1.0);
  StepContext c = context(*s);
  monitors.post_update(*s, c);
  EXPECT_EQ(monitors.acceleration(0), Vec2(Vec2(0.5, -1.0) / c.dt));
}

// ---- Flow relaxation and fracture ---------------------------------------------------------

// Neither runs in an elastic scene (it does not register them); in a plastic scene where
// nothing flows or fails in tension they change nothing.
TEST(FlowRelaxationAndFracture, DoNothingWithoutFlowOrTension) {
  {
    Scene sc = layer();
    sc.materials[0].cutting = true;         // ignored by an elastic material
    sc.materials[0].flow_relaxation = 0.5;  // likewise
    auto s = state_of(sc);
    EXPECT_FALSE(s->materials->cutting());
    EXPECT_FALSE(s->materials->relaxing());
    const Components r = register_components(*s);
    for (const auto& k : r.all) {
      EXPECT_STRNE(k->name(), "flow_relaxation");
      EXPECT_STRNE(k->name(), "fracture");
    }
  }
  Scene sc = layer(0.0, "drucker_prager");
  sc.materials[0].cutting = true;
  sc.materials[0].flow_relaxation = 0.5;
  auto s = state_of(sc);
  ASSERT_TRUE(s->materials->cutting());
  ASSERT_TRUE(s->materials->relaxing());
  const std::size_t bonds = s->op->bond_count();
  const double energy = s->op->strain_energy(s->ps, s->materials->state_ptr());
  FlowRelaxation relax(*s);
  Fracture fracture;
  StepContext c = context(*s);
  relax.post_force(*s, c);
  fracture.end_of_step(*s, c);
  EXPECT_EQ(s->op->bond_count(), bonds);
  EXPECT_EQ(s->bonds_cut, 0u);
  EXPECT_EQ(fracture.loss(), 0.0);
  EXPECT_EQ(s->op->strain_energy(s->ps, s->materials->state_ptr()), energy);
}

// A particle whose return went to the apex cuts its stretched bonds; the change of the
// model's strain energy at the cut (before minus after) is the fracture loss, reported as
// its balance term until the next stage. The loss is summed over the particles whose
// energy changed, so it equals the difference of the two totals to their round-off. (The particle keeps its stress through a shift of
// its plastic strain, so in this made-up state, stretched without plastic strain, the
// change need not be a loss.)
TEST(Fracture, BooksTheStrainEnergyOfTheBondsItCuts) {
  Scene sc = layer(0.0, "drucker_prager");
  sc.materials[0].cutting = true;
  auto s = state_of(sc);
  for (std::size_t i = 0; i < s->ps.size(); ++i) {
    if (s->ps.is_soil(i)) s->ps.x[i] = Vec2(1.01 * s->ps.x0[i].x(), s->ps.x0[i].y());
  }
  std::size_t middle = 0;
  for (std::size_t i = 0; i < s->ps.size(); ++i)
    if (s->ps.is_soil(i) &&
        (s->ps.x0[i] - Vec2(0.0, 1.5)).norm() < (s->ps.x0[middle] - Vec2(0.0, 1.5)).norm())
      middle = i;
  s->materials->state().tensile[middle] = 1;
  const double before = s->op->strain_energy(s->ps, s->materials->state_ptr());
  Fracture fracture;
  StepContext c = context(*s);
  fracture.end_of_step(*s, c);
  EXPECT_GT(s->bonds_cut, 0u);
  const double after = s->op->strain_energy(s->ps, s->materials->state_ptr());
  EXPECT_NEAR(fracture.loss(), before - after, 1e-13 * std::abs(before));
  EXPECT_NE(fracture.loss(), 0.0);
  EnergyState e;
  fracture.add_energy(*s, e);
  EXPECT_EQ(e.fracture_loss, fracture.loss());
  fracture.begin_stage(*s, true);
  EXPECT_EQ(fracture.loss(), 0.0);
}

// Shear failure: a soil particle in flow whose equivalent plastic strain has passed its
// material's failure_strain is marked failed for good (after the return maps), cuts its
// stretched bonds (not its compressed ones), and no new pair is bonded to it; one in flow
// below the strain, one past it but not in flow, and a wall particle keep their bonds.
TEST(Fracture, ParticlesInFlowPastTheFailureStrainCutTheirStretchedBonds) {
  Scene sc = layer(0.0, "drucker_prager");
  sc.materials[0].cutting = true;
  sc.materials[0].failure_strain = 0.2;
  auto s = state_of(sc);
  for (std::size_t i = 0; i < s->ps.size(); ++i)
    if (s->ps.is_soil(i)) s->ps.x[i] = Vec2(1.01 * s->ps.x0[i].x(), s->ps.x0[i].y());  // stretched in x
  const auto nearest = [&](Vec2 p) {
    std::size_t best = 0;
    for (std::size_t i = 0; i < s->ps.size(); ++i)
      if (s->ps.is_soil(i) && (s->ps.x0[i] - p).norm() < (s->ps.x0[best] - p).norm()) best = i;
    return best;
  };
  const std::size_t flowing = nearest({0.0, 1.5}), below = nearest({-2.0, 1.5}), resting = nearest({2.0, 1.5});
  PlasticState& st = s->materials->state();
  st.yielding[flowing] = 1;
  st.equivalent[flowing] = 0.25;
  st.yielding[below] = 1;
  st.equivalent[below] = 0.15;
  st.equivalent[resting] = 0.5;  // past the strain, but not in flow
  std::size_t wall = 0;
  while (s->ps.is_soil(wall)) ++wall;
  st.yielding[wall] = 1;  // a wall particle of the material: never fails (it has no strain of its own)
  st.equivalent[wall] = 0.5;
  s->materials->mark_shear_failures(s->ps);
  EXPECT_EQ(st.failed[wall], 0);
  Fracture fracture;
  StepContext c = context(*s);
  fracture.end_of_step(*s, c);
  EXPECT_GT(s->bonds_cut, 0u);
  EXPECT_EQ(s->op->cut_count()[flowing], static_cast<std::int32_t>(s->bonds_cut));
  EXPECT_EQ(s->op->cut_count()[below], 0);
  EXPECT_EQ(s->op->cut_count()[resting], 0);
  EXPECT_EQ(st.failed[flowing], 1);
  EXPECT_EQ(st.failed[below], 0);
  EXPECT_EQ(st.failed[resting], 0);
  // Only stretched pairs went: the flowing particle's vertical neighbours (u.e = 0 in a
  // pure x stretch) keep their bonds.
  std::size_t live = 0;
  const auto& op = *s->op;
  for (auto q = op.offset()[flowing]; q < op.offset()[flowing + 1]; ++q) live += op.bond_alive(static_cast<std::size_t>(q));
  EXPECT_GT(live, 0u);
  // The rows above slide by 1.5 l0: both particles in flow face new neighbours, and only
  // the one that has not failed is bonded to them.
  const double y_row = s->ps.x0[flowing].y();
  for (std::size_t i = 0; i < s->ps.size(); ++i)
    s->ps.x[i] = s->ps.x0[i] + Vec2(s->ps.x0[i].y() > y_row + 0.1 ? 0.75 : 0.0, 0.0);
  const auto row_size = [&](std::size_t i) { return op.offset()[i + 1] - op.offset()[i]; };
  const auto flowing_row = row_size(flowing), below_row = row_size(below);
  EXPECT_GT(s->op->bond_new_pairs(s->ps, s->materials->plastic_hook()), 0u);
  EXPECT_EQ(row_size(flowing), flowing_row);
  EXPECT_GT(row_size(below), below_row);
}

// ---- Energy book --------------------------------------------------------------------------

// At a stage start the balance's initial energy is kinetic + strain + what the components
// store; the step's wall work goes to the ledger every step, the record centres the
// ledger's sums on t_n and takes each component's terms.
TEST(EnergyBook, StartsFromKineticStrainAndStoredEnergyAndCentresTheLedger) {
  Scene sc = layer();
  sc.contact.mode = ContactMode::kOn;
  auto s = state_of(sc);
  for (std::size_t i = 0; i < s->ps.size(); ++i) s->ps.v[i] = Vec2(0.1, 0.0);
  ContactForces contact;
  Fracture fracture;  // a component with a balance term of its own
  EnergyBook book(*s, {&contact, &fracture});
  contact.begin_stage(*s, false);
  book.begin_stage(*s, false);
  double ke = 0.0;
  for (std::size_t i = 0; i < s->ps.size(); ++i)
    if (s->ps.is_soil(i)) ke += 0.5 * s->ps.mass[i] * 0.01;
  EXPECT_NEAR(book.state().kinetic, ke, 1e-12 * ke);
  EXPECT_EQ(book.state().initial,
            book.state().kinetic + s->op->strain_energy(s->ps) + s->contact->spring_energy());

  StepContext quiet = context(*s);
  quiet.wall_work = 2.0;
  book.post_update(*s, quiet);
  EXPECT_EQ(s->ledger.work_walls, 2.0);
  EXPECT_EQ(book.state().work_walls, 0.0);  // not a recording step

  StepContext c = context(*s, false, true);
  book.step_start(*s, c);
  s->ledger.open_step(0.5, 0.0);
  c.wall_work = 1.0;
  c.kinetic = 7.0;
  book.post_update(*s, c);
  EXPECT_EQ(book.state().work_walls, 0.5 * (2.0 + 3.0));
  EXPECT_EQ(book.state().damping_loss, 0.5 * (0.0 + 0.5));
  EXPECT_EQ(book.state().kinetic, 7.0);
  EXPECT_EQ(book.state().fracture_loss, 0.0);
  EXPECT_EQ(book.state().contact_energy, s->contact->spring_energy());
}

// ---- Integrator ---------------------------------------------------------------------------

// ---- PoreWater ------------------------------------------------------------------------------

/// u = gamma_w max(0, 5 - y) over the layer's domain, as water::resolve_water fills it for a
/// phreatic line at y = 5 m (that library links gmsh; the solver's tests do not).
/// Still water at y = 5 over the layer: the phreatic line and its hydrostatic grid.
void put_under_still_water(Scene& sc) {
  PoreGrid g;
  g.x0 = -20.0;
  g.y0 = -10.0;
  g.spacing = 0.25;
  g.nx = 161;
  g.ny = 81;
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) g.u.push_back(9810.0 * std::max(0.0, 5.0 - (g.y0 + j * g.spacing)));
  sc.water.model = PorePressureModel::kPhreatic;
  sc.water.phreatic_line = {{-20.0, 5.0}, {20.0, 5.0}};
  sc.water.pore = std::move(g);
}

// Under still water (level above the layer) each soil particle is buoyed by gamma_w V and
// weighs rho_sat V; the walls get nothing; the force's work is booked with gravity's.
TEST(PoreWater, StillWaterBuoysTheSoilAndSaturatesItsMass) {
  Scene sc = layer();
  sc.materials[0].saturated_density = 2000.0;
  put_under_still_water(sc);
  auto s = state_of(sc);
  const Components r = register_components(*s);
  EXPECT_EQ(names(r.joining(kPostForce)), (std::vector<std::string>{"pore_water"}));
  EXPECT_EQ(names(r.joining(kStepStart)), (std::vector<std::string>{"pore_water", "energy"}));
  for (const auto& k : r.all) k->begin_stage(*s, false);
  StepContext c = context(*s, false, true);
  for (Component* k : r.joining(kStepStart)) k->step_start(*s, c);
  for (Component* k : r.joining(kPostForce)) k->post_force(*s, c);
  const ParticleSet& ps = s->ps;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.is_soil(i)) {
      EXPECT_NEAR(ps.mass[i], 2000.0 * ps.volume[i], 1e-9 * ps.mass[i]);
      EXPECT_NEAR(s->forces.force[i].y(), 9810.0 * ps.volume[i], 1e-9 * 9810.0 * ps.volume[i]);
      EXPECT_NEAR(s->forces.force[i].x(), 0.0, 1e-9);
    } else {
      EXPECT_EQ(s->forces.force[i].y(), 0.0);
    }
  }
  // Lifting every soil particle by dy does work gamma_w V dy each.
  double volume = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (!ps.is_soil(i)) continue;
    s->ps.x[i].y() += 0.1;
    volume += ps.volume[i];
  }
  for (Component* k : r.joining(kStepStart)) k->step_start(*s, c);
  EnergyState e;
  for (const auto& k : r.all)
    if (std::string(k->name()) == "pore_water") k->add_energy(*s, e);
  EXPECT_NEAR(e.work_gravity, 9810.0 * volume * 0.1, 1e-6 * 9810.0 * volume * 0.1);
}

// A liquefiable sand under water: the component joins the end of the step, counts the
// reversals of the particles' (kernel-mean) shear stress ratio in half cycles, and gives them
// excess pore pressure r_u sigma'_v0 once the damage reaches 1 (r_u = 1), and a fall of the
// mean effective stress r_u p'_0, never in geostatic steps.
TEST(Liquefaction, CountsHalfCyclesIntoExcessPorePressure) {
  Scene sc = layer(0.0, "drucker_prager");
  sc.materials[0].cohesion = 0.0;
  sc.materials[0].cutting = false;
  sc.materials[0].liquefiable = true;
  sc.materials[0].n1_60 = 8.0;
  put_under_still_water(sc);
  auto s = state_of(sc);
  const Components r = register_components(*s);
  ASSERT_NE(r.liquefaction, nullptr);
  EXPECT_EQ(names(r.joining(kEndOfStep)), (std::vector<std::string>{"liquefaction"}));
  PlasticState& st = s->materials->state();
  ASSERT_EQ(st.shear.size(), 3 * s->ps.size());
  for (std::size_t i = 0; i < s->ps.size(); ++i) {
    st.shear[3 * i + 1] = -50e3;  // sigma'_v0 = 50 kPa
    st.shear[3 * i + 2] = -35e3;  // p'_0 = 35 kPa (K_0 = 0.55)
  }
  for (const auto& k : r.all) k->end_geostatic(*s);
  StepContext geo = context(*s, true);
  StepContext dyn = context(*s, false);
  // A shear stress ratio of 0.5 alternating every step: far above CRR_15, so a few half
  // cycles liquefy; a geostatic step counts nothing.
  for (std::size_t i = 0; i < s->ps.size(); ++i) st.shear[3 * i] = 25e3;
  for (Component* k : r.joining(kEndOfStep)) k->end_of_step(*s, geo);
  for (Component* k : r.joining(kEndOfStep)) k->end_of_step(*s, geo);
  for (std::size_t i = 0; i < s->ps.size(); ++i) EXPECT_EQ(st.excess[i], 0.0);
  for (int step = 0; step < 40; ++step) {
    for (std::size_t i = 0; i < s->ps.size(); ++i) st.shear[3 * i] = (step % 2 == 0 ? 1.0 : -1.0) * 25e3;
    for (Component* k : r.joining(kEndOfStep)) k->end_of_step(*s, dyn);
  }
  const std::vector<double> du = r.liquefaction->excess_pore_pressure(s->ps.size());
  for (std::size_t i = 0; i < s->ps.size(); ++i) {
    if (s->ps.is_soil(i)) {
      EXPECT_DOUBLE_EQ(du[i], 50e3);
      EXPECT_DOUBLE_EQ(st.excess[i], 35e3);
      EXPECT_GT(st.residual[i], 0.0);
    } else {
      EXPECT_EQ(du[i], 0.0);
      EXPECT_EQ(st.excess[i], 0.0);
    }
  }
  // Dry, the same sand registers nothing.
  Scene dry = layer(0.0, "drucker_prager");
  dry.materials[0].liquefiable = true;
  dry.materials[0].n1_60 = 8.0;
  auto sd = state_of(dry);
  EXPECT_EQ(register_components(*sd).liquefaction, nullptr);
}

// A free particle under gravity: v+ = v- + dt g, x+ = x + dt v+, kinetic energy at t_n the
// product form 1/2 m v- . v+.
TEST(Integrator, FreeParticlesFallWithGravity) {
  Scene sc = layer();
  sc.physics.gravity = {0.0, -9.81};
  sc.walls.clear();
  auto s = state_of(sc);  // the forces stay zero: only gravity acts
  for (std::size_t i = 0; i < s->ps.size(); ++i) s->ps.v[i] = Vec2(0.5, 0.0);
  const std::vector<Vec2> x = s->ps.x;
  StepContext c = context(*s, false, true);
  const UpdateSums u = Integrator().update(*s, c);
  const Vec2 v_new = Vec2(0.5, 0.0) + c.dt * Vec2(0.0, -9.81);
  double ke = 0.0;
  for (std::size_t i = 0; i < s->ps.size(); ++i) {
    EXPECT_NEAR((s->ps.v[i] - v_new).norm(), 0.0, 1e-15);
    EXPECT_NEAR((s->ps.x[i] - x[i] - c.dt * v_new).norm(), 0.0, 1e-15);
    ke += 0.5 * s->ps.mass[i] * Vec2(0.5, 0.0).dot(v_new);
  }
  EXPECT_NEAR(u.kinetic, ke, 1e-12 * ke);
  EXPECT_EQ(u.first_bad, -1);
  EXPECT_EQ(u.damping_loss, 0.0);
}

}  // namespace
}  // namespace embank::solver
