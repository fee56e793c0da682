#pragma once
// Scene motions built from records: the `record` and `synthetic` motion types of the scene
// (core/scene.h MotionSpec) turned into the acceleration rows the solver's wall driver
// interpolates. Implemented in seismic/src/base_motion.cpp. The solver reads no files:
// whoever builds a solver::Simulation calls resolve_motions on the scene it runs first
// (`embank run` also reports the figures in summary.json).

#include <string>
#include <vector>

#include "embank/core/scene.h"
#include "embank/seismic/record.h"

namespace embank::seismic {

/// What was built, for reports.
struct BaseMotionInfo {
  std::string description;       ///< "record FILE (format, component)" or "synthetic (seed N)"
  double dt_s = 0.0;             ///< sample interval of the record
  double duration_s = 0.0;       ///< of the processed record (delay not included)
  double pga_mps2 = 0.0;         ///< after processing and scaling
  double pgv_mps = 0.0;          ///< max |v| of the trapezoidal integral from rest
  double pgd_m = 0.0;
  double final_velocity_mps = 0.0;      ///< drift of the processed record
  double final_displacement_m = 0.0;
  std::vector<std::string> processing;  ///< one line per step, as the pipeline logs it
};

/// The acceleration record a `record` or `synthetic` motion prescribes, processed and
/// scaled (the delay t0 not applied). Throws InputError naming `scene_source`, `key` (the
/// motion's key path) and the record file: unreadable record, bad processing step, a
/// processed record whose final velocity exceeds 1 % of its PGV without allow_drift (the
/// message gives both numbers), a synthetic motion with options out of range.
Record motion_record(const MotionSpec& m, const std::string& scene_source, const std::string& key);

/// Fills m.table with the (t0 + k dt, a_k) rows of motion_record (quantity acceleration)
/// and returns its figures. Motions of other types are left alone (info empty).
BaseMotionInfo resolve_motion(MotionSpec& m, const std::string& scene_source, const std::string& key);

/// True for the motion types resolve_motion fills in.
inline bool needs_resolution(const MotionSpec& m) {
  return m.type == MotionType::kRecord || m.type == MotionType::kSynthetic;
}

/// The key path of wall k's motion in the scene file, for messages: "walls[k].motion", or
/// "geometry.base.motion" for the base wall that a section or file geometry adds.
std::string motion_key(const Scene& scene, std::size_t k);

/// A wall motion that resolve_motions filled in.
struct ResolvedMotion {
  std::size_t wall = 0;  ///< index into scene.walls
  std::string name;      ///< the wall's name
  std::string key;       ///< motion_key of the wall
  BaseMotionInfo info;
};

/// Resolves every record and synthetic wall motion of `scene` in place (resolve_motion,
/// under motion_key), in wall order, and returns what it resolved. `scene` is the scene
/// the solver runs: for a section or file geometry the one geometry::build_scene returns,
/// which holds the base wall. Motions whose rows are already filled are left alone, so a
/// second call reads nothing. Throws what resolve_motion throws.
std::vector<ResolvedMotion> resolve_motions(Scene& scene);

}  // namespace embank::seismic
