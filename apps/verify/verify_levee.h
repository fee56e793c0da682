#pragma once
// The crest settlement of a levee section run, shared by the levee verification cases.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "embank/core/error.h"
#include "embank/postproc/residual.h"
#include "embank/solver/simulation.h"

namespace embank::verify {

/// The crest settlement of docs/results-format.md (postproc/residual.h, what `embank
/// analyse` reports) [m], downwards positive: minus the mean vertical displacement,
/// relative to the base, of the surface particles with |x0| <= crest_width / 2 within one
/// spacing of the highest.
inline double crest_settlement(const solver::Simulation& sim, double crest_width) {
  const solver::ParticleSet& ps = sim.particles();
  std::vector<Vec2d> x0(ps.size());
  std::vector<std::int32_t> kind(ps.size());
  std::vector<double> areas;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    x0[i] = {ps.x0[i].x(), ps.x0[i].y()};
    kind[i] = ps.is_soil(i) ? 0 : 1;
    if (ps.is_soil(i)) areas.push_back(ps.volume[i]);
  }
  std::nth_element(areas.begin(), areas.begin() + static_cast<std::ptrdiff_t>(areas.size() / 2), areas.end());
  const double spacing = std::sqrt(areas[areas.size() / 2]);
  std::vector<std::size_t> crest;
  double y_top = -std::numeric_limits<double>::infinity();
  for (std::size_t i : postproc::surface_particles(x0, kind)) {
    if (std::abs(x0[i][0]) > 0.5 * crest_width + 1e-9) continue;
    crest.push_back(i);
    y_top = std::max(y_top, x0[i][1]);
  }
  solver::SnapshotFields f;
  sim.snapshot_fields(f);  // displacements relative to the base wall
  double uy = 0.0;
  std::size_t n = 0;
  for (std::size_t i : crest) {
    if (x0[i][1] < y_top - spacing) continue;
    uy += f.displacement[2 * i + 1];
    ++n;
  }
  if (n == 0) throw RunError("the levee has no crest particles");
  return -uy / static_cast<double>(n);
}

}  // namespace embank::verify
