#include "embank/seismic/base_motion.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/io.h"
#include "embank/seismic/processing.h"
#include "embank/seismic/synth.h"

namespace embank::seismic {
namespace {

std::vector<std::string> split_steps(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string s;
  while (in >> s) out.push_back(s);
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

}  // namespace

Record motion_record(const MotionSpec& m, const std::string& scene_source, const std::string& key) {
  if (m.type == MotionType::kSynthetic) {
    SynthOptions o;
    o.duration_s = m.duration;
    o.pga_g = m.pga_g;
    o.seed = static_cast<std::uint64_t>(m.seed);
    o.wg = 2.0 * std::numbers::pi * m.ground_frequency;
    o.zg = m.ground_damping;
    try {
      validate(o);
    } catch (const InputError& e) {
      throw InputError(scene_source, 0, key, "synthetic motion: " + e.detail());
    }
    return synthesize(o);
  }
  if (m.type != MotionType::kRecord) {
    throw InputError(scene_source, 0, key, "expected a motion of type record or synthetic");
  }
  ReadOptions ro;
  ro.format = m.format == "auto" ? std::string() : m.format;
  ro.component = m.component;
  if (!m.unit.empty()) ro.unit = parse_unit(m.unit, key + ".unit");
  const auto steps = [&] {
    try {
      return parse_pipeline(split_steps(m.processing));
    } catch (const InputError& e) {
      throw InputError(scene_source, 0, key + ".processing", e.detail());
    }
  }();
  Record rec = apply_pipeline(read_record(m.file, ro), steps);
  require_acceleration(rec, "record motion");
  if (m.pga_g > 0.0) rec = scale_to_pga(rec, m.pga_g);
  const Integrated in = integrate(rec);
  double peak_v = 0.0;
  for (double v : in.velocity) peak_v = std::max(peak_v, std::abs(v));
  const double drift = std::abs(in.final_velocity());
  if (!m.allow_drift && drift > 0.01 * peak_v) {
    throw InputError(
        m.file.string(), 0, key,
        "after processing (" + (m.processing.empty() ? std::string("none") : m.processing) +
            ") the record's final velocity is " + num(100.0 * in.final_velocity()) + " cm/s, " +
            num(100.0 * drift / std::max(peak_v, 1e-300)) + " % of its PGV " + num(100.0 * peak_v) +
            " cm/s (limit 1 %): the base would keep drifting; add a baseline step (e.g. "
            "baseline:3:disp) or band-pass with :keep, or set " + key + ".allow_drift = true");
  }
  return rec;
}

BaseMotionInfo resolve_motion(MotionSpec& m, const std::string& scene_source, const std::string& key) {
  BaseMotionInfo info;
  if (!needs_resolution(m)) return info;
  const Record rec = motion_record(m, scene_source, key);
  m.table.clear();
  m.table.reserve(rec.size());
  for (std::size_t k = 0; k < rec.size(); ++k) {
    m.table.emplace_back(m.t0 + rec.dt * static_cast<double>(k), rec.accel[k]);
  }
  m.quantity = MotionQuantity::kAcceleration;
  const Integrated in = integrate(rec);
  info.description = m.type == MotionType::kSynthetic
                         ? "synthetic Kanai-Tajimi (seed " + std::to_string(m.seed) + ")"
                         : "record " + m.file.string() + " (" + rec.meta.format +
                               (rec.meta.component.empty() ? "" : ", " + rec.meta.component) + ")";
  info.dt_s = rec.dt;
  info.duration_s = rec.duration();
  info.pga_mps2 = pga(rec);
  for (double v : in.velocity) info.pgv_mps = std::max(info.pgv_mps, std::abs(v));
  for (double d : in.displacement) info.pgd_m = std::max(info.pgd_m, std::abs(d));
  info.final_velocity_mps = in.final_velocity();
  info.final_displacement_m = in.final_displacement();
  info.processing = rec.meta.processing;
  return info;
}

std::string motion_key(const Scene& scene, std::size_t k) {
  const bool section_base =
      scene.geometry.source != GeometrySource::kRectangles && scene.walls.at(k).name == "base";
  return section_base ? "geometry.base.motion" : "walls[" + std::to_string(k) + "].motion";
}

std::vector<ResolvedMotion> resolve_motions(Scene& scene) {
  std::vector<ResolvedMotion> out;
  for (std::size_t k = 0; k < scene.walls.size(); ++k) {
    MotionSpec& m = scene.walls[k].motion;
    if (!needs_resolution(m) || !m.table.empty()) continue;
    ResolvedMotion r;
    r.wall = k;
    r.name = scene.walls[k].name;
    r.key = motion_key(scene, k);
    r.info = resolve_motion(m, scene.source.string(), r.key);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace embank::seismic
