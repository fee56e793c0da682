#pragma once
// Fixed-radius neighbour search on a uniform cell grid (cell size >= radius), with an
// optional periodic x direction (minimum image). Used to build the bond list from the
// initial configuration and, later, for contact between unbonded particles.

#include <cstdint>
#include <vector>

#include "embank/solver/particles.h"

namespace embank::solver {

struct PeriodicX {
  bool enabled = false;
  double x_min = 0.0, length = 0.0;  ///< period [m]
  /// Minimum-image x component of a difference vector.
  double wrap(double dx) const {
    if (!enabled) return dx;
    if (dx > 0.5 * length) return dx - length;
    if (dx < -0.5 * length) return dx + length;
    return dx;
  }
};

/// Neighbour lists as compressed rows: row i lists, in increasing index order, every
/// j != i with |x_j - x_i| < radius (minimum image when periodic).
struct NeighborRows {
  std::vector<std::int64_t> offset;  ///< size n + 1
  std::vector<std::int32_t> index;
};

/// Cell-list search. O(n) for a bounded number of neighbours per cell.
NeighborRows find_neighbors(const std::vector<Vec2>& pos, double radius,
                            const PeriodicX& periodic);

/// O(n^2) reference used by the tests.
NeighborRows find_neighbors_brute_force(const std::vector<Vec2>& pos, double radius,
                                        const PeriodicX& periodic);

}  // namespace embank::solver
