#pragma once
// The particle lattice. One global lattice anchored at the origin, so that every region
// (soil body or wall) filled from it is aligned with every other and interfaces have
// neither gaps nor doubles:
//   square:     site (i, j) at ((i + 1/2) l0,                  (j + 1/2) l0)
//   hexagonal:  site (i, j) at ((i + 1/2 + (j mod 2)/2) l0,    (j + 1/2) l0 sqrt(3)/2)
// l0 is the nearest-neighbour distance in both; a site's area (the particle volume per
// metre out of plane) is l0^2 (square) or l0^2 sqrt(3)/2 (hexagonal).

#include <cstdint>
#include <vector>

#include "embank/core/scene.h"

namespace embank::geometry {

struct LatticeSite {
  std::int64_t i = 0, j = 0;  ///< integer lattice coordinates
  double x = 0.0, y = 0.0;    ///< position [m]
};

/// Spacing of the lattice rows [m]: l0 (square) or l0 sqrt(3)/2 (hexagonal).
double row_spacing(LatticeType type, double l0);
/// Area per site [m2].
double site_area(LatticeType type, double l0);
/// Position of site (i, j).
LatticeSite site(LatticeType type, double l0, std::int64_t i, std::int64_t j);

/// All sites with x_min <= x < x_max and y_min <= y < y_max, row by row (j, then i).
std::vector<LatticeSite> sites_in_rectangle(LatticeType type, double l0, double x_min,
                                            double x_max, double y_min, double y_max);

/// Sum of the weight w(r) = re/r - 1 over the neighbours within re of an interior site
/// of the infinite lattice (the reference number density n0 of formulation (8)).
double interior_number_density(LatticeType type, double l0, double re);

}  // namespace embank::geometry
