#pragma once
// The failure mechanisms of a particle state: the moving mass, the plastic zones, and for
// each zone that is a shear band its centre line and, where the band is one, a circular
// arc fitted to it (Ceres) with its sliding mass. Pure functions on per-particle arrays
// (ParticleState), so that they are tested without a results file; results_reader.h
// fills a ParticleState from a snapshot.
//
// Definitions (docs/results-format.md, "Post-processing"):
//  * Moving mass: soil particles whose displacement relative to the base, |u - u_base|,
//    exceeds `moving_threshold` [m].
//  * Plastic zone: a connected set of soil particles whose accumulated equivalent plastic
//    strain is at least `band_fraction` times the largest in the section (and above
//    `min_plastic_strain`); two such particles are connected when their initial positions
//    are within `link_distance` (0: twice the spacing s, s the square root of the median
//    particle area). Zones of fewer than `min_zone_particles` are isolated plastic points
//    and are dropped. Each zone is a mechanism of its own: two slopes that yield apart give
//    two zones.
//  * Centre line of a zone: the zone's particles binned along its principal axis (the
//    plastic-strain-weighted covariance's major axis) in bins of `bin_width` (0: 2 s); in
//    each bin, the plastic-strain-weighted mean position. Length: the polyline's length
//    plus one bin; thickness: the zone's area over its length.
//  * Shear band (a slip mechanism): a zone whose length is at least `min_aspect` times its
//    thickness and at least 4 s. A zone that is not one (a blob, distributed yielding) is
//    reported, but no slip surface is made of it.
//  * Circle of a band: centre (xc, yc) and radius R minimising sum_i (|p_i - c| - R)^2 over
//    the centre line's points (Ceres, Levenberg-Marquardt, started from the Kasa fit),
//    with at least `min_points` points; a bin with a particle within 1.5 s of the ground or
//    of the bottom of the soil is left out (the band is cut off there and its centre
//    biased). It is the band's slip circle only when (a) the band
//    lies below the centre (a slip surface is concave upwards), (b) the RMS residual is at
//    most the larger of the band's thickness and s, (c) the lower arc meets the ground on
//    both sides of the band (entry and exit), and (d) the band covers at least
//    `min_coverage` of the arc between entry and exit (by angle about the centre); else the
//    band is reported without a circle and says which test failed.
//  * Ground: for each vertical strip of width `bin_width` the top of the soil particles (the
//    highest y in the strip, initial configuration x0). Entry and exit: where the lower arc
//    crosses the ground (linear interpolation between strip centres), around the middle of
//    the band; entry the higher. Depth: the largest vertical distance from the ground down
//    to the arc between them. Sliding mass area: the summed volume (m2 per metre) of soil
//    particles whose initial position lies above the arc between entry and exit.
//  * Side: "left" when the zone lies wholly left of the crest's centre (the middle of the
//    strips whose ground is within s of the highest), "right" when wholly right, else
//    "crest".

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
  double min_plastic_strain = 1e-4; ///< below this nothing is a zone
  double bin_width = 0.0;           ///< [m]; 0: twice the particle spacing
  double link_distance = 0.0;       ///< [m]; 0: twice the particle spacing
  std::size_t min_zone_particles = 5;
  double min_aspect = 3.0;          ///< a band's length over its thickness, at least
  double min_coverage = 0.5;        ///< of the arc between entry and exit, by angle
  int min_points = 4;               ///< fewer centre-line points: no circle fit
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

/// One plastic zone (see the top of this file).
struct PlasticZone {
  std::vector<std::size_t> particles;  ///< its particles, by id
  double area = 0.0;                   ///< [m2] per metre
  double max_plastic_strain = 0.0;
  double length = 0.0, thickness = 0.0;  ///< [m]
  double x_min = 0.0, x_max = 0.0;     ///< initial positions [m]
  std::string side;                    ///< "left", "right" or "crest"
  bool band = false;                   ///< a shear band: a slip mechanism
  std::vector<Vec2d> centre_line;      ///< [m], from its lower-x end
  /// valid: the band's slip circle (all four tests passed); else message says why not
  CircleFit circle;
  double arc_coverage = 0.0;           ///< share of the arc between entry and exit the band covers
  std::string description;             ///< what the zone is, in words
};

struct FailureSurface {
  std::vector<std::uint8_t> moving;   ///< 1 for particles of the moving mass
  double moving_area = 0.0;           ///< [m2]
  std::size_t moving_count = 0;
  bool has_plastic_strain = false;
  double max_plastic_strain = 0.0;
  double spacing = 0.0;               ///< s [m]
  double bin_width = 0.0;             ///< used [m]
  double crest_x = 0.0;               ///< the crest's centre [m]
  std::vector<PlasticZone> zones;     ///< largest area first
  std::size_t mechanisms = 0;         ///< zones that are bands
  /// "no slip mechanism: why", or the mechanisms in words.
  std::string summary;
  /// The band with a slip circle of the largest sliding area whose mass slides towards
  /// `direction` (+1: +x, -1: -x, 0: either), or nullptr.
  const PlasticZone* circle_mechanism(int direction = 0) const;
};

/// Least-squares circle through points (Ceres), started from the Kasa algebraic fit.
CircleFit fit_circle(const std::vector<Vec2d>& points);

/// The whole analysis of one state. Without plastic strain (empty) only the moving mass
/// is computed and summary says why.
FailureSurface failure_surface(const ParticleState& state, const FailureOptions& options = {});

}  // namespace embank::postproc
