#include "embank/geometry/gmsh_model.h"

#include <omp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gmsh.h>

#include <cerrno>
#include <csignal>
#include <cstdio>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "embank/core/error.h"

namespace embank::geometry {
namespace {

bool g_session_open = false;

std::string in_quotes(const std::string& s) { return "\"" + s + "\""; }

/// Runs f, turning what gmsh throws (std::string in 4.8, or std::exception) into an
/// InputError naming `file` and `key`.
template <typename F>
decltype(auto) gmsh_call(const std::string& file, const std::string& key, F&& f) {
  try {
    return f();
  } catch (const InputError&) {
    throw;
  } catch (const std::string& e) {
    throw InputError(file, 0, key, "gmsh: " + e);
  } catch (const std::exception& e) {
    throw InputError(file, 0, key, std::string("gmsh: ") + e.what());
  }
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

Vec2d point_xy(int tag) {
  std::vector<double> xyz;
  gmsh::model::getValue(0, tag, {}, xyz);
  return {xyz.at(0), xyz.at(1)};
}

/// Coordinates of the nodes of entity (dim, tag), its boundary's nodes included.
std::map<std::size_t, Vec2d> node_coordinates(int dim, int tag) {
  std::vector<std::size_t> tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(tags, coord, param, dim, tag, true, false);
  std::map<std::size_t, Vec2d> out;
  for (std::size_t k = 0; k < tags.size(); ++k) out[tags[k]] = {coord[3 * k], coord[3 * k + 1]};
  return out;
}

/// The corner nodes of each element of entity (dim, tag), concatenated per element.
std::vector<std::vector<std::size_t>> element_corners(int dim, int tag) {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> element_tags, node_tags;
  gmsh::model::mesh::getElements(types, element_tags, node_tags, dim, tag);
  std::vector<std::vector<std::size_t>> out;
  for (std::size_t t = 0; t < types.size(); ++t) {
    std::string name;
    int edim = 0, order = 0, nodes = 0, primary = 0;
    std::vector<double> local;
    gmsh::model::mesh::getElementProperties(types[t], name, edim, order, nodes, local, primary);
    if (edim != dim || nodes <= 0) continue;
    const auto per = static_cast<std::size_t>(nodes);
    for (std::size_t e = 0; e + per <= node_tags[t].size(); e += per) {
      out.emplace_back(node_tags[t].begin() + static_cast<std::ptrdiff_t>(e),
                       node_tags[t].begin() + static_cast<std::ptrdiff_t>(e) + primary);
    }
  }
  return out;
}

class Extractor {
 public:
  Extractor(std::string origin, std::string key, double spacing)
      : origin_(std::move(origin)), key_(std::move(key)), spacing_(spacing) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(origin_, 0, key_, what);
  }

  /// Segments of curve `tag` (cached: a curve shared by two surfaces gives both the same).
  const std::vector<Segment>& curve(int tag) {
    const auto it = curves_.find(tag);
    if (it != curves_.end()) return it->second;
    std::vector<Segment> segs;
    std::string type;
    gmsh::model::getType(1, tag, type);
    if (starts_with(type, "Discrete")) {
      const auto nodes = node_coordinates(1, tag);
      for (const auto& e : element_corners(1, tag)) {
        if (e.size() >= 2) segs.push_back({nodes.at(e[0]), nodes.at(e[1])});
      }
      if (segs.empty()) {
        fail("curve " + std::to_string(tag) + " is a discrete curve without line elements");
      }
    } else {
      gmsh::vectorpair ends;
      gmsh::model::getBoundary({{1, tag}}, ends, false, false, false);
      std::vector<Vec2d> end_points;
      for (const auto& [d, t] : ends) end_points.push_back(point_xy(std::abs(t)));
      if (type == "Line" && end_points.size() == 2) {
        segs.push_back({end_points[0], end_points[1]});
      } else {
        segs = sampled(tag, end_points);
      }
    }
    return curves_.emplace(tag, std::move(segs)).first->second;
  }

  /// Outline of surface `tag`.
  std::vector<Segment> surface(int tag) {
    std::string type;
    gmsh::model::getType(2, tag, type);
    std::vector<Segment> out;
    if (starts_with(type, "Discrete")) {
      const auto nodes = node_coordinates(2, tag);
      std::map<std::pair<std::size_t, std::size_t>, int> edges;
      for (const auto& e : element_corners(2, tag)) {
        for (std::size_t k = 0; k < e.size(); ++k)
          ++edges[std::minmax(e[k], e[(k + 1) % e.size()])];
      }
      for (const auto& [edge, count] : edges) {
        if (count == 1) out.push_back({nodes.at(edge.first), nodes.at(edge.second)});
      }
      if (out.empty()) {
        fail("surface " + std::to_string(tag) + " is a discrete surface without 2-D elements");
      }
      return out;
    }
    gmsh::vectorpair boundary;
    gmsh::model::getBoundary({{2, tag}}, boundary, false, false, false);
    for (const auto& [d, t] : boundary) {
      const auto& segs = curve(std::abs(t));
      out.insert(out.end(), segs.begin(), segs.end());
    }
    return out;
  }

 private:
  /// A curve sampled at equal parameter steps, fine enough that no step is longer than
  /// spacing_; the ends are the curve's end points exactly.
  std::vector<Segment> sampled(int tag, const std::vector<Vec2d>& ends) {
    std::vector<double> lo, hi;
    gmsh::model::getParametrizationBounds(1, tag, lo, hi);
    const auto values = [&](std::size_t n) {
      std::vector<double> u(n + 1), xyz;
      for (std::size_t k = 0; k <= n; ++k) {
        u[k] = lo.at(0) + (hi.at(0) - lo.at(0)) * static_cast<double>(k) / static_cast<double>(n);
      }
      gmsh::model::getValue(1, tag, u, xyz);
      std::vector<Vec2d> p(n + 1);
      for (std::size_t k = 0; k <= n; ++k) p[k] = {xyz[3 * k], xyz[3 * k + 1]};
      return p;
    };
    std::vector<Vec2d> coarse = values(64);
    double length = 0.0;
    for (std::size_t k = 1; k < coarse.size(); ++k) {
      length += std::hypot(coarse[k][0] - coarse[k - 1][0], coarse[k][1] - coarse[k - 1][1]);
    }
    const auto n = static_cast<std::size_t>(std::max(8.0, std::ceil(length / spacing_)));
    std::vector<Vec2d> p = values(n);
    const auto snap = [&](Vec2d& q) {
      for (const Vec2d& e : ends) {
        if (std::hypot(q[0] - e[0], q[1] - e[1]) <= 1e-9 * std::max(length, 1.0)) q = e;
      }
    };
    snap(p.front());
    snap(p.back());
    std::vector<Segment> segs;
    for (std::size_t k = 1; k < p.size(); ++k) segs.push_back({p[k - 1], p[k]});
    return segs;
  }

  std::string origin_, key_;
  double spacing_;
  std::map<int, std::vector<Segment>> curves_;
};

}  // namespace

GmshSession::GmshSession() {
  if (g_session_open) throw std::logic_error("GmshSession: a gmsh session is already open");
  omp_threads_ = omp_get_max_threads();
  gmsh::initialize(0, nullptr, false);
  g_session_open = true;
  omp_set_num_threads(omp_threads_);
  gmsh::option::setNumber("General.Terminal", 0);
}

GmshSession::~GmshSession() {
  try {
    gmsh::finalize();
  } catch (...) {  // a destructor must not throw; nothing is left to clean up
  }
  g_session_open = false;
  omp_set_num_threads(omp_threads_);
}

void add_outline_model(const SectionOutline& outline, const std::vector<NamedPoint>& extra_points) {
  namespace geo = gmsh::model::geo;
  gmsh::model::add("section");
  std::vector<int> point_tag;
  for (const Vec2d& v : outline.vertices) point_tag.push_back(geo::addPoint(v[0], v[1], 0.0));
  std::map<std::pair<int, int>, int> line_of;  // (a, b) as stored -> line tag
  std::map<std::string, std::vector<int>> groups;
  for (const OutlineEdge& e : outline.edges) {
    const int line = geo::addLine(point_tag[static_cast<std::size_t>(e.a)],
                                  point_tag[static_cast<std::size_t>(e.b)]);
    line_of[{e.a, e.b}] = line;
    if (!e.group.empty()) groups[e.group].push_back(line);
  }
  std::map<std::string, std::vector<int>> zones;
  std::vector<std::string> zone_order;
  for (const OutlineFace& f : outline.faces) {
    std::vector<int> loop;
    for (std::size_t k = 0; k < f.loop.size(); ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % f.loop.size()];
      const auto fwd = line_of.find({a, b});
      loop.push_back(fwd != line_of.end() ? fwd->second : -line_of.at({b, a}));
    }
    const int surface = geo::addPlaneSurface({geo::addCurveLoop(loop)});
    if (zones.count(f.zone) == 0) zone_order.push_back(f.zone);
    zones[f.zone].push_back(surface);
  }
  std::vector<std::pair<std::string, int>> points;
  for (const NamedPoint& p : outline.points) {
    const auto it = std::find(outline.vertices.begin(), outline.vertices.end(), p.position);
    points.emplace_back(p.name, point_tag[static_cast<std::size_t>(it - outline.vertices.begin())]);
  }
  for (const NamedPoint& p : extra_points) {
    // gmsh gives a name to one group only: a point named like an earlier one is left out
    // (build.cpp then checks it against the named point of that name).
    const bool taken =
        std::any_of(points.begin(), points.end(), [&](const auto& q) { return q.first == p.name; });
    if (!taken) points.emplace_back(p.name, geo::addPoint(p.position[0], p.position[1], 0.0));
  }
  geo::synchronize();
  for (const std::string& z : zone_order) {
    gmsh::model::setPhysicalName(2, gmsh::model::addPhysicalGroup(2, zones[z]), z);
  }
  for (const char* g : {"base", "left", "right", "surface"}) {
    if (groups.count(g) == 0) continue;
    gmsh::model::setPhysicalName(1, gmsh::model::addPhysicalGroup(1, groups[g]), g);
  }
  for (const auto& [name, tag] : points) {
    gmsh::model::setPhysicalName(0, gmsh::model::addPhysicalGroup(0, {tag}), name);
  }
}

namespace {

/// gmsh 4.8 crashes (SIGSEGV) on some malformed files instead of reporting them, e.g. a .msh
/// whose physical name has dimension 5 (tests/data/fuzz/geometry/physical_name_dim5.msh). So the file
/// is first opened, and its physical groups and entities listed, in a child process; a
/// child that does not come back makes the file an input error, and this process never
/// reads it. An error gmsh reports is left to the caller's own reading. Without fork()
/// (none left) the file is read here as before.
void open_in_child_first(const std::filesystem::path& file, const std::string& key) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return;
  if (pid == 0) {
    // The child dies by the signal: no handler of this process (a sanitizer's, a fuzzer's)
    // may report or record it.
    for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, SIG_DFL);
    int code = 0;
    try {
      gmsh::clear();
      gmsh::open(file.string());
      gmsh::vectorpair groups, entities;
      gmsh::model::getPhysicalGroups(groups);
      for (const auto& [dim, tag] : groups) {
        std::string name;
        std::vector<int> tags;
        gmsh::model::getPhysicalName(dim, tag, name);
        gmsh::model::getEntitiesForPhysicalGroup(dim, tag, tags);
      }
      gmsh::model::getEntities(entities);
    } catch (...) {
      code = 3;  // reported by gmsh: the caller reads the file and gets its message
    }
    ::_exit(code);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return;
  }
  if (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3)) return;
  const std::string how = WIFSIGNALED(status) ? "signal " + std::to_string(WTERMSIG(status))
                                              : "exit status " + std::to_string(WEXITSTATUS(status));
  throw InputError(file.string(), 0, key,
                   "gmsh crashed reading the file (" + how +
                       "): it is malformed; expected a gmsh script (.geo) or a gmsh 4.1 mesh (.msh) that gmsh "
                       "opens");
}

}  // namespace

void open_model_file(const std::filesystem::path& file, const std::string& key) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file.string(), 0, key, "gmsh file not found: " + file.string());
  }
  open_in_child_first(file, key);
  gmsh_call(file.string(), key, [&] {
    gmsh::clear();
    gmsh::open(file.string());
  });
}

SectionModel extract_model(const std::string& origin, const std::string& origin_key,
                           double spacing) {
  return gmsh_call(origin, origin_key, [&] {
    Extractor ex(origin, origin_key, spacing);
    SectionModel m;
    m.origin = origin;
    m.origin_key = origin_key;
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups);
    std::map<int, std::int32_t> zone_of_surface;
    for (const auto& [dim, tag] : groups) {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      const char* kind = dim == 0 ? "point" : dim == 1 ? "curve" : dim == 2 ? "surface" : "volume";
      if (dim > 2)
        ex.fail("the model has a physical volume (" + in_quotes(name) + "); sections are 2-D");
      if (name.empty()) {
        ex.fail(std::string("physical ") + kind + " " + std::to_string(tag) +
                " has no name; name it, e.g. Physical " +
                (dim == 2   ? "Surface"
                 : dim == 1 ? "Curve"
                            : "Point") +
                "(\"name\") = {...}");
      }
      std::vector<int> entities;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
      if (dim == 2) {
        auto zone = static_cast<std::int32_t>(
            std::find(m.zone_names.begin(), m.zone_names.end(), name) - m.zone_names.begin());
        if (zone == static_cast<std::int32_t>(m.zone_names.size())) m.zone_names.push_back(name);
        for (const int s : entities) {
          const auto [it, inserted] = zone_of_surface.emplace(s, zone);
          if (!inserted && it->second != zone) {
            ex.fail("surface " + std::to_string(s) + " is in two physical surfaces, " +
                    in_quotes(m.zone_names[static_cast<std::size_t>(it->second)]) + " and " +
                    in_quotes(name) + ": a site must belong to one zone");
          }
        }
      } else if (dim == 1) {
        auto& segs = m.curves[name];
        for (const int c : entities) {
          const auto& cs = ex.curve(c);
          segs.insert(segs.end(), cs.begin(), cs.end());
        }
      } else {
        if (entities.size() != 1) {
          ex.fail("physical point " + in_quotes(name) + " holds " +
                  std::to_string(entities.size()) + " points; a monitor is one point");
        }
        m.points.push_back({name, point_xy(entities[0])});
      }
    }
    gmsh::vectorpair surfaces;
    gmsh::model::getEntities(surfaces, 2);
    for (const auto& [dim, tag] : surfaces) {
      const auto it = zone_of_surface.find(tag);
      if (it == zone_of_surface.end()) {
        ex.fail("surface " + std::to_string(tag) +
                " is in no physical surface; every surface must belong to a zone");
      }
      m.surfaces.push_back({tag, it->second, ex.surface(tag)});
    }
    return m;
  });
}

TriangleMesh mesh_model(double size, const std::string& origin, const std::string& key) {
  TriangleMesh mesh;
  gmsh_call(origin, key, [&] {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> tags, nodes;
    gmsh::model::mesh::getElements(types, tags, nodes, 2, -1);
    if (types.empty()) {
      gmsh::option::setNumber("Mesh.MeshSizeMax", size);
      gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * size);
      gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
      gmsh::option::setNumber("Mesh.ElementOrder", 1);
      gmsh::model::mesh::generate(2);
    }
    std::map<std::size_t, int> index;
    const auto node = [&](std::size_t tag, const std::map<std::size_t, Vec2d>& coords) {
      const auto found = index.find(tag);
      if (found != index.end()) return found->second;
      const int i = static_cast<int>(mesh.nodes.size());
      mesh.nodes.push_back(coords.at(tag));
      index.emplace(tag, i);
      return i;
    };
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, 2);
    for (const auto& [dim, tag] : groups) {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      const int zone = static_cast<int>(mesh.zone_names.size());
      mesh.zone_names.push_back(name);
      std::vector<int> entities;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
      for (const int e : entities) {
        const auto coords = node_coordinates(2, e);
        for (const auto& corners : element_corners(2, e)) {
          if (corners.size() != 3) continue;
          mesh.triangles.push_back(
              {node(corners[0], coords), node(corners[1], coords), node(corners[2], coords)});
          mesh.zone.push_back(zone);
        }
      }
    }
    gmsh::model::getPhysicalGroups(groups, 1);
    for (const auto& [dim, tag] : groups) {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      std::vector<int> entities;
      gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
      for (const int e : entities) {
        const auto coords = node_coordinates(1, e);
        for (const auto& corners : element_corners(1, e)) {
          if (corners.size() != 2) continue;
          mesh.edges.push_back({node(corners[0], coords), node(corners[1], coords), name});
        }
      }
    }
  });
  if (mesh.triangles.empty()) {
    throw InputError(origin, 0, key, "the model has no triangles in its physical surfaces");
  }
  return mesh;
}

void write_model(const std::filesystem::path& file, double mesh_size) {
  gmsh_call(file.string(), "", [&] {
    if (file.extension() == ".msh") {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> tags, nodes;
      gmsh::model::mesh::getElements(types, tags, nodes, 2, -1);
      if (types.empty()) {
        gmsh::option::setNumber("Mesh.MeshSizeMax", mesh_size);
        gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
        gmsh::model::mesh::generate(2);
      }
      gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    }
    gmsh::write(file.string());
  });
}

}  // namespace embank::geometry
