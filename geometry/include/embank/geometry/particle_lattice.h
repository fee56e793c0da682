#pragma once
// The particles a scene is made of, before the solver gives them state: position, kind,
// material, zone and wall, in their final id order. The geometry module builds it (from
// the scene's rectangles here; from embankment sections in fill.h, for any scene through
// build.h); the solver only reads it.

#include <cstdint>
#include <string>
#include <vector>

#include "embank/core/scene.h"
#include "embank/geometry/lattice.h"

namespace embank::geometry {

struct ParticleLattice {
  LatticeType type = LatticeType::kHexagonal;
  double l0 = 0.0;
  double site_area = 0.0;             ///< particle volume per metre [m2]
  std::vector<Vec2d> position;        ///< [m]
  std::vector<std::int32_t> kind;     ///< 0 soil, 1 wall
  std::vector<std::int32_t> material; ///< index into scene.materials
  std::vector<std::int32_t> zone;     ///< index into zone_names
  std::vector<std::int32_t> wall;     ///< index into scene.walls for wall particles, else -1
  std::vector<std::string> zone_names;  ///< bodies (section: its zones), then walls

  std::size_t size() const { return position.size(); }
};

/// Fills the scene's [[bodies]] and then its [[walls]] rectangles from the global lattice;
/// a site belongs to the first region that contains it. Ids: row by row from the bottom,
/// left to right (lattice j, then i), soil and walls together, so that the neighbours of a
/// particle lie within a few rows. Throws InputError when a region holds no free site.
ParticleLattice rectangles_lattice(const Scene& scene);

}  // namespace embank::geometry
