#pragma once
// Scene motions built from records: the `record` and `synthetic` motion types of the scene
// (core/scene.h MotionSpec) turned into the acceleration rows the solver's wall driver
// interpolates. Implemented in seismic/src/base_motion.cpp; the solver calls it when it
// builds its walls, `embank run` also to report the motion in summary.json.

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

}  // namespace embank::seismic
