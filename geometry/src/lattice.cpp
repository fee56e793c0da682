#include "embank/geometry/lattice.h"

#include <cmath>

namespace embank::geometry {

double row_spacing(LatticeType type, double l0) {
  return type == LatticeType::kHexagonal ? l0 * std::sqrt(3.0) / 2.0 : l0;
}

double site_area(LatticeType type, double l0) { return l0 * row_spacing(type, l0); }

LatticeSite site(LatticeType type, double l0, std::int64_t i, std::int64_t j) {
  LatticeSite s;
  s.i = i;
  s.j = j;
  const double shift =
      (type == LatticeType::kHexagonal && ((j % 2) + 2) % 2 == 1) ? 0.5 : 0.0;
  s.x = (static_cast<double>(i) + 0.5 + shift) * l0;
  s.y = (static_cast<double>(j) + 0.5) * row_spacing(type, l0);
  return s;
}

std::vector<LatticeSite> sites_in_rectangle(LatticeType type, double l0, double x_min,
                                            double x_max, double y_min, double y_max) {
  std::vector<LatticeSite> out;
  const double dy = row_spacing(type, l0);
  // Bounds of the index range, widened by one so that the half-open test below decides.
  const auto j0 = static_cast<std::int64_t>(std::floor(y_min / dy - 0.5)) - 1;
  const auto j1 = static_cast<std::int64_t>(std::ceil(y_max / dy - 0.5)) + 1;
  const auto i0 = static_cast<std::int64_t>(std::floor(x_min / l0 - 1.0)) - 1;
  const auto i1 = static_cast<std::int64_t>(std::ceil(x_max / l0)) + 1;
  // Sites exactly on a boundary belong to the region above/right of it: compare with a
  // tolerance far below the spacing so that round-off in i*l0 does not flip membership.
  const double tol = 1e-9 * l0;
  for (std::int64_t j = j0; j <= j1; ++j) {
    for (std::int64_t i = i0; i <= i1; ++i) {
      const LatticeSite s = site(type, l0, i, j);
      if (s.x >= x_min - tol && s.x < x_max - tol && s.y >= y_min - tol && s.y < y_max - tol) {
        out.push_back(s);
      }
    }
  }
  return out;
}

double interior_number_density(LatticeType type, double l0, double re) {
  const auto reach = static_cast<std::int64_t>(std::ceil(re / row_spacing(type, l0))) + 2;
  const LatticeSite c = site(type, l0, 0, 0);
  double n0 = 0.0;
  for (std::int64_t j = -reach; j <= reach; ++j) {
    for (std::int64_t i = -reach; i <= reach; ++i) {
      if (i == 0 && j == 0) continue;
      const LatticeSite s = site(type, l0, i, j);
      const double r = std::hypot(s.x - c.x, s.y - c.y);
      if (r < re) n0 += re / r - 1.0;
    }
  }
  return n0;
}

}  // namespace embank::geometry
