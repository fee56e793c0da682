#pragma once
// A lattice block of particles for the operator tests.

#include <cmath>

#include "embank/geometry/lattice.h"
#include "embank/solver/mps_elastic.h"

namespace embank::solver::testing {

struct Block {
  ParticleSet ps;
  double l0 = 1.0, re = 2.9, n0 = 0.0;
  LatticeType type = LatticeType::kHexagonal;
  std::size_t center = 0;  ///< the particle nearest to the block's centre
};

/// A block of about nx x ny sites centred on the origin, density 1, unit spacing.
inline Block make_block(LatticeType type, int nx, int ny, double l0 = 1.0, double re_ratio = 2.9) {
  Block b;
  b.l0 = l0;
  b.re = re_ratio * l0;
  b.type = type;
  b.n0 = geometry::interior_number_density(type, l0, b.re);
  const double dy = geometry::row_spacing(type, l0);
  const auto sites = geometry::sites_in_rectangle(type, l0, -0.5 * nx * l0, 0.5 * nx * l0,
                                                  -0.5 * ny * dy, 0.5 * ny * dy);
  double best = 1e300;
  for (const auto& s : sites) {
    const double vol = geometry::site_area(type, l0);
    b.ps.add(Vec2(s.x, s.y), ParticleKind::kSoil, 0, 0, -1, vol, vol, vol * l0 * l0 / 6.0);
    const double d = std::hypot(s.x, s.y);
    if (d < best) {
      best = d;
      b.center = b.ps.size() - 1;
    }
  }
  return b;
}

}  // namespace embank::solver::testing
