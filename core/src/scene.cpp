// The scene schema (format_version 1), declared once below: each key with its type,
// default, range, unit and doc, and the Scene member it fills (Entry::to), so that the
// validated tree becomes a Scene and a Scene its tree (scene_from_tree, scene_to_json) with
// no key written a second time. Adding a key is one Entry and one struct member, whose
// initialiser must be the schema's default (tested). Everything generic (validation,
// conversion, messages, documentation) lives in schema.cpp; this file adds the checks that
// need more than one key's declaration: motion table files, the damping reference wall,
// the section's geometry, stages and detached bodies.

#include "embank/core/scene.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include <nlohmann/json.hpp>

#include "embank/core/error.h"
#include "embank/core/schema.h"

namespace embank {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using schema::between;
using schema::boolean;
using schema::choice;
using schema::exactly;
using schema::ge;
using schema::gt;
using schema::integer;
using schema::kRequired;
using schema::real;
using schema::real_or_keyword;
using schema::reals;
using schema::Section;
using schema::tables;
using schema::text;

template <typename E>
struct Named {
  E value;
  const char* name;
};

constexpr std::array<Named<LatticeType>, 2> kLatticeTypes{{
    {LatticeType::kHexagonal, "hexagonal"},
    {LatticeType::kSquare, "square"},
}};
constexpr std::array<Named<NumberDensity>, 2> kNumberDensities{{
    {NumberDensity::kParticle, "particle"},
    {NumberDensity::kInterior, "interior"},
}};
constexpr std::array<Named<YieldFit>, 3> kYieldFits{{
    {YieldFit::kPlaneStrain, "plane_strain"},
    {YieldFit::kOuter, "outer"},
    {YieldFit::kInner, "inner"},
}};
constexpr std::array<Named<ContactMode>, 3> kContactModes{{
    {ContactMode::kAuto, "auto"},
    {ContactMode::kOn, "on"},
    {ContactMode::kOff, "off"},
}};
constexpr std::array<Named<MotionType>, 7> kMotionTypes{{
    {MotionType::kFixed, "fixed"},
    {MotionType::kRicker, "ricker"},
    {MotionType::kSine, "sine"},
    {MotionType::kSweep, "sweep"},
    {MotionType::kTable, "table"},
    {MotionType::kRecord, "record"},
    {MotionType::kSynthetic, "synthetic"},
}};
constexpr std::array<Named<MotionQuantity>, 3> kMotionQuantities{{
    {MotionQuantity::kAcceleration, "acceleration"},
    {MotionQuantity::kVelocity, "velocity"},
    {MotionQuantity::kDisplacement, "displacement"},
}};
constexpr std::array<Named<StageType>, 3> kStageTypes{{
    {StageType::kGeostatic, "geostatic"},
    {StageType::kDynamic, "dynamic"},
    {StageType::kSettle, "settle"},
}};
constexpr std::array<Named<GeometrySource>, 3> kGeometrySources{{
    {GeometrySource::kRectangles, "rectangles"},
    {GeometrySource::kSection, "section"},
    {GeometrySource::kFile, "file"},
}};
constexpr std::array<Named<SideBoundary>, 7> kSideBoundaries{{
    {SideBoundary::kFree, "free"},
    {SideBoundary::kFixed, "fixed"},
    {SideBoundary::kBase, "base"},
    {SideBoundary::kPeriodic, "periodic"},
    {SideBoundary::kRoller, "roller"},
    {SideBoundary::kDashpot, "dashpot"},
    {SideBoundary::kFreeField, "free_field"},
}};
constexpr std::array<Named<BermSide>, 3> kBermSides{{
    {BermSide::kBoth, "both"},
    {BermSide::kLeft, "left"},
    {BermSide::kRight, "right"},
}};
constexpr std::array<Named<PorePressureModel>, 3> kPoreModels{{
    {PorePressureModel::kNone, "none"},
    {PorePressureModel::kPhreatic, "phreatic"},
    {PorePressureModel::kSeepage, "seepage"},
}};
constexpr std::array<Named<RiverSide>, 2> kRiverSides{{
    {RiverSide::kLeft, "left"},
    {RiverSide::kRight, "right"},
}};
/// Zone names the section's walls take (docs/geometry.md); soil zones may not use them.
constexpr std::array<const char*, 3> kWallZoneNames{"base", "left", "right"};

template <typename E, std::size_t N>
std::vector<std::string> names_of(const std::array<Named<E>, N>& table) {
  std::vector<std::string> names;
  for (const auto& n : table) names.emplace_back(n.name);
  return names;
}

template <typename E, std::size_t N>
std::string name_of(E value, const std::array<Named<E>, N>& table) {
  for (const auto& n : table) {
    if (n.value == value) return n.name;
  }
  throw std::logic_error("scene: enum value without a name");
}

/// `name` has been validated against names_of(table), so it is always found.
template <typename E, std::size_t N>
E value_of(const std::string& name, const std::array<Named<E>, N>& table) {
  for (const auto& n : table) {
    if (name == n.name) return n.value;
  }
  throw std::logic_error("scene: unknown enum name " + name);
}

// Bindings of the keys that are not one plain member (schema::Entry::to).

/// An enum member, written as its name.
template <typename S, typename E, std::size_t N>
schema::Binding named(E S::*member, const std::array<Named<E>, N>& table) {
  return schema::bind_member(
      member, [&table](const json& v) { return value_of(v.get<std::string>(), table); },
      [&table](const E& e) { return json(name_of(e, table)); });
}

/// A path, written as its string.
template <typename S>
schema::Binding path_member(fs::path S::*member) {
  return schema::bind_member(
      member, [](const json& v) { return fs::path(v.get<std::string>()); },
      [](const fs::path& f) { return json(f.string()); });
}

/// A number or a keyword ("auto", "none") that stands for nullopt.
template <typename S>
schema::Binding keyword_or_number(std::optional<double> S::*member, const char* keyword) {
  return schema::bind_member(
      member,
      [](const json& v) {
        return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
      },
      [keyword](const std::optional<double>& d) { return d ? json(*d) : json(keyword); });
}
template <typename S>
schema::Binding auto_or_number(std::optional<double> S::*member) {
  return keyword_or_number(member, "auto");
}

/// A record unit: "file" (the file's own) is the empty string.
schema::Binding file_or_unit(std::string MotionSpec::*member) {
  return schema::bind_member(
      member,
      [](const json& v) {
        std::string u = v.get<std::string>();
        return u == "file" ? std::string() : u;
      },
      [](const std::string& u) { return json(u.empty() ? std::string("file") : u); });
}

/// A member of the CompliantSpec of a wall or base.
template <typename S>
schema::Binding compliant(double CompliantSpec::*member) {
  return schema::bind_object<S>(
      [member](const json& v, S& o) { o.compliant.*member = v.get<double>(); },
      [member](const S& o) { return json(o.compliant.*member); });
}

/// One coordinate of a monitor's position.
schema::Binding coordinate(std::size_t k) {
  return schema::bind_object<MonitorSpec>(
      [k](const json& v, MonitorSpec& m) { m.position[k] = v.get<double>(); },
      [k](const MonitorSpec& m) { return json(m.position[k]); });
}

/// Tables or variants with keys in common: the entries (or variant keys) of each part, in order.
template <typename T>
std::vector<T> joined(std::initializer_list<std::vector<T>> parts) {
  std::vector<T> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

/// The convergence keys of a geostatic stage, for [geostatic] (GeostaticSpec) and
/// [[stages]] (StageSpec); `note` ends each doc.
template <typename S>
std::vector<schema::Entry> geostatic_keys(const std::string& note) {
  return {real("local_damping", 0.8, between(0, true, 1, true), "-",
               "Cundall's local damping coefficient alpha" + note)
              .to(&S::local_damping),
          real("force_tolerance", 1e-5, gt(0), "-",
               "max |unbalanced force| / mean |m g| at convergence (with [water]: / the mean "
               "|m g - V grad u|, the body force less buoyancy and seepage force)" + note)
              .to(&S::force_tolerance),
          real("kinetic_tolerance", 1e-10, gt(0), "-",
               "kinetic energy / |work of gravity| at convergence" + note)
              .to(&S::kinetic_tolerance),
          integer("max_steps", 200000, ge(1), "-", "step limit" + note).to(&S::max_steps)};
}

/// The compliant-base keys of a wall (WallSpec) and of a section's base (BaseSpec).
template <typename S>
std::vector<schema::Entry> halfspace_keys() {
  return {real("halfspace_vs", 0.0, ge(0), "m/s",
               "compliant base: shear-wave speed of the half-space under the wall; > 0 makes "
               "the wall move in x under the soil's force and a Lysmer-Kuhlemeyer dashpot, "
               "driven by its motion as an outcrop motion (2 rho Vs v_incident); 0: rigid")
              .to(compliant<S>(&CompliantSpec::halfspace_vs)),
          real("halfspace_density", 0.0, ge(0), "kg/m3",
               "compliant base: density of the half-space; 0: the wall material's")
              .to(compliant<S>(&CompliantSpec::halfspace_density))};
}

// The declarations. Sections are function-local statics so that they are built in order
// (a table entry points at its section) and only when first used.
const Section& scene_schema() {
  static const Section kMeta{
      .doc = "Free text describing the scene; copied into results.",
      .entries = {
          text("title", "", "short title").to(&Scene::title),
          text("description", "", "longer description").to(&Scene::description),
      }};
  static const Section kLattice{
      .doc = "Lattice of particle sites that fills bodies and walls.",
      .entries = {
          real("l0", kRequired, gt(0), "m", "nearest-neighbour spacing of the sites")
              .to(&LatticeSpec::l0),
          real("re_ratio", 2.9, between(1, false, 4, false), "-",
               "influence radius re as a multiple of l0 (29.6 neighbours per particle at 2.9 "
               "on the hexagonal lattice; their number grows like re^2, and so does the cost "
               "of every step and of the time-step estimate: MPS practice is 2.1 to 4)")
              .to(&LatticeSpec::re_ratio),
          choice("type", "hexagonal", names_of(kLatticeTypes), "arrangement of the sites")
              .to(named(&LatticeSpec::type, kLatticeTypes)),
          choice("n0", "particle", names_of(kNumberDensities),
                 "number density normalising each particle's operators: its own initial one "
                 "(compensates truncated neighbourhoods at free surfaces) or the lattice's "
                 "interior value")
              .to(named(&LatticeSpec::n0, kNumberDensities)),
          integer("max_particles", 5000000, ge(1), "-",
                  "largest number of lattice sites the domain may hold (its area over the "
                  "area of one site): a guard against an l0 that would exhaust the memory, "
                  "2.4 to 3.7 kB per particle at re_ratio 2.9 (docs/performance.md). Raise it "
                  "for a larger run")
              .to(&LatticeSpec::max_particles),
      }};
  static const Section kDomain{
      .doc =
          "Simulation box. Particles leaving it stop the run; with periodic_x the x extent "
          "is also the period of the lateral boundary.",
      .entries = {
          real("x_min", kRequired, {}, "m", "left edge").to(&DomainSpec::x_min),
          real("x_max", kRequired, gt("x_min"), "m", "right edge").to(&DomainSpec::x_max),
          real("y_min", kRequired, {}, "m", "bottom edge").to(&DomainSpec::y_min),
          real("y_max", kRequired, gt("y_min"), "m", "top edge").to(&DomainSpec::y_max),
          boolean("periodic_x", false, "periodic boundary between the left and right edges")
              .to(&DomainSpec::periodic_x),
      }};
  static const Section kPhysics{
      .doc = "Body forces.",
      .entries = {
          reals("gravity", 2, {0.0, -9.81}, {}, "m/s2", "gravitational acceleration (x, y)")
              .to(&PhysicsSpec::gravity),
      }};
  static const Section kTime{
      .doc = "Time stepping of the dynamic stage.",
      .entries = {
          real("duration", 0.0, ge(0), "s",
               "length of the dynamic stage when there are no [[stages]] (then it must be 0)")
              .to(&TimeSpec::duration),
          real_or_keyword("dt", "auto", {"auto"}, gt(0), "s",
                          "fixed time step, or \"auto\" for dt = courant l0 / c_P")
              .to(auto_or_number(&TimeSpec::dt)),
          real("courant", 0.2, between(0, true, 1, false), "-",
               "Courant number C of the automatic time step")
              .to(&TimeSpec::courant),
      }};
  static const Section kDamping{
      .doc =
          "Rayleigh damping with ratio h at frequencies f1 and f2. The mass-proportional "
          "part acts on the velocity relative to reference_wall.",
      .entries = {
          real("ratio", 0.0, between(0, false, 1, true), "-", "damping ratio h")
              .to(&DampingSpec::ratio),
          real("f1", 1.0, gt(0), "Hz", "lower frequency of the Rayleigh fit").to(&DampingSpec::f1),
          real("f2", 10.0, gt("f1"), "Hz", "upper frequency of the Rayleigh fit")
              .to(&DampingSpec::f2),
          real("cutoff", 0.0, ge(0), "Hz",
               "0: Rayleigh's stiffness-proportional dashpot beta K. Above 0 (at least 3 f2): "
               "that dashpot in series with a spring, a Maxwell element relaxing at this "
               "frequency; it damps like beta K well below it and stiffens instead above, so "
               "the stable step no longer falls like l0^2. alpha and beta are then solved so "
               "that h is exact at f1 and f2")
              .to(&DampingSpec::cutoff),
          text("reference_wall", "",
               "wall whose velocity the mass-proportional part is relative to; empty: the "
               "only moving wall, or absolute velocity when no wall moves")
              .set_reference("walls")
              .to(&DampingSpec::reference_wall),
      }};
  static const Section kGeostatic{
      .doc =
          "Optional gravity stage with local (Cundall) damping, run until both tolerances "
          "are met; displacements are then reset to zero.",
      .entries =
          joined({{boolean("enabled", false, "run the geostatic stage before the dynamic one")
                       .to(&GeostaticSpec::enabled)},
                  geostatic_keys<GeostaticSpec>("")})};
  static const Section kStage{
      .doc =
          "The stages of the run, in order. Without [[stages]] the run is the [geostatic] "
          "stage (when enabled) then a dynamic stage of time.duration; with them, "
          "geostatic.enabled must be false and time.duration 0. Time restarts at 0 at the "
          "first dynamic stage and runs on through later dynamic and settle stages.",
      .entries = joined(
          {{choice("type", kRequired, names_of(kStageTypes),
                   "geostatic: gravity with local damping to equilibrium, displacements reset; "
                   "dynamic: the walls' motions with Rayleigh damping; settle: no input until "
                   "the motion dies out")
                .to(named(&StageSpec::type, kStageTypes))},
           geostatic_keys<StageSpec>(" (geostatic)"),
           {real("duration", kRequired, gt(0), "s",
                 "length (dynamic) or time limit (settle) of the stage")
                .to(&StageSpec::duration),
            real("velocity_tolerance", 1e-3, gt(0), "m/s",
                 "settle ends when no soil particle moves faster than this relative to the "
                 "base (checked every 25 steps)")
                .to(&StageSpec::velocity_tolerance),
            real_or_keyword("river_level", "scene", {"scene"}, {}, "m",
                            "the river's level in this stage ([water] model \"seepage\": the "
                            "steady seepage of these levels); \"scene\": water.river_level")
                .to(keyword_or_number(&StageSpec::river_level, "scene")),
            real_or_keyword("land_level", "scene", {"scene"}, {}, "m",
                            "the land-side level in this stage; \"scene\": water.land_level")
                .to(keyword_or_number(&StageSpec::land_level, "scene"))}}),
      .discriminator = "type",
      .variants = {
          {.value = "geostatic",
           .doc = "gravity, local damping, stop at both tolerances or max_steps",
           .keys = {{.key = "local_damping"},
                    {.key = "force_tolerance"},
                    {.key = "kinetic_tolerance"},
                    {.key = "max_steps"},
                    {.key = "river_level"},
                    {.key = "land_level"}}},
          {.value = "dynamic",
           .doc = "the walls' motions for `duration`",
           .keys = {{.key = "duration"}, {.key = "river_level"}, {.key = "land_level"}}},
          {.value = "settle",
           .doc = "walls at rest, until max speed < velocity_tolerance or `duration`",
           .keys = {{.key = "duration"},
                    {.key = "velocity_tolerance"},
                    {.key = "river_level"},
                    {.key = "land_level"}}},
      }};
  static const Section kOutput{
      .doc = "What the results file records.",
      .entries = {
          real("snapshot_interval", 0.0, ge(0), "s",
               "time between particle snapshots; 0: first and last state only")
              .to(&OutputSpec::snapshot_interval),
          real("history_interval", 0.0, ge(0), "s", "time between monitor samples; 0: every step")
              .to(&OutputSpec::history_interval),
          real("checkpoint_interval", 0.0, ge(0), "s",
               "simulated time between checkpoints in DIR/checkpoint (every stage's steps counted "
               "at dt); `embank run SCENE --restart DIR` continues from the last one; 0: none")
              .to(&OutputSpec::checkpoint_interval),
          real("checkpoint_wall_interval", 0.0, ge(0), "s",
               "wall-clock time between checkpoints (e.g. 600 for every 10 minutes); 0: none")
              .to(&OutputSpec::checkpoint_wall_interval),
      }};
  // The water and liquefaction keys every material model takes.
  static const std::vector<schema::VariantKey> kWaterKeys = {
      {.key = "saturated_density"}, {.key = "permeability"}, {.key = "permeability_ratio"},
      {.key = "liquefiable"},       {.key = "n1_60"},        {.key = "fines_content"}};
  static const Section kMaterial{
      .doc = "Material models, referred to by name from bodies and walls. At least one.",
      .entries =
          {
              text("name", kRequired, "name used by bodies and walls")
                  .set_unique()
                  .to(&MaterialSpec::name),
              choice("model", "linear_elastic", {"linear_elastic", "drucker_prager"},
                     "material model")
                  .to(&MaterialSpec::model),
              real("E", kRequired, gt(0), "Pa", "Young's modulus")
                  .to(&MaterialSpec::youngs_modulus),
              real("nu", kRequired, between(-1, true, 0.5, true), "-", "Poisson's ratio")
                  .to(&MaterialSpec::poisson_ratio),
              real("density", kRequired, gt(0), "kg/m3", "mass density").to(&MaterialSpec::density),
              real("c", 0.0, ge(0), "Pa", "cohesion (drucker_prager)").to(&MaterialSpec::cohesion),
              real("phi", 0.0, between(0, false, 90, true), "deg",
                   "friction angle (drucker_prager)")
                  .to(&MaterialSpec::friction_angle),
              real("psi", 0.0, ge(0), "deg", "dilatancy angle, 0 <= psi <= phi (drucker_prager)")
                  .to(&MaterialSpec::dilatancy_angle),
              choice("fit", "plane_strain", names_of(kYieldFits),
                     "how the Drucker-Prager cone matches Mohr-Coulomb (validation.md item 6)")
                  .to(named(&MaterialSpec::fit, kYieldFits)),
              boolean(
                  "cutting", true,
                  "cut bonds for good on tensile failure, and bonds of pairs in plastic flow that "
                  "moved apart beyond re (drucker_prager); contact takes over")
                  .to(&MaterialSpec::cutting),
              real(
                  "network_share", 0.01, between(0, true, 1, false), "-",
                  "share s of the bond network's stiffness kept in the modes the particle strain "
                  "does not see (drucker_prager; docs/formulation.md): small values let shear "
                  "bands form; 1 keeps the whole network there, which locks them while the network "
                  "remembers its deformation (flow_relaxation = 0)")
                  .to(&MaterialSpec::network_share),
              real("flow_relaxation", 0.0, between(0, false, 1, false), "-",
                   "share of its deformation that a bond of a pair in plastic flow forgets each "
                   "step "
                   "(drucker_prager; docs/formulation.md, \"Plastic flow\"): 1 makes plastic flow "
                   "permanent (no elastic memory in the network, new neighbours bonded); 0, the "
                   "default, is the fixed bond network, which springs back at large slip")
                  .to(&MaterialSpec::flow_relaxation),
              real("failure_strain", 0.0, ge(0), "-",
                   "shear failure (drucker_prager with cutting; docs/formulation.md, \"Bond "
                   "cutting\"): a particle in plastic flow whose accumulated equivalent plastic "
                   "strain has passed this value cuts its bonds that are stretched, and is never "
                   "bonded anew; contact takes over. 0, the default: bonds are cut on tensile "
                   "failure only")
                  .to(&MaterialSpec::failure_strain),
              real("saturated_density", 0.0, ge(0), "kg/m3",
                   "mass density below the phreatic surface ([water]); 0: `density`; else at "
                   "least `density`")
                  .to(&MaterialSpec::saturated_density),
              real("permeability", 1e-6, gt(0), "m/s",
                   "horizontal hydraulic conductivity k_x of the steady seepage ([water] model "
                   "= \"seepage\")")
                  .to(&MaterialSpec::permeability),
              real("permeability_ratio", 1.0, gt(0), "-",
                   "anisotropy k_y / k_x of the hydraulic conductivity")
                  .to(&MaterialSpec::permeability_ratio),
              boolean("liquefiable", false,
                      "a saturated sand whose liquefaction triggering `embank liquefaction` checks "
                      "(Idriss and Boulanger 2008; docs/liquefaction.md); needs n1_60")
                  .to(&MaterialSpec::liquefiable),
              real("n1_60", 0.0, between(0, false, 60, false), "blows",
                   "(N1)60: SPT blow count corrected to 60 % hammer energy and 1 atm overburden "
                   "(liquefiable)")
                  .to(&MaterialSpec::n1_60),
              real("fines_content", 0.0, between(0, false, 100, false), "%",
                   "fines content FC, for the clean-sand correction of (N1)60 (liquefiable)")
                  .to(&MaterialSpec::fines_content),
          },
      .discriminator = "model",
      .variants = {
          {.value = "linear_elastic",
           .doc = "linear elastic",
           .keys = joined<schema::VariantKey>(
               {{{.key = "name"}, {.key = "E"}, {.key = "nu"}, {.key = "density"}}, kWaterKeys})},
          {.value = "drucker_prager",
           .doc = "Drucker-Prager, perfectly plastic, yield evaluated per particle",
           .keys = joined<schema::VariantKey>({{{.key = "name"},
                    {.key = "E"},
                    {.key = "nu"},
                    {.key = "density"},
                    {.key = "c"},
                    {.key = "phi"},
                    {.key = "psi"},
                    {.key = "fit"},
                    {.key = "cutting"},
                    {.key = "network_share"},
                    {.key = "flow_relaxation"},
                    {.key = "failure_strain"}},
                   kWaterKeys})},
      }};
  static const Section kContact{
      .doc =
          "DEM contact between particles that are not bonded (never were, or cut): normal "
          "spring and dashpot, tangential spring with Coulomb friction, also against walls.",
      .entries = {
          choice("mode", "auto", names_of(kContactModes),
                 "auto: on when some drucker_prager material can cut bonds; on; off")
              .to(named(&ContactSpec::mode, kContactModes)),
          real("stiffness_factor", 1.0, gt(0), "-", "normal stiffness k_n = factor x E of the pair")
              .to(&ContactSpec::stiffness_factor),
          real("tangential_ratio", 0.5, gt(0), "-", "k_t / k_n").to(&ContactSpec::tangential_ratio),
          real("restitution", 0.5, between(0, true, 1, false), "-",
               "normal coefficient of restitution")
              .to(&ContactSpec::restitution),
          real("friction_angle", 30.0, between(0, false, 90, true), "deg", "Coulomb friction angle")
              .to(&ContactSpec::friction_angle),
          real("distance_ratio", 1.0, gt(0), "-", "contact distance / l0")
              .to(&ContactSpec::distance_ratio),
          boolean("spin", false,
                  "the contact force acts at the contact point: its tangential part turns both "
                  "particles' spins, and the slip includes them (discs that roll); false: it acts "
                  "through the centres")
              .to(&ContactSpec::spin),
          real("rolling_friction", 0.0, ge(0), "-",
               "coefficient of rolling resistance mu_r: a rolling spring whose moment is capped "
               "at mu_r R_r F_n (R_r = d_c / 4); needs spin = true")
              .to(&ContactSpec::rolling_friction),
      }};
  static const Section kBody{
      .doc =
          "Rectangles of soil filled with lattice sites, half-open [x_min, x_max) x "
          "[y_min, y_max). At least one, unless [geometry] gives a section or a file (then "
          "none).",
      .entries = {
          text("name", kRequired, "name of the body").set_unique().to(&BodySpec::name),
          text("material", kRequired, "material of the body")
              .set_reference("materials")
              .to(&BodySpec::material),
          real("x_min", kRequired, {}, "m", "left edge").to(&BodySpec::x_min),
          real("x_max", kRequired, gt("x_min"), "m", "right edge").to(&BodySpec::x_max),
          real("y_min", kRequired, {}, "m", "bottom edge").to(&BodySpec::y_min),
          real("y_max", kRequired, gt("y_min"), "m", "top edge").to(&BodySpec::y_max),
          boolean("detached", false,
                  "no bonds to other bodies and walls: touches them by contact only (contact "
                  "mode auto then turns contact on; \"off\" is an error)")
              .to(&BodySpec::detached),
      }};
  static const Section kMotion{
      .doc =
          "Prescribed rigid translation of the wall along `direction`; the time function "
          "gives the `quantity`. Written inline (`motion = { ... }`) or as a "
          "`[walls.motion]` sub-table.",
      .entries =
          {
              choice("type", "fixed", names_of(kMotionTypes), "time function of the motion")
                  .to(named(&MotionSpec::type, kMotionTypes)),
              choice("quantity", "acceleration", names_of(kMotionQuantities),
                     "what the time function prescribes")
                  .to(named(&MotionSpec::quantity, kMotionQuantities)),
              reals("direction", 2, {1.0, 0.0}, {}, "-",
                    "direction of translation (x, y); normalised to unit length")
                  .set_nonzero()
                  .to(&MotionSpec::direction),
              real("amplitude", 0.0, {}, "m/s2, m/s or m", "amplitude A, in the unit of quantity")
                  .to(&MotionSpec::amplitude),
              real("frequency", kRequired, gt(0), "Hz", "frequency f (ricker: peak; sweep: start)")
                  .to(&MotionSpec::frequency),
              real("t0", 0.0, {}, "s", "delay").to(&MotionSpec::t0),
              real("f_end", kRequired, gt(0), "Hz", "end frequency of the sweep")
                  .to(&MotionSpec::f_end),
              real("duration", 0.0, ge(0), "s", "length of the signal").to(&MotionSpec::duration),
              text("file", kRequired,
                   "table: (time [s], value) rows; record: the accelerogram; relative to the "
                   "scene file's folder")
                  .to(path_member(&MotionSpec::file)),
              text("format", "auto",
                   "record reader: auto (sniffed), peer-at2, knet, cosmos-v2, usgs-smc, text, csv")
                  .to(&MotionSpec::format),
              text("component", "",
                   "record component: K-NET sibling extension, COSMOS channel or text column; "
                   "empty: the file's own")
                  .to(&MotionSpec::component),
              choice("unit", "file", {"file", "g", "gal", "m/s2"},
                     "record unit: as the file states, or this one (text files state none)")
                  .to(file_or_unit(&MotionSpec::unit)),
              text("processing", "baseline:1 taper:0.05 bandpass:0.1:25",
                   "record processing steps separated by spaces, in the grammar of `embank "
                   "record process` (docs/seismic-records.md); \"\" : none")
                  .to(&MotionSpec::processing),
              boolean("allow_drift", false,
                      "accept a processed record whose final velocity exceeds 1 % of its PGV")
                  .to(&MotionSpec::allow_drift),
              real("pga_g", 0.0, ge(0), "g",
                   "target peak ground acceleration (record: 0 keeps the recorded one)")
                  .to(&MotionSpec::pga_g),
              integer("seed", 1, ge(0), "-", "seed of the synthetic record").to(&MotionSpec::seed),
              real("ground_frequency", 2.5, gt(0), "Hz", "Kanai-Tajimi ground frequency f_g")
                  .to(&MotionSpec::ground_frequency),
              real("ground_damping", 0.6, gt(0), "-", "Kanai-Tajimi ground damping ratio")
                  .to(&MotionSpec::ground_damping),
          },
      .discriminator = "type",
      .variants = {
          {.value = "fixed", .doc = "no motion", .keys = {}},
          {.value = "ricker",
           .doc = "A (1 - 2 pi^2 f^2 (t - t0)^2) exp(-pi^2 f^2 (t - t0)^2)",
           .keys = {{.key = "amplitude"},
                    {.key = "frequency"},
                    {.key = "t0"},
                    {.key = "quantity"},
                    {.key = "direction"}}},
          {.value = "sine",
           .doc = "A sin(2 pi f (t - t0)) for t0 <= t < t0 + duration (duration 0: forever)",
           .keys = {{.key = "amplitude"},
                    {.key = "frequency"},
                    {.key = "t0"},
                    {.key = "duration"},
                    {.key = "quantity"},
                    {.key = "direction"}}},
          {.value = "sweep",
           .doc = "A sin(2 pi (f (t - t0) + (f_end - f) (t - t0)^2 / (2 duration))) for "
                  "t0 <= t < t0 + duration",
           .keys = {{.key = "amplitude"},
                    {.key = "frequency"},
                    {.key = "f_end"},
                    {.key = "duration", .required = true, .range = gt(0)},
                    {.key = "t0"},
                    {.key = "quantity"},
                    {.key = "direction"}}},
          {.value = "table",
           .doc = "linear interpolation in the rows of file, zero outside them",
           .keys = {{.key = "file"}, {.key = "quantity"}, {.key = "direction"}}},
          {.value = "record",
           .doc = "base acceleration from an accelerogram file: read, processed, scaled to "
                  "pga_g, delayed by t0; refused when the processed final velocity exceeds "
                  "1 % of the PGV unless allow_drift",
           .keys = {{.key = "file"},
                    {.key = "format"},
                    {.key = "component"},
                    {.key = "unit"},
                    {.key = "processing"},
                    {.key = "allow_drift"},
                    {.key = "pga_g"},
                    {.key = "t0"},
                    {.key = "direction"}}},
          {.value = "synthetic",
           .doc = "the project's seeded Kanai-Tajimi acceleration (seismic/synth.h, `embank "
                  "record synth`) of `duration`, scaled to pga_g, delayed by t0",
           .keys = {{.key = "pga_g", .required = true, .range = gt(0)},
                    {.key = "duration", .required = true, .range = gt(0)},
                    {.key = "seed"},
                    {.key = "ground_frequency"},
                    {.key = "ground_damping"},
                    {.key = "t0"},
                    {.key = "direction"}}},
      }};
  static const Section kWall{
      .doc =
          "Rectangles filled with wall particles (same lattice as the soil) that move "
          "rigidly.",
      .entries =
          joined({{text("name", kRequired, "name of the wall").set_unique().to(&WallSpec::name),
                   text("material", kRequired, "elastic constants of the wall particles' bonds")
                       .set_reference("materials")
                       .to(&WallSpec::material),
                   real("x_min", kRequired, {}, "m", "left edge").to(&WallSpec::x_min),
                   real("x_max", kRequired, gt("x_min"), "m", "right edge").to(&WallSpec::x_max),
                   real("y_min", kRequired, {}, "m", "bottom edge").to(&WallSpec::y_min),
                   real("y_max", kRequired, gt("y_min"), "m", "top edge").to(&WallSpec::y_max),
                   schema::table("motion", kMotion, "prescribed motion; absent: fixed")
                       .to(&WallSpec::motion)},
                  halfspace_keys<WallSpec>()})};
  static const Section kMonitor{
      .doc = "Points whose history is recorded; each snaps to the nearest soil particle.",
      .entries = {
          text("name", kRequired, "name of the monitor").set_unique().to(&MonitorSpec::name),
          real("x", kRequired, {}, "m", "x coordinate").to(coordinate(0)),
          real("y", kRequired, {}, "m", "y coordinate").to(coordinate(1)),
      }};
  // [criteria]: the performance check of `embank analyse` / the report (postproc).
  static const Section kMonitorLimit{
      .doc =
          "An allowable residual displacement at a monitor (a [[monitors]] name or a "
          "section's named point, e.g. crest_center).",
      .entries = {
          text("name", kRequired, "name of the monitor").set_unique().to(&MonitorLimitSpec::name),
          real("total", kRequired, gt(0), "m",
               "allowable residual total displacement relative to the base")
              .to(&MonitorLimitSpec::total),
      }};
  static const Section kCriteria{
      .doc =
          "Performance criteria checked against the residual displacements of a run "
          "(docs/results-format.md, post-processing). A limit of 0 is not checked.",
      .entries = {
          real("crest_settlement", 0.0, ge(0), "m",
               "allowable crest settlement (mean over the crest surface particles, positive "
               "down); 0: not checked")
              .to(&CriteriaSpec::crest_settlement),
          real("lateral_displacement", 0.0, ge(0), "m",
               "allowable residual horizontal displacement |ux| of the crest, crest centre and "
               "slope surfaces (group means); 0: not checked")
              .to(&CriteriaSpec::lateral_displacement),
          real("freeboard", 0.0, ge(0), "m",
               "least residual freeboard: the crest (a section's, lowered by its mean "
               "settlement) above the river after the earthquake (water.river_level, or the "
               "last stage's river_level); 0: not checked")
              .to(&CriteriaSpec::freeboard),
          tables("monitors", kMonitorLimit, 0, "allowable displacements at monitors")
              .to(&CriteriaSpec::monitors),
      }};
  // [geometry]: a section instead of rectangles (docs/geometry.md). The cross checks that
  // need more than one key are in check_geometry().
  static const Section kBerm{
      .doc = "Horizontal benches interrupting a slope of the section.",
      .entries = {
          choice("side", "both", names_of(kBermSides), "slope(s) the berm is on")
              .to(named(&BermSpec::side, kBermSides)),
          real("height", kRequired, gt(0), "m",
               "height of the bench above the toe level; below the crest")
              .to(&BermSpec::height),
          real("width", kRequired, gt(0), "m", "horizontal width of the bench")
              .to(&BermSpec::width),
      }};
  static const Section kLayer{
      .doc =
          "Foundation layers under the embankment, spanning the whole section, from the top "
          "down. None: the base is at the toe level.",
      .entries = {
          text("name", kRequired, "zone name of the layer").set_unique().to(&LayerSpec::name),
          text("material", kRequired, "material of the layer")
              .set_reference("materials")
              .to(&LayerSpec::material),
          real("thickness", kRequired, gt(0), "m", "thickness of the layer")
              .to(&LayerSpec::thickness),
      }};
  static const Section kSection{
      .doc =
          "Parametric embankment section. Coordinates: x = 0 at the crest centre, y = 0 at the "
          "toe level, crest at y = height, foundation below y = 0.",
      .entries = {
          real("crest_width", kRequired, gt(0), "m", "width of the crest")
              .to(&SectionSpec::crest_width),
          real("height", kRequired, gt(0), "m", "height of the crest above the toe level")
              .to(&SectionSpec::height),
          real("slope_left", kRequired, ge(0), "-",
               "left slope gradient 1:n as n (horizontal per vertical); 0: vertical face")
              .to(&SectionSpec::slope_left),
          real("slope_right", kRequired, ge(0), "-", "right slope gradient 1:n as n")
              .to(&SectionSpec::slope_right),
          real("margin_left", 0.0, ge(0), "m",
               "ground beyond the left toe (needs a foundation layer)")
              .to(&SectionSpec::margin_left),
          real("margin_right", 0.0, ge(0), "m",
               "ground beyond the right toe (needs a foundation layer)")
              .to(&SectionSpec::margin_right),
          text("zone", "embankment", "zone name of the embankment body, berms included")
              .to(&SectionSpec::zone),
          text("material", kRequired, "material of the embankment body")
              .set_reference("materials")
              .to(&SectionSpec::material),
          tables("berms", kBerm, 0, "benches on the slopes").to(&SectionSpec::berms),
          tables("foundation", kLayer, 0, "foundation layers, top to bottom")
              .to(&SectionSpec::foundation),
      }};
  static const Section kZone{
      .doc =
          "Material of each zone of the imported file: one entry per physical surface, named "
          "as in the file. Their order is the zone order of the results.",
      .entries = {
          text("name", kRequired, "name of a physical surface of the file")
              .set_unique()
              .to(&ZoneSpec::name),
          text("material", kRequired, "material of the zone")
              .set_reference("materials")
              .to(&ZoneSpec::material),
      }};
  static const Section kBase{
      .doc =
          "The base: a layer of wall particles at least re thick outside the `base` curves, "
          "bonded to the soil, moving rigidly.",
      .entries = joined(
          {{text("material", "",
                 "material of the wall particles' bonds; empty: each wall particle takes the "
                 "material of the zone across the boundary segment it was built from")
                .set_reference("materials")
                .to(&BaseSpec::material),
            schema::table("motion", kMotion, "prescribed motion of the base; absent: fixed")
                .to(&BaseSpec::motion)},
           halfspace_keys<BaseSpec>()})};
  static const Section kSide{
      .doc =
          "A lateral side of the section (the `left` or `right` curves). free: no wall; fixed: "
          "a wall layer that does not move; base: a wall layer that moves with the base; "
          "periodic: both sides periodic, needs domain.periodic_x and the domain's x extent "
          "equal to the section's; roller: no wall, the outermost soil particle of each "
          "lattice row is held horizontally (moving with the base) and free vertically; "
          "dashpot: those particles are rollers in geostatic stages, then carry the static "
          "reaction plus Lysmer-Kuhlemeyer dashpots (rho Vp normal, rho Vs tangential, per "
          "unit area) on their velocity relative to the base; free_field: both sides, the "
          "outermost particles of each row on the left and on the right share one horizontal "
          "velocity (tied side columns). See docs/boundaries.md.",
      .entries = {
          choice("type", "free", names_of(kSideBoundaries), "boundary condition of the side")
              .to(named(&SideSpec::type, kSideBoundaries)),
          text("material", "",
               "material of the side wall's bonds; empty: each wall particle takes the "
               "material of the zone across the boundary segment it was built from")
              .set_reference("materials")
              .to(&SideSpec::material),
      }};
  static const Section kGeometry{
      .doc =
          "Where the particles come from: the [[bodies]]/[[walls]] rectangles (default), a "
          "parametric embankment section, or the user's gmsh file. With a section or a file, "
          "[[bodies]] must be empty; [[walls]] add rigid rectangles and [[monitors]] add "
          "points to the section's named points. See docs/geometry.md.",
      .entries =
          {
              choice("source", "rectangles", names_of(kGeometrySources),
                     "rectangles: [[bodies]] and [[walls]]; section: [geometry.section]; file: a "
                     ".geo or .msh file")
                  .to(named(&GeometrySpec::source, kGeometrySources)),
              schema::table("section", kSection, "the parametric section")
                  .to(&GeometrySpec::section),
              text("file", kRequired,
                   ".geo or .msh (gmsh 4) file whose physical surfaces are the zones and whose "
                   "physical curves (base, left, right, surface) and points name boundaries and "
                   "monitors; relative to the scene file's folder")
                  .to(path_member(&GeometrySpec::file)),
              tables("zones", kZone, 0, "material of each zone of the file (at least one)")
                  .to(&GeometrySpec::zones),
              schema::table("base", kBase, "the base wall").to(&GeometrySpec::base),
              schema::table("left", kSide, "the left side").to(&GeometrySpec::left),
              schema::table("right", kSide, "the right side").to(&GeometrySpec::right),
          },
      .discriminator = "source",
      .variants = {
          {.value = "rectangles", .doc = "the [[bodies]] and [[walls]] rectangles", .keys = {}},
          {.value = "section",
           .doc = "the parametric section of [geometry.section]",
           .keys = {{.key = "section"}, {.key = "base"}, {.key = "left"}, {.key = "right"}}},
          {.value = "file",
           .doc = "the zones, curves and points of a gmsh file",
           .keys = {{.key = "file"},
                    {.key = "zones"},
                    {.key = "base"},
                    {.key = "left"},
                    {.key = "right"}}},
      }};
  // [water]: pore pressure (docs/water.md); cross checks in check_water().
  static const Section kWaterPoint{
      .doc = "A vertex of the phreatic line, x increasing.",
      .entries = {
          real("x", kRequired, {}, "m", "x coordinate").to(&WaterPoint::x),
          real("y", kRequired, {}, "m", "y coordinate").to(&WaterPoint::y),
      }};
  static const Section kWater{
      .doc =
          "Water in the section: the pore pressure of every stage (drained: it keeps its "
          "static value while the soil moves), the saturated weight below the phreatic "
          "surface and the water's load on submerged faces. Absent: dry.",
      .entries = {
          choice("model", "none", names_of(kPoreModels),
                 "phreatic: hydrostatic below phreatic_line; seepage: steady seepage between "
                 "river_level and land_level (finite elements on the section)")
              .to(named(&WaterSpec::model, kPoreModels)),
          real("density", 1000.0, gt(0), "kg/m3", "water density; gamma_w = density |g|")
              .to(&WaterSpec::density),
          choice("river_side", "left", names_of(kRiverSides),
                 "side of the section the river is on (x below divide_x: left)")
              .to(named(&WaterSpec::river_side, kRiverSides)),
          real("divide_x", 0.0, {}, "m",
               "x dividing the river side from the land side (a section's crest centre is 0)")
              .to(&WaterSpec::divide_x),
          real_or_keyword("river_level", "none", {"none"}, {}, "m",
                          "elevation y of the river's surface; \"none\": no river")
              .to(keyword_or_number(&WaterSpec::river_level, "none")),
          real_or_keyword("land_level", "none", {"none"}, {}, "m",
                          "elevation y of the land-side water (table or pond); \"none\": none")
              .to(keyword_or_number(&WaterSpec::land_level, "none")),
          tables("phreatic_line", kWaterPoint, 0,
                 "the phreatic surface (model phreatic): at least 2 points, x increasing; "
                 "constant beyond its ends")
              .to(&WaterSpec::phreatic_line),
          boolean("slope_correction", false,
                  "phreatic: u = gamma_w (y_p - y) cos^2(theta), theta the line's local "
                  "inclination (equipotentials normal to the line); false: hydrostatic")
              .to(&WaterSpec::slope_correction),
          real_or_keyword("mesh_size", "auto", {"auto"}, gt(0), "m",
                          "element size of the seepage mesh; \"auto\": lattice.l0")
              .to(auto_or_number(&WaterSpec::mesh_size)),
          real("grid_spacing_ratio", 0.5, between(0, true, 4, false), "-",
               "spacing of the grid the pore pressure is sampled on, over l0")
              .to(&WaterSpec::grid_spacing_ratio),
          boolean("dissipation", false,
                  "the excess pore pressure of liquefiable sands flows through the saturated "
                  "drucker_prager soil by Darcy's law (c_v = k M / gamma_w, drained surfaces, "
                  "impervious base, sides and walls) in dynamic and settle stages; false: "
                  "undrained (docs/liquefaction.md, \"Dissipation\")")
              .to(&WaterSpec::dissipation),
      },
      .discriminator = "model",
      .variants = {
          {.value = "none", .doc = "dry", .keys = {{.key = "model"}}},
          {.value = "phreatic",
           .doc = "hydrostatic below a polyline",
           .keys = {{.key = "model"},
                    {.key = "density"},
                    {.key = "river_side"},
                    {.key = "divide_x"},
                    {.key = "river_level"},
                    {.key = "land_level"},
                    {.key = "phreatic_line"},
                    {.key = "slope_correction"},
                    {.key = "grid_spacing_ratio"},
                    {.key = "dissipation"}}},
          {.value = "seepage",
           .doc = "steady seepage between the two water levels",
           .keys = {{.key = "model"},
                    {.key = "density"},
                    {.key = "river_side"},
                    {.key = "divide_x"},
                    {.key = "river_level"},
                    {.key = "land_level"},
                    {.key = "mesh_size"},
                    {.key = "grid_spacing_ratio"},
                    {.key = "dissipation"}}},
      }};
  static const Section kRoot{
      .doc = "Keys outside any table.",
      .entries = {
          integer("format_version", kRequired, exactly(1), "", "version of this format")
              .set_gate()
              .to(&Scene::format_version),
          schema::table("meta", kMeta, "title and description").to_enclosing<Scene>(),
          schema::table("lattice", kLattice, "particle lattice").to(&Scene::lattice),
          schema::table("domain", kDomain, "simulation box").to(&Scene::domain),
          schema::table("physics", kPhysics, "body forces").to(&Scene::physics),
          schema::table("time", kTime, "time stepping").to(&Scene::time),
          schema::table("damping", kDamping, "Rayleigh damping").to(&Scene::damping),
          schema::table("geostatic", kGeostatic, "geostatic stage").to(&Scene::geostatic),
          tables("stages", kStage, 0, "stages of the run (geostatic, dynamic, settle)")
              .to(&Scene::stages),
          schema::table("output", kOutput, "results sampling").to(&Scene::output),
          table("contact", kContact, "DEM contact").to(&Scene::contact),
          tables("materials", kMaterial, 1, "materials").to(&Scene::materials),
          tables("bodies", kBody, 0,
                 "soil bodies; at least one unless [geometry] gives a section or a file")
              .to(&Scene::bodies),
          tables("walls", kWall, 0, "rigid moving walls").to(&Scene::walls),
          tables("monitors", kMonitor, 0, "history points").to(&Scene::monitors),
          schema::table("geometry", kGeometry, "embankment section or gmsh file")
              .to(&Scene::geometry),
          schema::table("criteria", kCriteria, "performance criteria (post-processing)")
              .to(&Scene::criteria),
          schema::table("water", kWater, "pore pressure; absent: dry").to(&Scene::water),
      }};
  return kRoot;
}

std::string format_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string wall_motion_path(std::size_t i) { return "walls[" + std::to_string(i) + "].motion"; }
constexpr const char* kBaseMotionPath = "geometry.base.motion";

/// "geostatic", "dynamic", "settle"; a type's second and later stages get "_2", "_3"...
void name_stages(std::vector<StageSpec>& stages) {
  std::array<int, 3> seen{};
  for (StageSpec& st : stages) {
    const int n = ++seen[static_cast<std::size_t>(st.type)];
    std::ostringstream name;
    name << name_of(st.type, kStageTypes);
    if (n > 1) name << '_' << n;
    st.name = name.str();
  }
}

/// A detached body touches the others by contact only.
void check_detached(const Scene& s, const schema::Resolved& r, const std::string& source) {
  if (s.contact.mode != ContactMode::kOff) return;
  for (std::size_t k = 0; k < s.bodies.size(); ++k) {
    if (!s.bodies[k].detached) continue;
    const std::string key = "bodies[" + std::to_string(k) + "].detached";
    throw InputError(source, r.line_of(key), key,
                     "a detached body touches the others by contact only: contact.mode must not "
                     "be \"off\"");
  }
}

/// Rolling resistance acts on the spins that contact.spin lets the contacts turn.
void check_contact(const Scene& s, const schema::Resolved& r, const std::string& source) {
  if (s.contact.rolling_friction > 0.0 && !s.contact.spin) {
    throw InputError(source, r.line_of("contact.rolling_friction"), "contact.rolling_friction",
                     "rolling resistance acts on the spins: it needs contact.spin = true");
  }
}

/// [[stages]] replaces the [geostatic] and time.duration sugar: not both.
void check_stages(const Scene& s, const schema::Resolved& r, const std::string& source) {
  if (s.stages.empty()) return;
  if (s.geostatic.enabled) {
    throw InputError(source, r.line_of("geostatic.enabled"), "geostatic.enabled",
                     "must be false with [[stages]]: put a stage with type = \"geostatic\" "
                     "(and its tolerances) in [[stages]] instead");
  }
  if (s.time.duration != 0.0) {
    throw InputError(source, r.line_of("time.duration"), "time.duration",
                     "must be 0 (or absent) with [[stages]]: each dynamic stage has its own "
                     "duration");
  }
}

Scene scene_from_tree(const json& t) {
  Scene s;
  schema::read_table(scene_schema(), t, s);
  name_stages(s.stages);
  return s;
}

// ---- Checks beyond the declarations -------------------------------------------------------------

struct RowProblem {
  std::size_t row;  ///< index of the offending row; rows.size() when too few rows
  std::string what;
};

/// The row checks shared by table files and tables built in code.
std::optional<RowProblem> check_table_rows(const std::vector<std::pair<double, double>>& rows) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto [t, v] = rows[i];
    if (!std::isfinite(t) || !std::isfinite(v)) {
      return RowProblem{
          i, "time and value must be finite, got " + format_number(t) + ", " + format_number(v)};
    }
    if (i > 0 && !(t > rows[i - 1].first)) {
      return RowProblem{i, "time " + format_number(t) +
                               " is not strictly increasing (previous row: " +
                               format_number(rows[i - 1].first) + ")"};
    }
  }
  if (rows.size() < 2) {
    return RowProblem{rows.size(), "expected at least 2 rows (time [s], value), found " +
                                       std::to_string(rows.size())};
  }
  return std::nullopt;
}

std::string_view trim(std::string_view s) {
  constexpr std::string_view kSpace = " \t\r\n\f\v";
  const auto first = s.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  return s.substr(first, s.find_last_not_of(kSpace) - first + 1);
}

/// Fields separated by one comma each (then trimmed) if the line has a comma, otherwise
/// by runs of whitespace.
std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  if (line.find(',') != std::string_view::npos) {
    std::size_t start = 0;
    while (true) {
      const auto comma = line.find(',', start);
      fields.push_back(trim(line.substr(start, comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return fields;
  }
  constexpr std::string_view kSpace = " \t\r\n\f\v";
  std::size_t pos = line.find_first_not_of(kSpace);
  while (pos != std::string_view::npos) {
    const auto end = line.find_first_of(kSpace, pos);
    fields.push_back(line.substr(pos, end - pos));
    pos = line.find_first_not_of(kSpace, end);
  }
  return fields;
}

std::optional<double> parse_number(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

/// Reads the (time, value) rows of a motion table file. `key` / `key_line` locate the
/// `file` key in the scene for a missing file; other errors name the table file's line.
std::vector<std::pair<double, double>> read_motion_table(const fs::path& file,
                                                         const std::string& scene_source,
                                                         int key_line, const std::string& key) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    throw InputError(scene_source, key_line, key, "table file not found: " + file.string());
  }
  if (!fs::is_regular_file(file, ec)) {
    throw InputError(scene_source, key_line, key,
                     "table file is not a regular file: " + file.string());
  }
  std::ifstream in(file);
  if (!in) throw InputError(scene_source, key_line, key, "cannot read table file " + file.string());

  std::vector<std::pair<double, double>> rows;
  std::vector<int> row_lines;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string_view text = trim(raw);
    if (text.empty() || text.front() == '#') continue;
    const auto fields = split_fields(text);
    if (fields.size() != 2) {
      throw InputError(file.string(), line, key,
                       "expected 2 columns (time [s], value) separated by whitespace or a "
                       "comma, got " +
                           std::to_string(fields.size()));
    }
    const auto t = parse_number(fields[0]);
    const auto v = parse_number(fields[1]);
    if (!t || !v) {
      throw InputError(file.string(), line, key,
                       std::string(t ? "value" : "time") + " is not a finite number: \"" +
                           std::string(t ? fields[1] : fields[0]) + "\"");
    }
    rows.emplace_back(*t, *v);
    row_lines.push_back(line);
  }
  if (const auto problem = check_table_rows(rows)) {
    throw InputError(file.string(), problem->row < row_lines.size() ? row_lines[problem->row] : 0,
                     key, problem->what);
  }
  return rows;
}

/// Normalises to unit length; a vector already of unit length up to rounding is kept as
/// is, so that a written and re-read scene compares equal.
void normalise(Vec2d& v) {
  const double n = std::hypot(v[0], v[1]);
  if (std::abs(n - 1.0) <= 4 * std::numeric_limits<double>::epsilon()) return;
  v[0] /= n;
  v[1] /= n;
}

/// The dilatancy angle cannot exceed the friction angle (0 <= psi <= phi).
void check_dilatancy(const Scene& s, const schema::Resolved& r, const std::string& source) {
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const MaterialSpec& m = s.materials[i];
    if (m.model != "drucker_prager" || m.dilatancy_angle <= m.friction_angle) continue;
    const std::string key = "materials[" + std::to_string(i) + "].psi";
    throw InputError(source, r.line_of(key), key,
                     "dilatancy angle " + std::to_string(m.dilatancy_angle) +
                         " deg exceeds the friction angle phi = " + std::to_string(m.friction_angle) +
                         " deg: expected 0 <= psi <= phi");
  }
}

/// Shear failure cuts bonds: a failure_strain needs cutting.
void check_failure_strain(const Scene& s, const schema::Resolved& r, const std::string& source) {
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const MaterialSpec& m = s.materials[i];
    if (m.failure_strain == 0.0 || m.cutting) continue;
    const std::string key = "materials[" + std::to_string(i) + "].failure_strain";
    throw InputError(source, r.line_of(key), key,
                     "failure_strain " + format_number(m.failure_strain) +
                         " with cutting = false: shear failure cuts bonds; expected cutting = "
                         "true or failure_strain = 0");
  }
}

/// [water]: a phreatic line of at least two points with x increasing; seepage needs a
/// section or file geometry (the mesh is the section's) and a water level; a saturated
/// density is at least the dry one.
void check_water(const Scene& s, const schema::Resolved& r, const std::string& source) {
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const MaterialSpec& m = s.materials[i];
    if (m.saturated_density == 0.0 || m.saturated_density >= m.density) continue;
    const std::string key = "materials[" + std::to_string(i) + "].saturated_density";
    throw InputError(source, r.line_of(key), key,
                     "saturated density " + format_number(m.saturated_density) +
                         " kg/m3 is below the density " + format_number(m.density) +
                         " kg/m3: expected 0 (the density) or at least the density");
  }
  for (std::size_t i = 0; i < s.materials.size(); ++i) {
    const MaterialSpec& m = s.materials[i];
    if (!m.liquefiable || m.n1_60 > 0.0) continue;
    const std::string key = "materials[" + std::to_string(i) + "].n1_60";
    throw InputError(source, r.line_of("materials[" + std::to_string(i) + "]"), key,
                     "a liquefiable material needs its SPT blow count (N1)60 > 0");
  }
  const WaterSpec& w = s.water;
  if (w.dissipation &&
      std::none_of(s.materials.begin(), s.materials.end(),
                   [](const MaterialSpec& m) { return m.liquefiable && m.model == "drucker_prager"; })) {
    throw InputError(source, r.line_of("water.dissipation"), "water.dissipation",
                     "dissipation of the excess pore pressure needs a liquefiable drucker_prager "
                     "material (liquefiable = true), which generates it");
  }
  if (w.dissipation && !(s.water_unit_weight() > 0.0)) {
    throw InputError(source, r.line_of("water.dissipation"), "water.dissipation",
                     "dissipation needs gravity (c_v = k M / gamma_w, gamma_w = rho_w |g|): "
                     "physics.gravity is zero");
  }
  if (w.model == PorePressureModel::kPhreatic) {
    const auto& line = w.phreatic_line;
    if (line.size() < 2) {
      throw InputError(source, r.line_of("water.phreatic_line"), "water.phreatic_line",
                       "model \"phreatic\" needs [[water.phreatic_line]] with at least 2 points, "
                       "got " + std::to_string(line.size()));
    }
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (line[i].x > line[i - 1].x) continue;
      const std::string key = "water.phreatic_line[" + std::to_string(i) + "].x";
      throw InputError(source, r.line_of(key), key,
                       "x = " + format_number(line[i].x) + " does not exceed the previous point's " +
                           format_number(line[i - 1].x) + ": expected x increasing");
    }
  }
  for (std::size_t i = 0; i < s.stages.size(); ++i) {
    const StageSpec& st = s.stages[i];
    if ((!st.river_level && !st.land_level) || w.model == PorePressureModel::kSeepage) continue;
    const std::string key =
        "stages[" + std::to_string(i) + "]." + (st.river_level ? "river_level" : "land_level");
    throw InputError(source, r.line_of(key), key,
                     "a stage's water level needs [water] model = \"seepage\" (the pore pressure "
                     "of the levels is their steady seepage)");
  }
  if (w.model == PorePressureModel::kSeepage) {
    if (s.geometry.source == GeometrySource::kRectangles) {
      throw InputError(source, r.line_of("water.model"), "water.model",
                       "model \"seepage\" is solved on the section's mesh: it needs [geometry] "
                       "source = \"section\" or \"file\" (a rectangles scene can use model "
                       "\"phreatic\")");
    }
    if (!w.river_level && !w.land_level) {
      throw InputError(source, r.line_of("water"), "water.river_level",
                       "model \"seepage\" needs a river_level or a land_level (both are "
                       "\"none\")");
    }
  }
}

/// A Maxwell cutoff close to f2 would change the damping inside the fitted band.
void check_damping_cutoff(const Scene& s, const schema::Resolved& r, const std::string& source) {
  const DampingSpec& d = s.damping;
  if (d.cutoff == 0.0 || d.cutoff >= 3.0 * d.f2) return;
  throw InputError(source, r.line_of("damping.cutoff"), "damping.cutoff",
                   "is " + std::to_string(d.cutoff) + " Hz: expected 0 (Rayleigh's dashpot) or at least 3 f2 = " +
                       std::to_string(3.0 * d.f2) + " Hz");
}

/// With damping and several moving walls, "relative to the moving wall" is ambiguous.
void check_reference_wall(const Scene& s, const schema::Resolved& r, const std::string& source) {
  if (!s.damping.reference_wall.empty() || !(s.damping.ratio > 0.0)) return;
  std::string moving;
  int count = 0;
  for (const WallSpec& w : s.walls) {
    if (w.motion.type == MotionType::kFixed) continue;
    moving += (count++ > 0 ? ", \"" : "\"") + w.name + "\"";
  }
  if (count <= 1) return;
  throw InputError(source, r.line_of("damping.reference_wall"), "damping.reference_wall",
                   "must name a wall because damping.ratio > 0 and several walls move (" + moving +
                       "): the mass-proportional damping needs the wall it is relative to");
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

bool is_wall_zone_name(const std::string& name) {
  for (const char* w : kWallZoneNames) {
    if (name == w) return true;
  }
  return false;
}

/// Zone names become zone_names of the lattice next to the wall zones base/left/right.
void check_zone_name(const std::string& name, const std::string& key, const schema::Resolved& r,
                     const std::string& source) {
  if (name.empty()) throw InputError(source, r.line_of(key), key, "expected a non-empty zone name");
  if (is_wall_zone_name(name)) {
    throw InputError(source, r.line_of(key), key,
                     quoted(name) +
                         " is the name of a section wall zone (base, left, right); choose "
                         "another zone name");
  }
}

bool berm_on(BermSide berm, BermSide side) { return berm == BermSide::kBoth || berm == side; }

void check_section(const SectionSpec& sec, const schema::Resolved& r, const std::string& source) {
  const std::string path = "geometry.section";
  for (std::size_t k = 0; k < sec.berms.size(); ++k) {
    const std::string key = path + ".berms[" + std::to_string(k) + "].height";
    if (!(sec.berms[k].height < sec.height)) {
      throw InputError(source, r.line_of(key), key,
                       "value " + format_number(sec.berms[k].height) +
                           " out of range: expected < geometry.section.height (= " +
                           format_number(sec.height) + "): a berm lies below the crest");
    }
    for (std::size_t m = 0; m < k; ++m) {
      for (const BermSide side : {BermSide::kLeft, BermSide::kRight}) {
        if (berm_on(sec.berms[k].side, side) && berm_on(sec.berms[m].side, side) &&
            sec.berms[k].height == sec.berms[m].height) {
          throw InputError(source, r.line_of(key), key,
                           std::string("berms[") + std::to_string(m) +
                               "] is at the same height on the " +
                               (side == BermSide::kLeft ? "left" : "right") +
                               " slope; merge them into one berm of the summed width");
        }
      }
    }
  }
  if (sec.foundation.empty()) {
    for (const char* side : {"margin_left", "margin_right"}) {
      const double margin = side[7] == 'l' ? sec.margin_left : sec.margin_right;
      if (margin > 0.0) {
        const std::string key = path + "." + side;
        throw InputError(source, r.line_of(key), key,
                         "must be 0 without [[geometry.section.foundation]] layers: there is no "
                         "ground beyond the toe (got " +
                             format_number(margin) + ")");
      }
    }
  }
  check_zone_name(sec.zone, path + ".zone", r, source);
  for (std::size_t k = 0; k < sec.foundation.size(); ++k) {
    const std::string key = path + ".foundation[" + std::to_string(k) + "].name";
    check_zone_name(sec.foundation[k].name, key, r, source);
    if (sec.foundation[k].name == sec.zone) {
      throw InputError(source, r.line_of(key), key,
                       "duplicate zone name " + quoted(sec.zone) +
                           ": already the name of the embankment (geometry.section.zone)");
    }
  }
}

/// The [geometry] checks that need more than one key. `r` locates keys for messages.
/// The domain's area over the area of one lattice site bounds the particle count: refused
/// above lattice.max_particles before anything is allocated.
void check_particle_count(const Scene& s, const schema::Resolved& r, const std::string& source) {
  const double l0 = s.lattice.l0;
  const double site = s.lattice.type == LatticeType::kHexagonal ? 0.5 * std::sqrt(3.0) * l0 * l0 : l0 * l0;
  const double sites = (s.domain.x_max - s.domain.x_min) * (s.domain.y_max - s.domain.y_min) / site;
  if (sites <= static_cast<double>(s.lattice.max_particles)) return;
  char count[32];
  std::snprintf(count, sizeof count, "%.3g", sites);
  throw InputError(source, r.line_of("lattice.l0"), "lattice.l0",
                   "value " + format_number(l0) + ": the domain [" + format_number(s.domain.x_min) +
                       ", " + format_number(s.domain.x_max) + "] x [" + format_number(s.domain.y_min) +
                       ", " + format_number(s.domain.y_max) + "] holds up to " + count +
                       " lattice sites at this spacing, more than lattice.max_particles = " +
                       std::to_string(s.lattice.max_particles) +
                       " (2.4 to 3.7 kB each); use a larger l0 or a smaller domain, or raise "
                       "lattice.max_particles if the machine has the memory");
}

/// The soil must start inside the domain (a particle outside it stops the run at its first
/// step), and a periodic domain's period must be a whole number of lattice spacings (else
/// the sites at one edge sit closer than l0 to the periodic images of those at the other).
void check_domain(const Scene& s, const schema::Resolved& r, const std::string& source) {
  const DomainSpec& d = s.domain;
  for (std::size_t k = 0; k < s.bodies.size(); ++k) {
    const BodySpec& b = s.bodies[k];
    const std::string at = "bodies[" + std::to_string(k) + "].";
    const auto outside = [&](const char* key, double value, const char* edge, double limit) {
      throw InputError(source, r.line_of(at + key), at + key,
                       "value " + format_number(value) + " lies outside the domain (" + edge + " " +
                           format_number(limit) + "): the body must lie inside [" +
                           format_number(d.x_min) + ", " + format_number(d.x_max) + "] x [" +
                           format_number(d.y_min) + ", " + format_number(d.y_max) + "]");
    };
    if (b.x_min < d.x_min) outside("x_min", b.x_min, "domain.x_min", d.x_min);
    if (b.x_max > d.x_max) outside("x_max", b.x_max, "domain.x_max", d.x_max);
    if (b.y_min < d.y_min) outside("y_min", b.y_min, "domain.y_min", d.y_min);
    if (b.y_max > d.y_max) outside("y_max", b.y_max, "domain.y_max", d.y_max);
  }
  if (!d.periodic_x) return;
  const double l0 = s.lattice.l0;
  const double period = d.x_max - d.x_min;
  const double n = std::round(period / l0);
  if (n >= 1.0 && std::abs(period - n * l0) <= 1e-9 * period) return;
  throw InputError(source, r.line_of("domain.x_max"), "domain.x_max",
                   "value " + format_number(d.x_max) +
                       ": with periodic_x the period x_max - x_min = " + format_number(period) +
                       " m must be a whole number of lattice spacings l0 = " + format_number(l0) +
                       " m (the sites at one edge would sit closer than l0 to the "
                       "periodic images of the other's); for example x_max = " +
                       format_number(d.x_min + std::max(n, 1.0) * l0));
}

void check_geometry(const Scene& s, const schema::Resolved& r, const std::string& source) {
  const GeometrySpec& g = s.geometry;
  const std::string source_name = name_of(g.source, kGeometrySources);
  if (g.source == GeometrySource::kRectangles) {
    if (s.bodies.empty()) {
      throw InputError(source, r.line_of("bodies"), "bodies",
                       "expected at least 1 [[bodies]] entry, found 0 (or a [geometry] with "
                       "source = \"section\" or \"file\")");
    }
    return;
  }
  if (!s.bodies.empty()) {
    throw InputError(source, r.line_of("bodies[0]"), "bodies",
                     "[[bodies]] cannot be combined with geometry.source = " +
                         quoted(source_name) + ": the soil comes from the section's zones");
  }
  for (const auto& [side, other, name] :
       {std::tuple{&g.left, &g.right, "left"}, std::tuple{&g.right, &g.left, "right"}}) {
    const std::string key = std::string("geometry.") + name + ".type";
    if (side->type == SideBoundary::kFreeField && other->type != SideBoundary::kFreeField) {
      const std::string other_key =
          std::string("geometry.") + (side == &g.left ? "right" : "left") + ".type";
      throw InputError(source, r.line_of(other_key), other_key,
                       "must be \"free_field\" too because " + key +
                           " = \"free_field\": the tied side columns join both sides");
    }
    if (side->type == SideBoundary::kPeriodic && other->type != SideBoundary::kPeriodic) {
      const std::string other_key =
          std::string("geometry.") + (side == &g.left ? "right" : "left") + ".type";
      throw InputError(source, r.line_of(other_key), other_key,
                       "must be \"periodic\" too because " + key +
                           " = \"periodic\": a periodic boundary joins both sides");
    }
  }
  const bool periodic = g.left.type == SideBoundary::kPeriodic;
  if (periodic && !s.domain.periodic_x) {
    throw InputError(source, r.line_of("domain.periodic_x"), "domain.periodic_x",
                     "must be true because the section's sides are \"periodic\" (the "
                     "domain's x extent is then the period)");
  }
  if (!periodic && s.domain.periodic_x) {
    throw InputError(source, r.line_of("geometry.left.type"), "geometry.left.type",
                     "must be \"periodic\" (and geometry.right.type too) because "
                     "domain.periodic_x = true");
  }
  if (g.source == GeometrySource::kSection) {
    check_section(g.section, r, source);
    return;
  }
  const std::string ext = g.file.extension().string();
  if (ext != ".geo" && ext != ".geo_unrolled" && ext != ".msh") {
    throw InputError(source, r.line_of("geometry.file"), "geometry.file",
                     "expected a gmsh .geo, .geo_unrolled or .msh file, got " +
                         quoted(g.file.string()));
  }
  if (g.zones.empty()) {
    throw InputError(source, r.line_of("geometry.zones"), "geometry.zones",
                     "expected at least 1 [[geometry.zones]] entry for source = \"file\" (one "
                     "per physical surface of the file, with its material), found 0");
  }
  for (std::size_t k = 0; k < g.zones.size(); ++k) {
    check_zone_name(g.zones[k].name, "geometry.zones[" + std::to_string(k) + "].name", r, source);
  }
}

constexpr const char* kMarkdownIntro =
    "This file is generated by `embank scene schema --markdown` from the schema declared in\n"
    "`core/src/scene.cpp`; do not edit it by hand (a unit test fails when it is stale).\n"
    "\n"
    "A scene is a TOML file describing one run. Units are SI (m, s, kg/m3, Pa, Hz, m/s2;\n"
    "`-` is dimensionless; angles are in degrees). Integers are accepted where floats are\n"
    "expected. A key that is not listed, a value of the wrong type or out of its allowed\n"
    "range, and a missing required key are errors; each message names the file, the line,\n"
    "the full key path (e.g. `materials[1].nu`, `walls[0].motion.frequency`) and what was\n"
    "expected. `embank` exits with code 2 on such errors.\n"
    "\n"
    "Checks across keys: names are unique within `[[materials]]`, `[[bodies]]`, `[[walls]]`\n"
    "and `[[monitors]]`; `material` must name a `[[materials]]` entry; rectangles and the\n"
    "domain need `x_max > x_min` and `y_max > y_min`; `damping.reference_wall` must be set\n"
    "when `damping.ratio > 0` and more than one wall has a motion other than `fixed`.\n"
    "\n"
    "`[geometry]` (docs/geometry.md): with `source = \"rectangles\"` (the default) there must\n"
    "be at least one `[[bodies]]` entry; with `\"section\"` or `\"file\"` there must be none.\n"
    "Berms lie below the crest, at most one per height on each slope; margins need a\n"
    "foundation layer; zone names (`section.zone`, foundation layer names, `[[geometry.zones]]`)\n"
    "are unique and are not `base`, `left` or `right`; `file` is a `.geo`, `.geo_unrolled` or\n"
    "`.msh` file that exists and needs at least one `[[geometry.zones]]` entry. A side\n"
    "`periodic` needs the other side `periodic` and `domain.periodic_x = true` (and\n"
    "`domain.periodic_x` needs periodic sides); `free_field` needs the other side\n"
    "`free_field` (docs/boundaries.md). What needs the section itself (its zones, curves,\n"
    "points and lattice) is\n"
    "checked when the lattice is built (`embank section`).\n"
    "\n"
    "A motion `table` file holds two numeric columns, time [s] and value (in the unit of\n"
    "`quantity`), separated by whitespace or a comma. Blank lines and lines starting with\n"
    "`#` are skipped; times must increase strictly and there must be at least 2 rows.\n"
    "\n"
    "A motion `record` names an accelerogram read by the readers of `embank record`\n"
    "(docs/seismic-records.md); the file must exist when the scene is read. It is processed\n"
    "(`processing`, the step grammar of `embank record process`), scaled to `pga_g` and\n"
    "integrated when the walls are built; a processed record whose final velocity exceeds 1 %\n"
    "of its PGV is refused (exit code 2, naming the file and both numbers) unless\n"
    "`allow_drift = true`. A motion `synthetic` is the seeded Kanai-Tajimi record of `embank\n"
    "record synth`. Both prescribe the acceleration.\n"
    "\n"
    "Stages: without `[[stages]]` a run is the `[geostatic]` stage (when `enabled`) then a\n"
    "dynamic stage of `time.duration` (the older form, kept as shorthand: the two tables are\n"
    "exactly a geostatic and a dynamic stage). With `[[stages]]`, `geostatic.enabled` must be\n"
    "false and `time.duration` 0; `time.dt` and `time.courant` set the step of every stage.\n"
    "A `detached` body needs contact (`contact.mode` not `off`).\n";

}  // namespace

std::vector<StageSpec> Scene::run_stages() const {
  if (!stages.empty()) return stages;
  std::vector<StageSpec> out;
  if (geostatic.enabled) {
    StageSpec g;
    g.type = StageType::kGeostatic;
    g.local_damping = geostatic.local_damping;
    g.force_tolerance = geostatic.force_tolerance;
    g.kinetic_tolerance = geostatic.kinetic_tolerance;
    g.max_steps = geostatic.max_steps;
    out.push_back(g);
  }
  StageSpec d;
  d.type = StageType::kDynamic;
  d.duration = time.duration;
  out.push_back(d);
  name_stages(out);
  return out;
}

std::optional<double> WaterSpec::level_at(double x) const {
  const bool left = x < divide_x;
  const bool river = (river_side == RiverSide::kLeft) == left;
  return river ? river_level : land_level;
}

double PoreGrid::value(double x, double y) const {
  if (empty()) return 0.0;
  const double fx = (wrap(x) - x0) / spacing, fy = (y - y0) / spacing;
  if (!(fx >= 0.0 && fy >= 0.0 && fx <= nx - 1 && fy <= ny - 1)) return 0.0;
  const int i = std::min(static_cast<int>(fx), nx - 2), j = std::min(static_cast<int>(fy), ny - 2);
  const double a = fx - i, b = fy - j;
  const double* r0 = &u[static_cast<std::size_t>(j) * nx + i];
  const double* r1 = r0 + nx;
  return (1 - b) * ((1 - a) * r0[0] + a * r0[1]) + b * ((1 - a) * r1[0] + a * r1[1]);
}

Vec2d PoreGrid::gradient(double x, double y) const {
  if (empty()) return {0.0, 0.0};
  const double fx = (wrap(x) - x0) / spacing, fy = (y - y0) / spacing;
  if (!(fx >= 0.0 && fy >= 0.0 && fx <= nx - 1 && fy <= ny - 1)) return {0.0, 0.0};
  const int i = std::min(static_cast<int>(fx), nx - 2), j = std::min(static_cast<int>(fy), ny - 2);
  const double a = fx - i, b = fy - j;
  const double* r0 = &u[static_cast<std::size_t>(j) * nx + i];
  const double* r1 = r0 + nx;
  return {((1 - b) * (r0[1] - r0[0]) + b * (r1[1] - r1[0])) / spacing,
          ((1 - a) * (r1[0] - r0[0]) + a * (r1[1] - r0[1])) / spacing};
}

int Scene::material_index(const std::string& name) const {
  for (std::size_t i = 0; i < materials.size(); ++i) {
    if (materials[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Scene load_scene(const std::filesystem::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    throw InputError(file.string(), 0, "",
                     "file not found: " + fs::absolute(file, ec).lexically_normal().string());
  }
  if (fs::is_directory(file, ec)) {
    throw InputError(file.string(), 0, "", "is a directory, expected a scene file");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), 0, "", "cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), file.string(), file.parent_path());
}

Scene parse_scene(const std::string& text, const std::string& source_name,
                  const std::filesystem::path& base_dir) {
  const schema::Resolved resolved = schema::validate_toml_text(text, source_name, scene_schema());
  Scene scene = scene_from_tree(resolved.value);
  scene.source = source_name;
  const auto load_motion = [&](MotionSpec& m, const std::string& path) {
    normalise(m.direction);
    if (m.type != MotionType::kTable && m.type != MotionType::kRecord) return;
    const std::string key = path + ".file";
    std::error_code ec;
    fs::path file = m.file.is_relative() ? base_dir / m.file : m.file;
    m.file = fs::absolute(file, ec).lexically_normal();
    if (m.type == MotionType::kRecord) {
      // Read and processed by the seismic readers when the walls are built; here only
      // its existence, so that a missing file fails with the scene's line.
      if (!fs::is_regular_file(m.file, ec)) {
        throw InputError(source_name, resolved.line_of(key), key,
                         "record file not found: " + m.file.string());
      }
      return;
    }
    m.table = read_motion_table(m.file, source_name, resolved.line_of(key), key);
  };
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    load_motion(scene.walls[i].motion, wall_motion_path(i));
  }
  GeometrySpec& g = scene.geometry;
  if (g.source != GeometrySource::kRectangles) load_motion(g.base.motion, kBaseMotionPath);
  if (g.source == GeometrySource::kFile) {
    std::error_code ec;
    const fs::path file = g.file.is_relative() ? base_dir / g.file : g.file;
    g.file = fs::absolute(file, ec).lexically_normal();
    if (!fs::is_regular_file(g.file, ec)) {
      throw InputError(source_name, resolved.line_of("geometry.file"), "geometry.file",
                       "gmsh file not found: " + g.file.string());
    }
  }
  check_reference_wall(scene, resolved, source_name);
  check_damping_cutoff(scene, resolved, source_name);
  check_dilatancy(scene, resolved, source_name);
  check_failure_strain(scene, resolved, source_name);
  check_water(scene, resolved, source_name);
  check_particle_count(scene, resolved, source_name);
  check_domain(scene, resolved, source_name);
  check_geometry(scene, resolved, source_name);
  check_stages(scene, resolved, source_name);
  check_detached(scene, resolved, source_name);
  check_contact(scene, resolved, source_name);
  return scene;
}

void validate_scene(const Scene& scene) {
  const std::string source = scene.source.string();
  const schema::Resolved resolved =
      schema::validate_tree(scene_to_json(scene), source, scene_schema());
  const auto check_rows = [&](const MotionSpec& m, const std::string& path) {
    if (m.type != MotionType::kTable) return;
    if (const auto problem = check_table_rows(m.table)) {
      std::string key = path + ".table";
      if (problem->row < m.table.size()) key += "[" + std::to_string(problem->row) + "]";
      throw InputError(source, 0, key, problem->what);
    }
  };
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    check_rows(scene.walls[i].motion, wall_motion_path(i));
  }
  if (scene.geometry.source != GeometrySource::kRectangles) {
    check_rows(scene.geometry.base.motion, kBaseMotionPath);
  }
  check_reference_wall(scene, resolved, source);
  check_damping_cutoff(scene, resolved, source);
  check_dilatancy(scene, resolved, source);
  check_failure_strain(scene, resolved, source);
  check_water(scene, resolved, source);
  check_particle_count(scene, resolved, source);
  check_domain(scene, resolved, source);
  check_geometry(scene, resolved, source);
  check_stages(scene, resolved, source);
  check_detached(scene, resolved, source);
  check_contact(scene, resolved, source);
}

nlohmann::json scene_to_json(const Scene& s) { return schema::write_table(scene_schema(), s); }

std::string scene_to_toml(const Scene& scene) {
  return "# embank scene, resolved: every default filled in\n" +
         schema::to_toml_text(scene_to_json(scene));
}

std::string scene_schema_text() {
  return schema::describe_text(scene_schema(),
                               "embank scene file format (format_version = 1). Units are SI; "
                               "angles in degrees; \"-\" is dimensionless.");
}

std::string scene_schema_markdown() {
  return schema::describe_markdown(scene_schema(), "Scene file format (format_version = 1)",
                                   kMarkdownIntro);
}

nlohmann::json scene_schema_json() {
  json j = schema::describe_json(scene_schema());
  j["format_version"] = 1;
  return j;
}

}  // namespace embank
