#pragma once
// Residual displacements of a run, relative to the base (docs/results-format.md,
// "Post-processing: residual displacements").
//
//  * Base: the particles of the zone named "base" (a section's base wall); without one,
//    the zone of the scene's damping.reference_wall; without that, none, and displacements
//    are relative to the fixed frame. u_base(t) is the mean snapshot displacement of the
//    base particles; every displacement below is u - u_base at the same snapshot.
//  * Surface particles: the soil particles on top of each lattice column (the particles
//    sharing one initial x, the highest y0).
//  * Crest: for a section ([geometry] source = "section"), the surface particles with
//    |x0| <= crest_width / 2 and y0 within one particle spacing of the highest crest
//    particle; for other scenes the surface particles within one spacing of the highest.
//    Crest centre: the crest particle nearest to x = 0 (section) or to the crest's middle.
//  * Slopes (sections only): the surface particles with |x0| > crest_width / 2 and y0 > 0
//    (above the toe level), left (x0 < 0) and right.
//  * Crest settlement: minus the mean vertical displacement of the crest particles
//    (positive downwards), and minus that of the crest-centre particle.
//  * Monitors: the particles named in the root attribute monitor_particles (written by
//    embank run); without it, the soil particle nearest to each [[monitors]] position.
//  * Time histories at the snapshot times; the residual value is the last snapshot's (the
//    end of the last stage).

#include <cstddef>
#include <string>
#include <vector>

#include "embank/postproc/results_reader.h"

namespace embank::postproc {

/// A group of particles followed through the snapshots: mean displacement relative to the
/// base, per snapshot.
struct DisplacementSeries {
  std::string name;                  ///< "crest", "crest_center", "slope_left", "monitor:<name>"
  std::vector<std::size_t> particles;
  std::vector<double> ux, uy, total; ///< [m], one per snapshot; total = |(ux, uy)| of the mean
  double residual_ux = 0.0, residual_uy = 0.0, residual_total = 0.0;  ///< last snapshot [m]
};

struct ResidualDisplacements {
  std::string base;                  ///< the base zone's name, or "" (fixed frame)
  std::vector<double> time;          ///< snapshot times [s]
  std::vector<std::string> stage;    ///< snapshot stages
  std::vector<DisplacementSeries> series;
  double crest_settlement = 0.0;          ///< mean over the crest [m], positive down
  double crest_center_settlement = 0.0;   ///< [m], positive down
  double max_lateral = 0.0;               ///< largest |residual ux| of the surface groups [m]
  bool has_crest = false;
  const DisplacementSeries* find(const std::string& name) const;
};

/// Surface particles (top of each lattice column of soil).
std::vector<std::size_t> surface_particles(const std::vector<Vec2d>& x0, const std::vector<std::int32_t>& kind);

/// The whole analysis of a results file (snapshots without displacement are skipped).
ResidualDisplacements residual_displacements(const ResultsReader& results);

/// u - u_base of every particle at a snapshot (empty when the snapshot has no displacement).
std::vector<Vec2d> relative_displacement(const ResultsReader& results, std::size_t snapshot,
                                         const std::vector<std::size_t>& base);

/// The base particles (see the top of this file) and the zone name ("" when none).
std::vector<std::size_t> base_particles(const ResultsReader& results, std::string& zone_name);

}  // namespace embank::postproc
