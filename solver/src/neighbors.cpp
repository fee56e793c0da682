#include "embank/solver/neighbors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace embank::solver {
namespace {

struct Grid {
  double x_min = 0, y_min = 0, cell_x = 1, cell_y = 1;
  std::int64_t nx = 1, ny = 1;
  bool periodic = false;

  std::int64_t cx(double x) const {
    auto c = static_cast<std::int64_t>(std::floor((x - x_min) / cell_x));
    if (periodic) return ((c % nx) + nx) % nx;
    return std::clamp<std::int64_t>(c, 0, nx - 1);
  }
  std::int64_t cy(double y) const {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((y - y_min) / cell_y)),
                                    0, ny - 1);
  }
};

}  // namespace

NeighborRows find_neighbors(const std::vector<Vec2>& pos, double radius,
                            const PeriodicX& periodic) {
  const auto n = static_cast<std::int64_t>(pos.size());
  NeighborRows rows;
  rows.offset.assign(static_cast<std::size_t>(n) + 1, 0);
  if (n == 0) return rows;

  Grid g;
  double x_lo = std::numeric_limits<double>::max(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (const auto& p : pos) {
    x_lo = std::min(x_lo, p.x());
    x_hi = std::max(x_hi, p.x());
    y_lo = std::min(y_lo, p.y());
    y_hi = std::max(y_hi, p.y());
  }
  g.periodic = periodic.enabled;
  if (periodic.enabled) {
    g.x_min = periodic.x_min;
    g.nx = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(periodic.length / radius)));
    g.cell_x = periodic.length / static_cast<double>(g.nx);
  } else {
    g.x_min = x_lo;
    g.cell_x = radius;
    g.nx = static_cast<std::int64_t>(std::floor((x_hi - x_lo) / radius)) + 1;
  }
  g.y_min = y_lo;
  g.cell_y = radius;
  g.ny = static_cast<std::int64_t>(std::floor((y_hi - y_lo) / radius)) + 1;

  // Counting sort of particles into cells.
  const std::int64_t ncell = g.nx * g.ny;
  std::vector<std::int64_t> cell_of(static_cast<std::size_t>(n));
  std::vector<std::int64_t> start(static_cast<std::size_t>(ncell) + 1, 0);
  for (std::int64_t i = 0; i < n; ++i) {
    cell_of[i] = g.cy(pos[i].y()) * g.nx + g.cx(pos[i].x());
    ++start[cell_of[i] + 1];
  }
  for (std::int64_t c = 0; c < ncell; ++c) start[c + 1] += start[c];
  std::vector<std::int32_t> sorted(static_cast<std::size_t>(n));
  {
    std::vector<std::int64_t> fill(start.begin(), start.end() - 1);
    for (std::int64_t i = 0; i < n; ++i) sorted[fill[cell_of[i]]++] = static_cast<std::int32_t>(i);
  }

  const double r2 = radius * radius;
  std::vector<std::vector<std::int32_t>> found(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(static)
  for (std::int64_t i = 0; i < n; ++i) {
    const std::int64_t ci = cell_of[i] % g.nx, cj = cell_of[i] / g.nx;
    // Distinct neighbour cell columns (a short periodic row may wrap onto itself).
    std::int64_t cols[3];
    int ncols = 0;
    for (std::int64_t d = -1; d <= 1; ++d) {
      std::int64_t c = ci + d;
      if (g.periodic) {
        c = ((c % g.nx) + g.nx) % g.nx;
      } else if (c < 0 || c >= g.nx) {
        continue;
      }
      if (std::find(cols, cols + ncols, c) == cols + ncols) cols[ncols++] = c;
    }
    auto& out = found[i];
    for (std::int64_t dj = -1; dj <= 1; ++dj) {
      const std::int64_t row = cj + dj;
      if (row < 0 || row >= g.ny) continue;
      for (int k = 0; k < ncols; ++k) {
        const std::int64_t c = row * g.nx + cols[k];
        for (std::int64_t s = start[c]; s < start[c + 1]; ++s) {
          const std::int32_t j = sorted[s];
          if (j == i) continue;
          const double dx = periodic.wrap(pos[j].x() - pos[i].x());
          const double dy = pos[j].y() - pos[i].y();
          if (dx * dx + dy * dy < r2) out.push_back(j);
        }
      }
    }
    std::sort(out.begin(), out.end());
  }
  for (std::int64_t i = 0; i < n; ++i)
    rows.offset[i + 1] = rows.offset[i] + static_cast<std::int64_t>(found[i].size());
  rows.index.reserve(static_cast<std::size_t>(rows.offset[n]));
  for (auto& f : found) rows.index.insert(rows.index.end(), f.begin(), f.end());
  return rows;
}

NeighborRows find_neighbors_brute_force(const std::vector<Vec2>& pos, double radius,
                                        const PeriodicX& periodic) {
  const auto n = static_cast<std::int64_t>(pos.size());
  NeighborRows rows;
  rows.offset.assign(static_cast<std::size_t>(n) + 1, 0);
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::int64_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double dx = periodic.wrap(pos[j].x() - pos[i].x());
      const double dy = pos[j].y() - pos[i].y();
      if (dx * dx + dy * dy < radius * radius) rows.index.push_back(static_cast<std::int32_t>(j));
    }
    rows.offset[i + 1] = static_cast<std::int64_t>(rows.index.size());
  }
  return rows;
}

}  // namespace embank::solver
