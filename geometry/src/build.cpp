#include "embank/geometry/build.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "embank/core/error.h"
#include "embank/geometry/gmsh_model.h"
#include "embank/geometry/section.h"

namespace embank::geometry {
namespace {

constexpr const char* kBoundaryGroups[] = {"base", "left", "right", "surface"};

std::string in_quotes(const std::string& s) { return "\"" + s + "\""; }

std::string in_quotes_list(const std::vector<std::string>& names) {
  if (names.empty()) return "(none)";
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + in_quotes(n);
  return out;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

/// What the model has, for messages: its physical surfaces, curves and points.
std::string model_names(const SectionModel& m) {
  std::vector<std::string> curves, points;
  for (const auto& [name, segs] : m.curves) curves.push_back(name);
  for (const NamedPoint& p : m.points) points.push_back(p.name);
  return "the file has physical surfaces " + in_quotes_list(m.zone_names) + ", curves " +
         in_quotes_list(curves) + ", points " + in_quotes_list(points);
}

/// Sides with wall particles (or periodic images) are built along their curves; the
/// others (free, roller, dashpot, free_field) act on the outermost soil particles.
bool needs_curves(SideBoundary type) {
  return type == SideBoundary::kFixed || type == SideBoundary::kBase || type == SideBoundary::kPeriodic;
}

std::string side_name(SideBoundary type) {
  switch (type) {
    case SideBoundary::kFree:
      return "free";
    case SideBoundary::kFixed:
      return "fixed";
    case SideBoundary::kBase:
      return "base";
    case SideBoundary::kPeriodic:
      return "periodic";
    case SideBoundary::kRoller:
      return "roller";
    case SideBoundary::kDashpot:
      return "dashpot";
    case SideBoundary::kFreeField:
      return "free_field";
  }
  return "";
}

/// The scene's expectations of the model's physical names; throws listing both sides.
void check_names(const SectionModel& m, const GeometrySpec& g,
                 const std::vector<std::string>& expected_zones) {
  const auto fail = [&](const std::string& what) {
    throw InputError(m.origin, 0, m.origin_key, what);
  };
  std::vector<std::string> missing, unknown;
  for (const std::string& z : expected_zones) {
    if (std::find(m.zone_names.begin(), m.zone_names.end(), z) == m.zone_names.end()) {
      missing.push_back(z);
    }
  }
  for (const std::string& z : m.zone_names) {
    if (std::find(expected_zones.begin(), expected_zones.end(), z) == expected_zones.end()) {
      unknown.push_back(z);
    }
  }
  if (!missing.empty() || !unknown.empty()) {
    fail("the physical surfaces do not match the scene's zones: " + model_names(m) +
         "; the scene expects surfaces " + in_quotes_list(expected_zones) +
         " ([[geometry.zones]]); missing from the file: " + in_quotes_list(missing) +
         "; not in the scene: " + in_quotes_list(unknown));
  }
  std::vector<std::string> expected_curves{"base"};
  if (needs_curves(g.left.type)) expected_curves.push_back("left");
  if (needs_curves(g.right.type)) expected_curves.push_back("right");
  for (const auto& [name, segs] : m.curves) {
    if (std::find(std::begin(kBoundaryGroups), std::end(kBoundaryGroups), name) ==
        std::end(kBoundaryGroups)) {
      fail("physical curve " + in_quotes(name) +
           " is not a boundary name (base, left, right, surface): " + model_names(m) +
           "; the scene expects curves " + in_quotes_list(expected_curves) + " and \"surface\"");
    }
  }
  for (const std::string& c : expected_curves) {
    if (m.curves.count(c) == 0 || m.curves.at(c).empty()) {
      const std::string why =
          c == "base"
              ? "the base wall is built along it"
              : "geometry." + c +
                    ".type = " + in_quotes(side_name(c == "left" ? g.left.type : g.right.type)) +
                    " needs it";
      fail("missing physical curve " + in_quotes(c) + " (" + why + "): " + model_names(m) +
           "; the scene expects curves " + in_quotes_list(expected_curves) + " and \"surface\"");
    }
  }
}

/// The report of a rectangles scene, so that `embank section` works on any scene.
LatticeReport rectangles_report(const Scene& scene, const ParticleLattice& lattice) {
  LatticeReport r;
  const std::size_t nb = scene.bodies.size();
  for (const BodySpec& b : scene.bodies) {
    ZoneReport z;
    z.name = b.name;
    z.material = scene.material_index(b.material);
    z.area = (b.x_max - b.x_min) * (b.y_max - b.y_min);
    r.zones.push_back(z);
  }
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    r.walls.push_back({scene.walls[w].name, static_cast<std::int32_t>(w), 0});
  }
  r.particle_bounds = {
      std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (std::size_t k = 0; k < lattice.size(); ++k) {
    const auto zone = static_cast<std::size_t>(lattice.zone[k]);
    if (lattice.kind[k] == 0) {
      ++r.zones[zone].particles;
    } else {
      ++r.walls[zone - nb].particles;
    }
    const Vec2d p = lattice.position[k];
    r.particle_bounds = {std::min(r.particle_bounds[0], p[0]), std::min(r.particle_bounds[1], p[1]),
                         std::max(r.particle_bounds[2], p[0]),
                         std::max(r.particle_bounds[3], p[1])};
  }
  for (ZoneReport& z : r.zones) {
    z.area_error = (static_cast<double>(z.particles) * lattice.site_area - z.area) / z.area;
  }
  std::vector<NamedPoint> points;
  for (const MonitorSpec& m : scene.monitors) points.push_back({m.name, m.position});
  r.monitors = snap_monitors(lattice, points);
  return r;
}

struct ModelOrigin {
  std::string file, key;  ///< for messages: the file the model comes from and its scene key
};

/// Makes the model of a section or file scene gmsh's current model (gmsh initialised by a
/// GmshSession):
/// the parametric outline with `extra_points`, or the user's file.
ModelOrigin open_scene_model(const Scene& scene, const std::vector<NamedPoint>& extra_points) {
  const GeometrySpec& g = scene.geometry;
  if (g.source == GeometrySource::kSection) {
    add_outline_model(section_outline(g.section), extra_points);
    return {scene.source.string(), "geometry.section"};
  }
  open_model_file(g.file, "geometry.file");
  return {g.file.string(), "geometry.file"};
}

/// The model of a section or file scene, read through gmsh; writes the model files.
SectionModel read_model(const Scene& scene, const BuildOptions& options,
                        std::vector<std::string>& zone_order) {
  const GeometrySpec& g = scene.geometry;
  const double spacing = 0.25 * scene.lattice.l0;
  const GmshSession session;
  std::vector<NamedPoint> user_points;
  for (const MonitorSpec& m : scene.monitors) user_points.push_back({m.name, m.position});
  const ModelOrigin origin = open_scene_model(scene, user_points);
  SectionModel model = extract_model(origin.file, origin.key, spacing);
  if (g.source == GeometrySource::kSection) {
    for (const OutlineFace& f : section_outline(g.section).faces) zone_order.push_back(f.zone);
  } else {
    for (const ZoneSpec& z : g.zones) zone_order.push_back(z.name);
  }
  if (!options.model_files.empty()) {
    const auto b = model_bounds(model);
    const double mesh_size = std::max(scene.lattice.l0, std::min(b[2] - b[0], b[3] - b[1]) / 20.0);
    for (const auto& file : options.model_files) write_model(file, mesh_size);
  }
  return model;
}

}  // namespace

BuiltScene build_scene(const Scene& scene, const BuildOptions& options) {
  BuiltScene out;
  out.scene = scene;
  if (scene.geometry.source == GeometrySource::kRectangles) {
    out.lattice = rectangles_lattice(scene);
    out.report = rectangles_report(scene, out.lattice);
    return out;
  }
  const GeometrySpec& g = scene.geometry;
  const std::string source = scene.source.string();
  std::vector<std::string> zone_order;
  SectionModel model = read_model(scene, options, zone_order);
  check_names(model, g, zone_order);

  // Zones in the scene's order, with their materials.
  std::vector<std::int32_t> remap(model.zone_names.size());
  for (std::size_t z = 0; z < model.zone_names.size(); ++z) {
    remap[z] = static_cast<std::int32_t>(
        std::find(zone_order.begin(), zone_order.end(), model.zone_names[z]) - zone_order.begin());
  }
  for (ModelSurface& s : model.surfaces) s.zone = remap[static_cast<std::size_t>(s.zone)];
  model.zone_names = zone_order;
  FillSpec spec;
  spec.type = scene.lattice.type;
  spec.l0 = scene.lattice.l0;
  spec.wall_thickness = scene.lattice.re_ratio * scene.lattice.l0;
  spec.scene = source;
  spec.periodic = g.left.type == SideBoundary::kPeriodic;
  for (const std::string& z : zone_order) {
    std::string material;
    if (g.source == GeometrySource::kSection) {
      material = g.section.material;
      for (const LayerSpec& l : g.section.foundation) {
        if (l.name == z) material = l.material;
      }
    } else {
      for (const ZoneSpec& zs : g.zones) {
        if (zs.name == z) material = zs.material;
      }
    }
    spec.zone_material.push_back(scene.material_index(material));
  }
  const auto nz = static_cast<std::int32_t>(zone_order.size());

  // Walls: the user's rectangles keep their indices; the section's follow.
  std::vector<WallSpec>& walls = out.scene.walls;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    for (const char* taken : {"base", "left", "right"}) {
      if (walls[w].name == taken) {
        throw InputError(source, 0, "walls[" + std::to_string(w) + "].name",
                         in_quotes(taken) +
                             " is the name of a wall the section builds; rename the "
                             "[[walls]] entry");
      }
    }
    spec.rectangle_walls.push_back({walls[w].name, walls[w].x_min, walls[w].x_max, walls[w].y_min,
                                    walls[w].y_max, static_cast<std::int32_t>(w),
                                    nz + static_cast<std::int32_t>(w),
                                    scene.material_index(walls[w].material)});
  }
  const auto material_or_across = [&](const std::string& name) {
    return name.empty() ? -1 : scene.material_index(name);
  };
  const auto add_wall = [&](const std::string& name, const std::string& material,
                            const MotionSpec& motion) {
    WallSpec w;
    w.name = name;
    w.material = material;
    w.motion = motion;
    walls.push_back(w);
    return static_cast<std::int32_t>(walls.size() - 1);
  };
  const std::size_t first_section_wall = walls.size();
  const std::int32_t base = add_wall("base", g.base.material, g.base.motion);
  walls[static_cast<std::size_t>(base)].compliant = g.base.compliant;
  spec.curve_walls.push_back({"base", base, nz + base, material_or_across(g.base.material)});
  for (const auto& [side, name] : {std::pair{&g.left, "left"}, std::pair{&g.right, "right"}}) {
    if (side->type == SideBoundary::kFixed) {
      const std::int32_t w = add_wall(name, side->material, MotionSpec{});
      spec.curve_walls.push_back({name, w, nz + w, material_or_across(side->material)});
    } else if (side->type == SideBoundary::kBase) {
      spec.curve_walls.push_back({name, base, nz + base, material_or_across(side->material)});
    }
  }
  for (const WallSpec& w : walls) spec.wall_zone_names.push_back(w.name);

  // Monitors: the section's named points, then the scene's. A scene monitor with the name
  // of a named point must be that point (the parametric model carries the scene's monitors
  // as points, so a written and re-imported model has them twice).
  std::vector<MonitorSpec> monitors;
  for (const NamedPoint& p : model.points) {
    bool duplicate = false;
    for (std::size_t k = 0; k < scene.monitors.size(); ++k) {
      const MonitorSpec& m = scene.monitors[k];
      if (m.name != p.name) continue;
      const double tol = 1e-9 * std::max({1.0, std::abs(p.position[0]), std::abs(p.position[1])});
      if (std::abs(m.position[0] - p.position[0]) > tol ||
          std::abs(m.position[1] - p.position[1]) > tol) {
        throw InputError(source, 0, "monitors[" + std::to_string(k) + "].name",
                         in_quotes(m.name) + " is also a named point of the section, at (" +
                             fmt(p.position[0]) + ", " + fmt(p.position[1]) +
                             "); rename the monitor or move it there");
      }
      duplicate = true;
    }
    if (!duplicate) monitors.push_back({p.name, p.position});
  }
  for (const MonitorSpec& m : scene.monitors) monitors.push_back(m);
  for (const MonitorSpec& m : monitors) spec.monitors.push_back({m.name, m.position});
  out.scene.monitors = monitors;

  SectionLattice filled = fill_section(model, spec);
  out.lattice = std::move(filled.lattice);
  out.report = std::move(filled.report);

  // The walls' rectangles (bounding boxes of their particles, half a spacing out: only
  // informative, the solver takes the particles) and materials.
  const double l0 = scene.lattice.l0;
  for (std::size_t w = first_section_wall; w < walls.size(); ++w) {
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
    std::int32_t material = -1;
    for (std::size_t k = 0; k < out.lattice.size(); ++k) {
      if (out.lattice.wall[k] != static_cast<std::int32_t>(w)) continue;
      const Vec2d p = out.lattice.position[k];
      x0 = std::min(x0, p[0]);
      y0 = std::min(y0, p[1]);
      x1 = std::max(x1, p[0]);
      y1 = std::max(y1, p[1]);
      if (material < 0) material = out.lattice.material[k];
    }
    if (material < 0) {
      throw InputError(source, 0, "geometry." + walls[w].name,
                       "the " + walls[w].name + " wall holds no lattice site");
    }
    walls[w].x_min = x0 - 0.5 * l0;
    walls[w].x_max = x1 + 0.5 * l0;
    walls[w].y_min = y0 - 0.5 * l0;
    walls[w].y_max = y1 + 0.5 * l0;
    if (walls[w].material.empty())
      walls[w].material = scene.materials[static_cast<std::size_t>(material)].name;
  }

  // The domain: the period of a periodic section, and around every particle.
  const auto b = model_bounds(model);
  const auto& pb = out.report.particle_bounds;
  const DomainSpec& d = scene.domain;
  if (spec.periodic) {
    const double tol = 1e-9 * (b[2] - b[0]);
    if (std::abs(d.x_min - b[0]) > tol || std::abs(d.x_max - b[2]) > tol) {
      throw InputError(source, 0, std::abs(d.x_min - b[0]) > tol ? "domain.x_min" : "domain.x_max",
                       "a periodic section's period is its width: expected domain.x_min = " +
                           fmt(b[0]) + " and domain.x_max = " + fmt(b[2]) +
                           " (the section's ends), got " + fmt(d.x_min) + " and " + fmt(d.x_max));
    }
  }
  const bool x_inside = spec.periodic || (pb[0] >= d.x_min && pb[2] <= d.x_max);
  if (!x_inside || pb[1] < d.y_min || pb[3] > d.y_max) {
    throw InputError(source, 0, "domain",
                     "the particles (walls included) span [" + fmt(pb[0]) + ", " + fmt(pb[2]) +
                         "] x [" + fmt(pb[1]) + ", " + fmt(pb[3]) + "] m, outside the domain [" +
                         fmt(d.x_min) + ", " + fmt(d.x_max) + "] x [" + fmt(d.y_min) + ", " +
                         fmt(d.y_max) + "] m: enlarge the domain (leave room for the motion)");
  }
  return out;
}

TriangleMesh section_mesh(const Scene& scene, double size) {
  const GeometrySpec& g = scene.geometry;
  if (g.source == GeometrySource::kRectangles) {
    throw InputError(scene.source.string(), 0, "geometry.source",
                     "a mesh needs a section or a gmsh file geometry");
  }
  const GmshSession gmsh;
  const ModelOrigin origin = open_scene_model(scene, {});
  return mesh_model(size, origin.file, origin.key);
}

ParticleLattice build_lattice(const Scene& scene) { return build_scene(scene).lattice; }

}  // namespace embank::geometry
