#pragma once
// The scene: everything one run needs, resolved (every default filled in), in SI units
// (m, s, kg, Pa) with angles in degrees. A scene is read from TOML (format_version = 1)
// and validated against the schema declared in scene.cpp; this header is the
// typed result. Solver, geometry and apps read a Scene; only core parses TOML.

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace embank {

using Vec2d = std::array<double, 2>;

/// How the Drucker-Prager cone is matched to Mohr-Coulomb (validation.md item 6).
enum class YieldFit { kPlaneStrain, kOuter, kInner };

struct MaterialSpec {
  std::string name;
  std::string model = "linear_elastic";  ///< registered material model name
  double youngs_modulus = 0.0;           ///< E [Pa], > 0
  double poisson_ratio = 0.0;            ///< nu, in (-1, 0.5)
  double density = 0.0;                  ///< rho [kg/m3], > 0
  // drucker_prager only:
  double cohesion = 0.0;                 ///< c [Pa], >= 0
  double friction_angle = 0.0;           ///< phi [deg], in [0, 90)
  double dilatancy_angle = 0.0;          ///< psi [deg], in [0, phi]
  YieldFit fit = YieldFit::kPlaneStrain;
  bool cutting = true;                   ///< bonds are cut on tensile failure (apex return) and separation in flow
  double network_share = 0.01;           ///< s: bond network stiffness kept in non-affine modes
  double flow_relaxation = 0.0;          ///< share of a flowing pair's deformation its bond forgets per step
  double failure_strain = 0.0;           ///< equivalent plastic strain of shear failure (0: none)
  // water ([water], docs/water.md):
  double saturated_density = 0.0;        ///< rho_sat [kg/m3] below the phreatic surface; 0: density
  double permeability = 1e-6;            ///< k_x [m/s], horizontal hydraulic conductivity
  double permeability_ratio = 1.0;       ///< k_y / k_x
  // liquefaction screening (embank liquefaction, docs/liquefaction.md):
  bool liquefiable = false;              ///< a saturated sand checked for triggering
  double n1_60 = 0.0;                    ///< (N1)60, SPT blow count corrected to 60 % energy and 1 atm
  double fines_content = 0.0;            ///< FC [%]
  /// rho_sat, or rho where saturated_density is 0.
  double wet_density() const { return saturated_density > 0.0 ? saturated_density : density; }
};

/// DEM contact between particles that are not bonded (never were, or cut). Active only
/// when some material can cut bonds; a scene without cutting runs no contact search.
enum class ContactMode { kAuto, kOn, kOff };

struct ContactSpec {
  ContactMode mode = ContactMode::kAuto;  ///< auto: on when some material can cut bonds
  double stiffness_factor = 1.0;  ///< k_n = factor * E_pair [N/m per m]
  double tangential_ratio = 0.5;  ///< k_t / k_n
  double restitution = 0.5;       ///< normal coefficient of restitution e in (0, 1]
  double friction_angle = 30.0;   ///< Coulomb friction angle of contacts [deg]
  double distance_ratio = 1.0;    ///< contact distance / l0
  bool spin = false;              ///< contacts turn the spins: torque, slip at the contact point
  double rolling_friction = 0.0;  ///< mu_r: rolling moment capped at mu_r R_r F_n (with spin)
};

enum class LatticeType { kHexagonal, kSquare };

/// Which n0 normalises the operators of a particle: the interior value of the lattice
/// for all (the paper), or each particle's own initial number density (compensates the
/// truncated neighbourhood at free surfaces; see docs/formulation.md).
enum class NumberDensity { kInterior, kParticle };

struct LatticeSpec {
  double l0 = 0.0;                        ///< nearest-neighbour spacing [m], > 0
  double re_ratio = 2.9;                  ///< influence radius re / l0, in [1, 4]
  LatticeType type = LatticeType::kHexagonal;
  NumberDensity n0 = NumberDensity::kParticle;
  int max_particles = 5000000;            ///< refuse a domain that could hold more sites
};

/// Simulation box. Particles leaving it stop the run. With periodic_x the x extent is
/// also the period of the lateral periodic boundary.
struct DomainSpec {
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< [m]
  bool periodic_x = false;
};

/// A rectangle of soil filled with lattice sites, half-open [x_min, x_max) x [y_min, y_max).
struct BodySpec {
  std::string name;
  std::string material;  ///< name of a MaterialSpec
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< [m]
  /// No bonds to the particles of other bodies and walls: it touches them by contact only
  /// (a block resting on a base, a pre-existing crack). Turns contact on (mode auto).
  bool detached = false;
};

enum class MotionType { kFixed, kRicker, kSine, kSweep, kTable, kRecord, kSynthetic };
enum class MotionQuantity { kAcceleration, kVelocity, kDisplacement };

/// Prescribed rigid translation of a wall along `direction` (normalised on load).
///  fixed:  no motion.
///  ricker: A (1 - 2 pi^2 f^2 (t - t0)^2) exp(-pi^2 f^2 (t - t0)^2), f = frequency (peak).
///  sine:   A sin(2 pi f (t - t0)) for t0 <= t < t0 + duration (duration 0: forever).
///  sweep:  A sin(2 pi (f (t-t0) + (f_end - f) (t-t0)^2 / (2 duration))), t0 <= t < t0+duration.
///  table:  linear interpolation in (time, value) rows of `file`, zero outside.
///  record: an accelerogram `file` read by the seismic/ readers (`format`, `component`,
///          `unit`), processed by the `processing` pipeline (seismic/processing.h grammar),
///          scaled to `pga_g` (0: as recorded), delayed by t0; acceleration only. Refused
///          when the processed final velocity exceeds 1 % of its PGV unless allow_drift.
///  synthetic: the project's seeded Kanai-Tajimi record (seismic/synth.h) of `duration`,
///          `pga_g`, `seed`, `ground_frequency`, `ground_damping`; acceleration only.
/// record and synthetic are turned into acceleration rows in `table` by
/// seismic::resolve_motions, before the solver is built (the solver reads no files).
/// The value is the `quantity` (m/s2, m/s or m).
struct MotionSpec {
  MotionType type = MotionType::kFixed;
  MotionQuantity quantity = MotionQuantity::kAcceleration;
  Vec2d direction{1.0, 0.0};
  double amplitude = 0.0;  ///< A, in units of the quantity
  double frequency = 0.0;  ///< [Hz]
  double t0 = 0.0;         ///< [s] delay
  double f_end = 0.0;      ///< [Hz] sweep end frequency
  double duration = 0.0;   ///< [s]
  std::filesystem::path file;                      ///< table or record file (absolute after load)
  std::vector<std::pair<double, double>> table;    ///< (t [s], value) rows, t increasing
  // record:
  std::string format = "auto";      ///< reader: "auto" (sniffed) or a seismic/io.h format name
  std::string component;            ///< component / channel / column ("" : the file's own)
  std::string unit;                 ///< "" : the file's unit; else "g", "gal", "m/s2"
  std::string processing = "baseline:1 taper:0.05 bandpass:0.1:25";  ///< pipeline steps
  bool allow_drift = false;         ///< accept a final velocity above 1 % of the PGV
  // record and synthetic:
  double pga_g = 0.0;               ///< target PGA [g]; record: 0 = as recorded
  // synthetic:
  std::int64_t seed = 1;
  double ground_frequency = 2.5;    ///< Kanai-Tajimi f_g [Hz]
  double ground_damping = 0.6;      ///< Kanai-Tajimi zeta_g
};

/// A rectangle filled with wall particles (same lattice as the soil) that move rigidly.
/// A compliant base (Lysmer and Kuhlemeyer 1969 dashpot, input after Joyner and Chen 1975):
/// with halfspace_vs > 0 the wall no longer follows its motion; it moves rigidly in x
/// (fixed in y) under the soil's force and the force C (v_outcrop - v_wall), C = rho_r V_r
/// times the wall's width, where v_outcrop, the wall's motion, is the outcrop motion, twice
/// the incident wave: C v_outcrop = 2 rho_r V_r v_incident per unit width. Its mass is half
/// a lattice row of the wall material. Fixed during geostatic stages (the static horizontal
/// reaction at their end is then carried by the half-space: only changes of the soil's
/// force drive the base), held during settle.
struct CompliantSpec {
  double halfspace_vs = 0.0;       ///< V_r [m/s]; 0: a rigid wall that follows its motion
  double halfspace_density = 0.0;  ///< rho_r [kg/m3]; 0: the wall material's density
  bool enabled() const { return halfspace_vs > 0.0; }
};

struct WallSpec {
  std::string name;
  std::string material;  ///< elastic constants of the wall particles' bonds
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< [m]
  MotionSpec motion;
  CompliantSpec compliant;
};

struct MonitorSpec {
  std::string name;
  Vec2d position{0.0, 0.0};  ///< [m]; snaps to the nearest soil particle
};

// ---- [geometry]: embankment sections (docs/geometry.md) ------------------------------------

/// Where the particles come from: the [[bodies]] and [[walls]] rectangles, a parametric
/// embankment section, or a gmsh file (.geo or .msh) drawn by the user.
enum class GeometrySource { kRectangles, kSection, kFile };

/// Boundary condition of a lateral side of a section (docs/boundaries.md).
///  free:       no wall particles; the side is a free surface.
///  fixed:      a layer of wall particles (bonded, at least re thick) that does not move.
///  base:       the same layer, part of the base wall: it moves rigidly with the base.
///  periodic:   both sides periodic (domain.periodic_x, the period is the section's width).
///  roller:     no wall; the outermost soil particle of each lattice row is held
///              horizontally (moving with the damping reference wall, the base) and free
///              vertically, in every stage.
///  dashpot:    no wall; those particles are rollers in geostatic stages; afterwards they
///              carry the static horizontal reaction of the last geostatic stage plus
///              Lysmer-Kuhlemeyer dashpots rho Vp (normal) and rho Vs (tangential) per unit
///              area on their velocity relative to the base.
///  free_field: both sides; the outermost soil particles of each row on the left and the
///              right share one horizontal velocity (tied side columns).
/// The last three also apply to a rectangles scene whose GeometrySpec sets them in code.
enum class SideBoundary { kFree, kFixed, kBase, kPeriodic, kRoller, kDashpot, kFreeField };

enum class BermSide { kLeft, kRight, kBoth };

/// A horizontal bench interrupting a slope: the slope rises from the toe to `height`,
/// runs `width` towards the crest, then rises again at the same gradient.
struct BermSpec {
  BermSide side = BermSide::kBoth;
  double height = 0.0;  ///< above the toe level [m], in (0, section height)
  double width = 0.0;   ///< [m], > 0
};

/// One foundation layer, spanning the whole width of the section.
struct LayerSpec {
  std::string name;      ///< zone name
  std::string material;  ///< name of a MaterialSpec
  double thickness = 0.0;  ///< [m], > 0
};

/// A parametric embankment section in its own coordinates: x = 0 at the crest centre,
/// y = 0 at the toe level (the top of the foundation), crest at y = height; the
/// foundation layers lie below y = 0, first to last from the top down.
struct SectionSpec {
  double crest_width = 0.0;   ///< [m], > 0
  double height = 0.0;        ///< crest above the toe level [m], > 0
  double slope_left = 0.0;    ///< n of the gradient 1:n (horizontal per vertical); 0: vertical
  double slope_right = 0.0;   ///< n of the right slope
  double margin_left = 0.0;   ///< ground beyond the left toe [m] (needs a foundation layer)
  double margin_right = 0.0;  ///< ground beyond the right toe [m]
  std::string zone = "embankment";  ///< zone name of the embankment body (berms included)
  std::string material;       ///< material of the embankment body
  std::vector<BermSpec> berms;
  std::vector<LayerSpec> foundation;  ///< top to bottom; may be empty (base at toe level)
};

/// Material of a zone of an imported file (a physical surface of that name).
struct ZoneSpec {
  std::string name;
  std::string material;
};

/// The base of a section: a layer of wall particles below the `base` curves.
struct BaseSpec {
  std::string material;  ///< "" : each wall particle takes that of the zone across its segment
  MotionSpec motion;     ///< like [[walls]] motion; fixed by default
  CompliantSpec compliant;
};

struct SideSpec {
  SideBoundary type = SideBoundary::kFree;
  std::string material;  ///< wall particles' material; "" : the zone's across the segment
};

/// The [geometry] table. With source kSection or kFile the soil comes from the section's
/// zones and its walls from base/left/right (docs/geometry.md); [[bodies]] must then be
/// empty, [[walls]] may add rigid rectangles, [[monitors]] add points to the section's.
struct GeometrySpec {
  GeometrySource source = GeometrySource::kRectangles;
  SectionSpec section;            ///< source kSection
  std::filesystem::path file;     ///< source kFile: .geo or .msh (absolute after load)
  std::vector<ZoneSpec> zones;    ///< source kFile: one per physical surface of the file
  BaseSpec base;
  SideSpec left, right;
};

struct PhysicsSpec {
  Vec2d gravity{0.0, -9.81};  ///< [m/s2]
};

/// Rayleigh damping: ratio h at frequencies f1 and f2. The mass-proportional part acts on
/// the velocity relative to `reference_wall` (empty: the only moving wall, or absolute
/// velocity when no wall moves); the stiffness-proportional part on the pair strain rate.
struct DampingSpec {
  double ratio = 0.0;   ///< h, in [0, 1)
  double f1 = 1.0;      ///< [Hz], > 0
  double f2 = 10.0;     ///< [Hz], > f1
  /// [Hz]: 0 for Rayleigh's dashpot beta K; else a Maxwell element relaxing at this
  /// frequency (>= 3 f2) in place of the dashpot (docs/formulation.md, "Damping").
  double cutoff = 0.0;
  std::string reference_wall;
};

/// Gravity with strong local (non-viscous, Cundall) damping until both ratios fall
/// under their tolerances; then displacements are re-referenced to zero.
struct GeostaticSpec {
  bool enabled = false;
  double local_damping = 0.8;        ///< Cundall's alpha, in (0, 1)
  double force_tolerance = 1e-5;     ///< max |unbalanced force| / mean |m g|
  double kinetic_tolerance = 1e-10;  ///< kinetic energy / |work of gravity|
  int max_steps = 200000;
};

/// The pore pressure u [Pa] (compression positive) sampled on a regular grid that covers
/// the domain; filled by water::resolve_water before the solver or the limit equilibrium
/// reads it. Bilinear between the nodes, 0 outside the grid. In a laterally periodic domain
/// x is taken modulo the period first: a particle that has crossed x_min (the solver keeps
/// positions unwrapped) reads the pressure of its periodic image, not 0.
struct PoreGrid {
  double x0 = 0.0, y0 = 0.0;  ///< the first node [m]
  double spacing = 0.0;       ///< [m]; 0: no grid (dry)
  int nx = 0, ny = 0;
  double period = 0.0;        ///< [m] > 0: periodic in x with this period from x0
  std::vector<double> u;      ///< [Pa], row-major from (x0, y0): u[j * nx + i]
  bool empty() const { return spacing <= 0.0 || u.empty(); }
  /// u at (x, y), bilinear; 0 outside the grid.
  double value(double x, double y) const;
  /// grad u at (x, y), of the bilinear interpolant [Pa/m]; 0 outside the grid.
  Vec2d gradient(double x, double y) const;
  /// x brought into [x0, x0 + period) when periodic, else x.
  double wrap(double x) const { return period > 0.0 ? x - period * std::floor((x - x0) / period) : x; }
};

/// One stage of a run ([[stages]]). Without [[stages]] a scene runs the stages its
/// [geostatic] (when enabled) and [time] tables describe: Scene::run_stages().
///  geostatic: gravity with local damping until both tolerances are met (or max_steps);
///             then velocities are zeroed and displacements re-referenced.
///  dynamic:   the walls' motions (the base record) for `duration`, Rayleigh damping.
///  settle:    no input: the walls hold their positions; runs until the fastest soil
///             particle moves slower than velocity_tolerance relative to the damping
///             reference wall (checked every 25 steps) or for `duration` at most.
enum class StageType { kGeostatic, kDynamic, kSettle };

struct StageSpec {
  StageType type = StageType::kDynamic;
  std::string name;                  ///< "geostatic", "dynamic", "settle" (+ "_2"... when repeated)
  // geostatic:
  double local_damping = 0.8;
  double force_tolerance = 1e-5;
  double kinetic_tolerance = 1e-10;
  int max_steps = 200000;
  // dynamic (length) and settle (time limit):
  double duration = 0.0;             ///< [s]
  // settle:
  double velocity_tolerance = 1e-3;  ///< [m/s]
  // every stage, with [water] model seepage: the levels of this stage (nullopt: the scene's).
  std::optional<double> river_level;  ///< [m]
  std::optional<double> land_level;   ///< [m]
  PoreGrid pore;                      ///< resolved when a level differs (not a scene key)
};

struct TimeSpec {
  double duration = 0.0;        ///< [s] dynamic stage length without [[stages]], >= 0
  std::optional<double> dt;     ///< [s] fixed step; nullopt = automatic
  double courant = 0.2;         ///< C in dt = C l0 / c_P, in (0, 1]
};

struct OutputSpec {
  double snapshot_interval = 0.0;  ///< [s] 0 = first and last state only
  double history_interval = 0.0;   ///< [s] 0 = every step
  /// [s] simulated time between checkpoints (the steps of every stage counted at dt,
  /// geostatic ones too); 0 = none (embank run --restart continues from the last one)
  double checkpoint_interval = 0.0;
  double checkpoint_wall_interval = 0.0;  ///< [s] wall-clock time between checkpoints; 0 = none
};

/// An allowable residual total displacement at a monitor [m].
struct MonitorLimitSpec {
  std::string name;
  double total = 0.0;
};

/// [criteria]: performance criteria of the post-processing (0: not checked).
struct CriteriaSpec {
  double crest_settlement = 0.0;      ///< allowable mean crest settlement [m]
  double lateral_displacement = 0.0;  ///< allowable residual |ux| of the surface groups [m]
  double freeboard = 0.0;             ///< least crest height above the river after shaking [m]
  std::vector<MonitorLimitSpec> monitors;
};

// ---- [water]: pore pressure (docs/water.md) ---------------------------------------------

/// Where the pore pressure comes from.
///  none:     a dry section (no [water] table).
///  phreatic: hydrostatic below the `phreatic_line` polyline, u = gamma_w (y_p(x) - y);
///            with slope_correction, times cos^2 of the line's local inclination (Hoek and
///            Bray's correction: the equipotentials normal to a straight phreatic line).
///  seepage:  steady seepage between river_level and land_level, solved by finite
///            elements on the section's gmsh mesh, with the free surface found iteratively.
enum class PorePressureModel { kNone, kPhreatic, kSeepage };
enum class RiverSide { kLeft, kRight };

struct WaterPoint {
  double x = 0.0, y = 0.0;  ///< [m]
};

struct WaterSpec {
  PorePressureModel model = PorePressureModel::kNone;
  double density = 1000.0;            ///< rho_w [kg/m3]; gamma_w = rho_w |g|
  RiverSide river_side = RiverSide::kLeft;
  std::optional<double> river_level;  ///< y of the river's surface [m]; nullopt: none
  std::optional<double> land_level;   ///< y of the land-side water table [m]; nullopt: none
  double divide_x = 0.0;              ///< x between the river side and the land side [m]
  std::vector<WaterPoint> phreatic_line;  ///< model phreatic: x increasing, >= 2 points
  bool slope_correction = false;      ///< phreatic: u times cos^2 of the line's inclination
  std::optional<double> mesh_size;    ///< seepage mesh size [m]; nullopt: the lattice's l0
  double grid_spacing_ratio = 0.5;    ///< PoreGrid spacing / l0
  /// The excess pore pressure of liquefiable sands dissipates by Darcy flow (pore_diffusion.h);
  /// false: undrained in shaking and after it.
  bool dissipation = false;
  PoreGrid pore;                      ///< resolved (not a scene key)
  bool enabled() const { return model != PorePressureModel::kNone; }
  /// The water level on the side of x (the river's or the land's, by x against
  /// divide_x), or nullopt.
  std::optional<double> level_at(double x) const;
};

struct Scene {
  std::filesystem::path source;  ///< the file it was read from (may be empty)
  int format_version = 1;
  std::string title;
  std::string description;
  LatticeSpec lattice;
  DomainSpec domain;
  PhysicsSpec physics;
  TimeSpec time;
  DampingSpec damping;
  GeostaticSpec geostatic;
  OutputSpec output;
  ContactSpec contact;
  std::vector<MaterialSpec> materials;
  std::vector<BodySpec> bodies;
  std::vector<WallSpec> walls;
  std::vector<MonitorSpec> monitors;
  GeometrySpec geometry;
  CriteriaSpec criteria;
  WaterSpec water;
  std::vector<StageSpec> stages;  ///< [[stages]] as written (names filled); may be empty

  /// gamma_w = water.density |gravity| [N/m3].
  double water_unit_weight() const {
    return water.density * std::hypot(physics.gravity[0], physics.gravity[1]);
  }
  /// The stages a run goes through: `stages`, or without them [geostatic] (when enabled)
  /// then a dynamic stage of time.duration.
  std::vector<StageSpec> run_stages() const;

  /// Index of a material by name, or -1.
  int material_index(const std::string& name) const;
};

/// Reads and validates a scene file. Throws InputError (file, line, key path, expectation)
/// for a missing file, a TOML syntax error, an unknown key, a wrong type, a value out of
/// range, a missing required key, or an inconsistent reference (unknown material name...).
Scene load_scene(const std::filesystem::path& file);

/// Same from text; `source_name` is used in messages, `base_dir` resolves relative paths.
Scene parse_scene(const std::string& text, const std::string& source_name,
                  const std::filesystem::path& base_dir);

/// Checks a Scene built in code (verification cases) against the same ranges and
/// references as a parsed one. Throws InputError with the key path (line 0).
void validate_scene(const Scene& scene);

/// The fully resolved scene as JSON (every key, defaults filled), the same shape as the TOML.
nlohmann::json scene_to_json(const Scene& scene);
/// The fully resolved scene as TOML text that load_scene reads back to an equal Scene.
std::string scene_to_toml(const Scene& scene);

/// The documented schema: human-readable text, Markdown (docs/scene-format.md) and JSON.
std::string scene_schema_text();
std::string scene_schema_markdown();
nlohmann::json scene_schema_json();

}  // namespace embank
