#include "section_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "embank/core/json_text.h"
#include "embank/core/version.h"
#include "embank/geometry/build.h"
#include "embank/geometry/lattice.h"
#include "embank/postproc/results_writer.h"
#include "output_dir.h"

namespace embank::app {

using namespace geometry;

namespace {

const char* source_name(GeometrySource s) {
  switch (s) {
    case GeometrySource::kRectangles:
      return "rectangles";
    case GeometrySource::kSection:
      return "section";
    case GeometrySource::kFile:
      return "file";
  }
  return "";
}

/// Writes the lattice as a results file with one snapshot of the initial positions.
void write_lattice(const Scene& scene, const ParticleLattice& lat, const std::filesystem::path& h5,
                   std::filesystem::path& xdmf) {
  postproc::RunHeader h;
  h.code_version = git_describe();
  h.scene_toml = scene_to_toml(scene);
  h.scene_json = embank::json_text(scene_to_json(scene), 2);
  for (const MaterialSpec& m : scene.materials) h.material_names.push_back(m.name);
  h.zone_names = lat.zone_names;
  const std::size_t n = lat.size();
  h.kind = lat.kind;
  h.material = lat.material;
  h.zone = lat.zone;
  h.x0.reserve(2 * n);
  for (const Vec2d& p : lat.position) {
    h.x0.push_back(p[0]);
    h.x0.push_back(p[1]);
  }
  h.volume.assign(n, lat.site_area);
  h.mass.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    h.mass[k] = scene.materials[static_cast<std::size_t>(lat.material[k])].density * lat.site_area;
  }
  postproc::ResultsWriter writer(h5, h);
  postproc::Snapshot s;
  s.time = 0.0;
  s.step = 0;
  s.stage = "section";
  s.count = n;
  s.position = h.x0.data();
  writer.write_snapshot(s);
  writer.set_attribute("status", "completed");
  xdmf = writer.xdmf_path();
  writer.close();
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

}  // namespace

nlohmann::json section_command(const Scene& scene, const SectionOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  make_output_dir(options.out_dir);
  BuildOptions build;
  if (options.write_model && scene.geometry.source != GeometrySource::kRectangles) {
    build.model_files = {options.out_dir / "section.geo_unrolled", options.out_dir / "section.msh"};
  }
  const BuiltScene built = build_scene(scene, build);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::filesystem::path h5 = options.out_dir / "section.h5";
  std::filesystem::path xdmf;
  write_lattice(scene, built.lattice, h5, xdmf);

  const ParticleLattice& lat = built.lattice;
  std::size_t soil = 0;
  for (const std::int32_t k : lat.kind) soil += k == 0 ? 1 : 0;
  nlohmann::json j;
  j["scene"] = scene.source.string();
  j["source"] = source_name(scene.geometry.source);
  j["lattice"] = lat.type == LatticeType::kHexagonal ? "hexagonal" : "square";
  j["l0"] = lat.l0;
  j["re"] = scene.lattice.re_ratio * lat.l0;
  j["particles"] = lat.size();
  j["soil_particles"] = soil;
  j["wall_particles"] = lat.size() - soil;
  j["zone_names"] = lat.zone_names;
  j["zones"] = nlohmann::json::object();
  for (const ZoneReport& z : built.report.zones) {
    j["zones"][z.name] = {{"material", scene.materials[static_cast<std::size_t>(z.material)].name},
                          {"particles", z.particles},
                          {"area_m2", z.area},
                          {"area_error", z.area_error}};
  }
  // Zones off by more than 1 %: horizontal edges that fall between rows (docs/geometry.md).
  j["warnings"] = nlohmann::json::array();
  for (const ZoneReport& z : built.report.zones) {
    if (std::abs(z.area_error) <= 0.01) continue;
    j["warnings"].push_back(
        "zone \"" + z.name + "\": area error " + fmt("%+.2f", 100.0 * z.area_error) +
        " % (over 1 %): its horizontal edges fall between lattice rows; "
        "choose l0 so that its thickness is near a whole number of rows "
        "(row spacing " +
        fmt("%.4g", row_spacing(lat.type, lat.l0)) + " m) or refine l0 (docs/geometry.md, Area)");
  }
  j["walls"] = nlohmann::json::object();
  for (const WallReport& w : built.report.walls) {
    j["walls"][w.name] = {{"wall", w.wall}, {"particles", w.particles}};
  }
  j["monitors"] = nlohmann::json::object();
  for (const MonitorReport& m : built.report.monitors) {
    j["monitors"][m.name] = {{"x", m.requested[0]},         {"y", m.requested[1]},
                             {"particle", m.particle},      {"x_particle", m.position[0]},
                             {"y_particle", m.position[1]}, {"snap_distance_m", m.snap_distance}};
  }
  j["anchor"] = built.report.anchor;
  j["bounds"] = built.report.particle_bounds;
  j["results"] = h5.string();
  j["xdmf"] = xdmf.string();
  j["model_files"] = nlohmann::json::array();
  for (const auto& f : build.model_files) j["model_files"].push_back(f.string());
  j["build_s"] = build_s;
  return j;
}

std::string section_text(const nlohmann::json& r) {
  std::string out = "embank section: " + r["scene"].get<std::string>() + " (" +
                    r["source"].get<std::string>() + ", " + r["lattice"].get<std::string>() +
                    " lattice, l0 = " + fmt("%g", r["l0"].get<double>()) +
                    " m, re = " + fmt("%g", r["re"].get<double>()) + " m)\n";
  out += "zones:\n";
  for (const auto& zone_name : r["zone_names"]) {
    const std::string name = zone_name.get<std::string>();
    if (!r["zones"].contains(name)) continue;
    const nlohmann::json& z = r["zones"][name];
    char line[256];
    std::snprintf(line, sizeof(line),
                  "  %-14s %-12s %9zu particles %12.4f m2  area error %+.3f %%\n", name.c_str(),
                  z["material"].get<std::string>().c_str(), z["particles"].get<std::size_t>(),
                  z["area_m2"].get<double>(), 100.0 * z["area_error"].get<double>());
    out += line;
  }
  out += "walls:\n";
  for (const auto& zone_name : r["zone_names"]) {
    const std::string name = zone_name.get<std::string>();
    if (!r["walls"].contains(name)) continue;
    const nlohmann::json& w = r["walls"][name];
    char line[256];
    std::snprintf(line, sizeof(line), "  %-14s %9zu particles (wall %d)\n", name.c_str(),
                  w["particles"].get<std::size_t>(), w["wall"].get<int>());
    out += line;
  }
  out += "monitors:\n";
  for (const auto& [name, m] : r["monitors"].items()) {
    char line[256];
    std::snprintf(line, sizeof(line), "  %-14s (%g, %g) -> particle %zu at (%g, %g), %.4g m away\n",
                  name.c_str(), m["x"].get<double>(), m["y"].get<double>(),
                  m["particle"].get<std::size_t>(), m["x_particle"].get<double>(),
                  m["y_particle"].get<double>(), m["snap_distance_m"].get<double>());
    out += line;
  }
  char line[512];
  std::snprintf(line, sizeof(line), "%zu particles (%zu soil, %zu wall); lattice in %s (%s)\n",
                r["particles"].get<std::size_t>(), r["soil_particles"].get<std::size_t>(),
                r["wall_particles"].get<std::size_t>(), r["results"].get<std::string>().c_str(),
                r["xdmf"].get<std::string>().c_str());
  out += line;
  for (const auto& w : r["warnings"]) out += "warning: " + w.get<std::string>() + "\n";
  if (!r["model_files"].empty()) {
    out += "gmsh model:";
    for (const auto& f : r["model_files"]) out += " " + f.get<std::string>();
    out += "\n";
  }
  return out;
}

}  // namespace embank::app
