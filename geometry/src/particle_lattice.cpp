#include "embank/geometry/particle_lattice.h"

#include <algorithm>
#include <unordered_set>

#include "embank/core/error.h"

namespace embank::geometry {

ParticleLattice rectangles_lattice(const Scene& scene) {
  const LatticeType type = scene.lattice.type;
  const double l0 = scene.lattice.l0;
  struct Candidate {
    LatticeSite site;
    std::int32_t kind, material, zone, wall;
  };
  std::vector<Candidate> cand;
  std::unordered_set<std::int64_t> taken;
  auto key = [](const LatticeSite& s) { return (s.j << 32) ^ (s.i & 0xffffffff); };
  auto fill = [&](double x0, double x1, double y0, double y1, std::int32_t kind, std::int32_t mat,
                  std::int32_t zone, std::int32_t wall, const std::string& what) {
    std::size_t added = 0;
    for (const auto& s : sites_in_rectangle(type, l0, x0, x1, y0, y1)) {
      if (taken.insert(key(s)).second) {
        cand.push_back({s, kind, mat, zone, wall});
        ++added;
      }
    }
    if (added == 0) {
      throw InputError(scene.source.string(), 0, what,
                       "the rectangle holds no lattice site that is not already taken "
                       "(it is smaller than l0 or covered by an earlier region)");
    }
  };
  ParticleLattice out;
  out.type = type;
  out.l0 = l0;
  out.site_area = site_area(type, l0);
  const auto nb = static_cast<std::int32_t>(scene.bodies.size());
  for (std::int32_t b = 0; b < nb; ++b) {
    const auto& body = scene.bodies[static_cast<std::size_t>(b)];
    fill(body.x_min, body.x_max, body.y_min, body.y_max, 0, scene.material_index(body.material), b, -1,
         "bodies[" + std::to_string(b) + "]");
    out.zone_names.push_back(body.name);
  }
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const auto& wall = scene.walls[w];
    fill(wall.x_min, wall.x_max, wall.y_min, wall.y_max, 1, scene.material_index(wall.material),
         nb + static_cast<std::int32_t>(w), static_cast<std::int32_t>(w), "walls[" + std::to_string(w) + "]");
    out.zone_names.push_back(wall.name);
  }
  std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) {
    return a.site.j != b.site.j ? a.site.j < b.site.j : a.site.i < b.site.i;
  });
  for (const auto& c : cand) {
    out.position.push_back({c.site.x, c.site.y});
    out.kind.push_back(c.kind);
    out.material.push_back(c.material);
    out.zone.push_back(c.zone);
    out.wall.push_back(c.wall);
  }
  return out;
}

}  // namespace embank::geometry
