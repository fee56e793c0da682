#pragma once
// The failure mechanism of a particle state: the moving mass, the slip surface along the
// centre of the plastic shear band, a circular arc fitted to it (Ceres), the sliding mass.
// Pure functions on per-particle arrays (ParticleState), so that they are tested without
// a results file; results_reader.h fills a ParticleState from a snapshot.
//
// Definitions (docs/results-format.md, "Post-processing"):
//  * Moving mass: soil particles whose displacement relative to the base, |u - u_base|,
//    exceeds `moving_threshold` [m].
//  * Shear band: soil particles whose accumulated equivalent plastic strain is at least
//    `band_fraction` times the largest in the section (and above `min_plastic_strain`).
//  * Slip surface (polyline): the band is cut into vertical strips of width `strip_width`
//    (0: 2 l0, l0 from the particles' spacing); in each strip holding band particles, the
//    point (strip centre, plastic-strain-weighted mean y of the strip's band particles).
//    So the polyline follows the centre of the band where the band runs across the strips
//    (the base of a slip circle); near-vertical parts (a scarp) are represented coarsely.
//    A strip whose band particles come within 1.5 spacings of the ground or of the bottom
//    of the soil is left out: there the band is cut off and its centre biased.
//  * Circle fit: centre (xc, yc) and radius R minimising sum_i (|p_i - c| - R)^2 over the
//    polyline's points (Ceres, Levenberg-Marquardt with automatic derivatives, started
//    from the algebraic Kasa fit); residuals |p_i - c| - R reported as RMS and max.
//  * Ground: for each strip the top of the soil particles (the highest y in the strip,
//    in the initial configuration x0). Entry and exit: where the lower arc of the fitted
//    circle crosses the ground (linear interpolation between strip centres), upslope and
//    downslope; depth: the largest vertical distance from the ground down to the arc
//    between them.
//  * Sliding mass area: the summed volume (m2 per metre) of soil particles whose initial
//    position lies above the arc between entry and exit.

#include <cstdint>
#include <string>
#include <vector>

#include "embank/core/scene.h"

namespace embank::postproc {

struct ParticleState {
  std::vector<Vec2d> x0;               ///< initial positions [m]
  std::vector<std::int32_t> kind;      ///< 0 soil, 1 wall
  std::vector<double> volume;          ///< [m2]
  std::vector<Vec2d> displacement;     ///< [m], relative to the base (see residual.h)
  std::vector<double> plastic_strain;  ///< accumulated equivalent plastic strain; may be empty
};

struct FailureOptions {
  double moving_threshold = 0.01;   ///< [m]
  double band_fraction = 0.5;       ///< of the largest plastic strain
  double min_plastic_strain = 1e-4; ///< below this nothing is a band
  double strip_width = 0.0;         ///< [m]; 0: twice the particle spacing
  int min_points = 4;               ///< fewer polyline points: no circle fit
};

struct CircleFit {
  bool valid = false;
  double xc = 0.0, yc = 0.0, r = 0.0;  ///< [m]
  double rms_residual = 0.0, max_residual = 0.0;  ///< [m]
  int points = 0;
  bool has_entry_exit = false;
  Vec2d entry{0.0, 0.0}, exit{0.0, 0.0};  ///< on the ground [m], entry the higher
  double depth = 0.0;                     ///< [m]
  double sliding_area = 0.0;              ///< [m2] per metre
  std::string message;                    ///< why not valid, or Ceres' summary line
};

struct FailureSurface {
  std::vector<std::uint8_t> moving;   ///< 1 for particles of the moving mass
  double moving_area = 0.0;           ///< [m2]
  std::size_t moving_count = 0;
  bool has_plastic_strain = false;
  double max_plastic_strain = 0.0;
  std::vector<Vec2d> slip_polyline;   ///< [m], by increasing x
  CircleFit circle;
  double strip_width = 0.0;           ///< used [m]
};

/// Least-squares circle through points (Ceres), started from the Kasa algebraic fit.
CircleFit fit_circle(const std::vector<Vec2d>& points);

/// The whole analysis of one state. Without plastic strain (empty) only the moving mass
/// is computed and circle.message says why.
FailureSurface failure_surface(const ParticleState& state, const FailureOptions& options = {});

}  // namespace embank::postproc
