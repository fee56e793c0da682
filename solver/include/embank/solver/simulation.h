#pragma once
// One MPS run: the particle lattice built from a Scene, the elastic operator, walls,
// damping and the time loop. The loop has fixed named phases, in this order each step:
//   forces      elastic (5)(6) and spin torque (9)-(12); stiffness-proportional damping
//               (Rayleigh's dashpot, or the Maxwell element's stretch advanced first)
//   walls       prescribed motions advance to n+1
//   update      gravity, mass-proportional (or geostatic local) damping, leapfrog form of
//               the position Verlet (13)-(16), energy bookkeeping, bounds/NaN check
//   output      histories and snapshots at their intervals (through the Observer)
// phase_times() says where the time went (bonds, plasticity, contact, update, ...).
// A scene pays only for what it uses: no damping terms when h = 0, no periodic image
// test when the domain is not periodic.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "embank/core/scene.h"
#include "embank/geometry/particle_lattice.h"
#include "embank/solver/contact.h"
#include "embank/solver/material.h"
#include "embank/solver/mps_elastic.h"
#include "embank/solver/motion.h"
#include "embank/solver/particles.h"

namespace embank::solver {

struct MonitorPoint {
  std::string name;
  std::size_t particle = 0;    ///< nearest soil particle
  double snap_distance = 0.0;  ///< distance from the requested point [m]
};

/// The viscous damping of the dynamic and settle stages (docs/formulation.md, "Damping"):
/// alpha M on the velocity relative to the reference wall, and beta K on the bond rates,
/// either as Rayleigh's dashpot (maxwell_rate = 0) or as a Maxwell element: the dashpot
/// beta K in series with the spring beta maxwell_rate K, whose stretch z relaxes as
/// dz/dt = v - maxwell_rate z and whose force is beta maxwell_rate K z.
struct ViscousDamping {
  double alpha = 0.0;         ///< [1/s]
  double beta = 0.0;          ///< [s]
  double maxwell_rate = 0.0;  ///< omega_c [rad/s]; 0: Rayleigh's dashpot
  /// h at f1 and f2 exactly: Rayleigh's closed form, or for a cutoff the two linear
  /// equations in alpha, beta of ratio() solved by fixed point (the stiffening term is small).
  static ViscousDamping from_spec(const DampingSpec& d);
  /// The damping ratio of a mode of circular frequency w [rad/s]: alpha / (2 w) plus half
  /// the loss factor of the stiffness part, beta w / (1 + (1 + kappa) r^2) with
  /// r = w / omega_c and kappa = beta omega_c (beta w / 2 for the dashpot).
  double ratio(double w) const;
  /// kappa = beta omega_c: the spring's stiffness over K, what it adds above omega_c.
  double kappa() const { return beta * maxwell_rate; }
};

/// The chosen time step and the limits behind it.
struct TimeStepChoice {
  double dt = 0.0;             ///< [s]
  double dt_courant = 0.0;     ///< C l0 / c_P of the stiffest material [s]
  /// [s] dashpot: 0.9 (2/omega_max)(sqrt(1+xi^2) - xi), xi = beta omega_max/2; Maxwell
  /// element: 0.9 (2/omega_max) / sqrt(1 + kappa)
  double dt_stability = 0.0;
  double dt_contact = 0.0;     ///< stable step of the contact springs (0 without contact) [s]
  double omega_max = 0.0;      ///< highest natural frequency of the lattice operator [rad/s]
  double courant_critical = 0.0;  ///< c_P dt / l0 at 2/omega_max: the operator's stable C
  std::string limit;           ///< "fixed", "courant", "stability" or "contact"
};

/// Energy bookkeeping since the start of the current stage [J/m]. The balance
/// kinetic + strain - (kinetic + strain at stage start) + losses = work of gravity + walls
/// holds up to time-integration error.
struct EnergyState {
  double time = 0.0;           ///< [s] the instant these values refer to
  double kinetic = 0.0;        ///< translation and spin of soil particles
  double strain = 0.0;         ///< elastic energy of all bonds
  double work_gravity = 0.0;
  double work_walls = 0.0;     ///< work done by the prescribed wall motions
  double damping_loss = 0.0;   ///< Rayleigh damping (mass + stiffness parts)
  double local_damping_loss = 0.0;  ///< geostatic local damping
  double plastic_loss = 0.0;   ///< plastic dissipation sum V sigma : d eps^p
  double fracture_loss = 0.0;  ///< strain energy of bonds when they were cut
  double contact_loss = 0.0;   ///< contact dashpots and friction
  double contact_energy = 0.0; ///< energy held in contact springs
  double initial = 0.0;        ///< kinetic + strain + contact at stage start
  /// |work - (kinetic + strain + contact - initial + losses)| / max(|work|, |initial|,
  /// |kinetic|, |strain|)
  double balance_error() const;
};

struct GeostaticResult {
  std::int64_t steps = 0;
  bool converged = false;
  double force_ratio = 0.0;    ///< max |unbalanced force| / mean |m g| at the end
  double kinetic_ratio = 0.0;  ///< kinetic energy / |work of gravity| at the end
};

/// What a stage did (Simulation::run_stage).
struct StageResult {
  std::string name;
  StageType type = StageType::kDynamic;
  std::int64_t steps = 0;
  double t_start = 0.0, t_end = 0.0;  ///< [s] stage clock (geostatic: both 0)
  bool converged = true;   ///< geostatic: tolerances met; settle: motion died out
  double force_ratio = 0.0, kinetic_ratio = 0.0;  ///< geostatic, at the end
  double max_speed = 0.0;  ///< settle: fastest soil particle relative to the base at the end [m/s]
};

/// Wall time spent in each phase of the time loop since the simulation was built [s]
/// (steady clock, master thread; a phase ends at the barrier of its last parallel loop).
struct PhaseTimes {
  double bonds = 0.0;       ///< the bond operator's two passes: forces, torques, damping
  double plasticity = 0.0;  ///< the material models' return map and the plastic stress
  double neighbours = 0.0;  ///< rebuilds of the contact pair list (the bond list is fixed)
  double contact = 0.0;     ///< contact forces between unbonded particles
  double update = 0.0;      ///< walls, sides, integration, bounds check
  double fracture = 0.0;    ///< bond cutting
  double energy = 0.0;      ///< energy bookkeeping on the steps that record it
  double output = 0.0;      ///< the observer: histories, snapshots, progress
};

class Simulation;

/// Hooks of the time loop; the default implementations do nothing.
class Observer {
 public:
  virtual ~Observer() = default;
  /// At every history interval (and at the stage start and end).
  virtual void on_history(const Simulation&) {}
  /// At every snapshot interval (and at the stage start and end).
  virtual void on_snapshot(const Simulation&) {}
  /// Every few hundred steps, for progress displays.
  virtual void on_progress(const Simulation&, double t_end) { (void)t_end; }
};

/// Per-particle fields for output, in particle id order.
struct SnapshotFields {
  std::vector<double> position, displacement, velocity;  ///< 2 per particle
  std::vector<double> strain;  ///< 3 per particle
  std::vector<double> stress;  ///< 4 per particle
  std::vector<double> rotation;
  std::vector<double> plastic_strain;  ///< accumulated equivalent plastic strain (with plasticity)
  std::vector<double> cut_bonds;       ///< bonds cut at each particle (with plasticity)
  std::vector<double> contacts;        ///< contacts in touch at each particle (with contact)
};

class Simulation {
 public:
  /// Builds everything from a validated scene. Throws InputError for a scene that is
  /// valid key by key but cannot be built (no particles in a body, period < 2 re...).
  explicit Simulation(const Scene& scene);
  /// The same with the particles given (e.g. built from an embankment section).
  Simulation(const Scene& scene, const geometry::ParticleLattice& lattice);

  /// One stage (scene.h StageSpec). geostatic: gravity with local damping until the
  /// stage's tolerances are met (or max_steps), then velocities are zeroed and
  /// displacements re-referenced to the current positions. dynamic: the walls' motions for
  /// the stage's duration (the clock starts at 0 at the first dynamic stage, later ones
  /// continue it). settle: the walls hold still and the clock runs on until the fastest
  /// soil particle is slower than velocity_tolerance relative to the damping reference
  /// wall, or for duration. The observer gets histories (dynamic, settle) and a snapshot
  /// at the start (first dynamic stage only) and at the end of every stage. Throws
  /// RunError on instability.
  StageResult run_stage(const StageSpec& stage, Observer* obs);
  /// Every stage of scene.run_stages(), in order.
  std::vector<StageResult> run_stages(Observer* obs);

  /// The [geostatic] table's stage (run_stage with its tolerances); nothing when not enabled.
  GeostaticResult run_geostatic(Observer* obs);
  /// A dynamic stage of scene.time.duration.
  void run_dynamic(Observer* obs);

  /// One step of the given stage (exposed for tests and verification drivers).
  void step(bool geostatic, bool record_energy);
  /// Walls stop where they are (velocity and acceleration zero) until the next
  /// begin_stage without continue_clock; settle stages use it.
  void hold_walls(bool hold) { hold_walls_ = hold; }

  // State.
  const Scene& scene() const { return scene_; }
  const ParticleSet& particles() const { return ps_; }
  ParticleSet& particles() { return ps_; }
  const MpsElasticOperator& elastic() const { return *op_; }
  const std::vector<MonitorPoint>& monitors() const { return monitors_; }
  const TimeStepChoice& time_step() const { return dt_; }
  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  std::int64_t total_steps() const { return total_steps_; }
  const std::string& stage() const { return stage_; }
  /// Energies at the start of the last step that recorded them (step(_, true)).
  const EnergyState& energy() const { return energy_; }
  /// Time of the last history row: the start of the last step, t_n = time() - dt.
  double history_time() const { return steps_ > 0 ? time_ - dt_.dt : time_; }
  std::size_t soil_count() const { return soil_count_; }
  const ViscousDamping& damping() const { return damping_; }
  /// True when some material is plastic (the operator runs its plastic branch).
  bool plastic() const { return plastic_enabled_; }
  /// True when bonds can be cut (some plastic material with cutting on).
  bool cutting() const { return cutting_enabled_; }
  const PlasticState& plastic_state() const { return plastic_; }
  std::size_t bonds_cut() const { return bonds_cut_; }
  /// The energy booked at bond cuts in tension so far in this stage [J/m] (the model's
  /// energy before minus after each cut).
  double fracture_loss() const { return loss_fracture_; }
  /// Where the time of the steps and stages so far went.
  const PhaseTimes& phase_times() const { return times_; }
  /// The contact model, or nullptr when the scene runs none.
  const ContactModel* contact() const { return contact_.get(); }
  /// Soil particles on roller or dashpot sides (scene.h SideBoundary), and the pairs of
  /// tied particles of free_field sides (left, right); both empty for other sides.
  std::size_t side_particle_count() const { return side_.size(); }
  const std::vector<std::pair<std::size_t, std::size_t>>& tied_pairs() const { return tied_; }

  /// Monitor k at history_time(): displacement relative to the damping reference wall (the
  /// base; x - x_ref minus the base's displacement since the stage that set x_ref), centred
  /// velocity and the acceleration (v(n+1/2) - v(n-1/2)) / dt (both absolute).
  Vec2 monitor_displacement(std::size_t k) const;
  Vec2 monitor_velocity(std::size_t k) const;
  Vec2 monitor_acceleration(std::size_t k) const;
  /// Acceleration of the damping reference wall in the last step (zero if none).
  Vec2 base_acceleration() const;
  /// The input (outcrop) acceleration of the first compliant wall in the last step; the
  /// same as base_acceleration() for a rigid base.
  Vec2 input_acceleration() const;
  /// Displacement of the damping reference wall at history_time() since the last geostatic
  /// stage (or the start), and its velocity in the last step (zero if none).
  Vec2 base_displacement() const;
  Vec2 base_velocity() const;

  void snapshot_fields(SnapshotFields& out) const;

  /// Replaces wall k's motion by a displacement path given in code (d(0) = 0).
  void set_wall_path(std::size_t k, std::function<Vec2(double)> path);

  /// Resets time, step count and energy bookkeeping for a new stage named `name`; the
  /// walls go back to their motions' start. With `continue_clock` (settle, later dynamic
  /// stages) time and the walls' state carry on.
  void begin_stage(const std::string& name, bool continue_clock = false);

 private:
  void build_particles(const geometry::ParticleLattice& lattice);
  void build_monitors();
  void choose_time_step();
  void check_state(std::int64_t first_bad) const;
  double gravity_work() const;
  void build_materials();
  void build_sides();
  /// Before the update: replaces the x (dashpot: and y) force of side particles so that
  /// the update gives the side's motion (docs/boundaries.md).
  void apply_sides(bool geostatic, const Vec2& ref_v_old, const Vec2& ref_acc);
  /// After the update: work of the side reactions in the step [J/m].
  double side_work(double dt) const;
  const PlasticState* plastic_ptr() const;
  double plastic_dissipation() const;

  Scene scene_;
  ParticleSet ps_;
  std::unique_ptr<MpsElasticOperator> op_;
  std::vector<std::unique_ptr<MaterialModel>> models_;  ///< per material
  PlasticityHook hook_;
  PlasticState plastic_;
  bool plastic_enabled_ = false, cutting_enabled_ = false;
  /// Per material: the share of a flowing pair's deformation its bond forgets per step;
  /// relaxing_ when some share is positive.
  std::vector<double> relax_fraction_;
  bool relaxing_ = false;
  std::vector<Vec2> x_bonded_;  ///< positions when new pairs were last bonded
  std::size_t bonds_cut_ = 0;
  double loss_fracture_ = 0.0, plastic_at_stage_ = 0.0, contact_at_stage_ = 0.0;
  std::unique_ptr<ContactModel> contact_;
  std::vector<ElasticConstants> elastic_;
  std::vector<WallDriver> walls_;
  /// A compliant wall (scene.h CompliantSpec): its input motion and dashpot.
  struct Compliant {
    std::size_t wall = 0;
    double c = 0.0;     ///< dashpot rho_r V_r width [N s/m per m]
    double mass = 0.0;  ///< [kg/m]
    WallDriver input;   ///< the outcrop motion
    double f_static = 0.0;  ///< x force of the soil on the wall at the end of the last geostatic stage
  };
  std::vector<Compliant> compliant_;  ///< empty unless a wall is compliant
  /// A soil particle of a roller or dashpot side.
  struct SideParticle {
    std::size_t i = 0;
    bool dashpot = false;
    double cn = 0.0, ct = 0.0;  ///< dashpot rho Vp A, rho Vs A [N s/m per m]
    double f_static = 0.0;      ///< x reaction at the end of the last geostatic stage [N/m]
    Vec2 reaction = Vec2::Zero();  ///< force added by the side in the last step [N/m]
    Vec2 v_old = Vec2::Zero();     ///< velocity at n - 1/2 of the last step
  };
  std::vector<SideParticle> side_;  ///< empty unless a side is roller or dashpot
  std::vector<std::pair<std::size_t, std::size_t>> tied_;  ///< free_field (left, right)
  std::vector<std::size_t> wall_particles_;
  std::vector<MonitorPoint> monitors_;
  std::vector<Vec2> monitor_v_prev_, monitor_acc_;
  TimeStepChoice dt_;
  ForceField forces_;
  PeriodicX periodic_;
  Vec2 gravity_ = Vec2::Zero();
  ViscousDamping damping_;
  /// The Maxwell element's stretch (translation, spin) per particle; empty for the dashpot.
  std::vector<Vec2> maxwell_z_;
  std::vector<double> maxwell_spin_;
  int reference_wall_ = -1;
  Vec2 base_acc_ = Vec2::Zero();
  std::size_t soil_count_ = 0;
  double time_ = 0.0;
  std::int64_t steps_ = 0, total_steps_ = 0;
  std::string stage_ = "initial";
  // Energy accumulators for the current stage.
  double work_walls_ = 0.0, loss_rayleigh_ = 0.0, loss_local_ = 0.0, initial_energy_ = 0.0;
  EnergyState energy_;  ///< at the last recording step
  std::vector<Vec2> x_stage_;  ///< soil positions at stage start (work of gravity)
  /// Per-step work arrays, kept to avoid allocating every step.
  struct Scratch {
    std::vector<Vec2> wall_v_old;
    std::vector<double> ray, loc, ke, unb;  ///< block partial sums
    std::vector<std::int64_t> bad;
  } scratch_;
  // Geostatic convergence measures of the last step.
  double max_unbalanced_ = 0.0;
  double local_alpha_ = 0.8;   ///< Cundall's alpha of the running geostatic stage
  bool hold_walls_ = false;
  bool clock_started_ = false; ///< a dynamic stage has run (later ones continue its clock)
  Vec2 base_d_ref_ = Vec2::Zero();  ///< reference wall displacement when x_ref was set
  PhaseTimes times_;
};

}  // namespace embank::solver
