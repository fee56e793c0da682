#pragma once
// From a section's geometry to particles, without gmsh. A SectionModel is what a gmsh
// model (built from parameters or read from a file, gmsh_model.h) says about a section:
// the outline of each surface as straight segments, the physical curve groups (base,
// left, right, surface) and the physical points. fill_section() turns it into the
// ParticleLattice the solver runs and the report `embank section` prints.
//
// What it does (docs/geometry.md has the figures):
//  * Lattice: the scene's lattice (square or hexagonal), anchored at the lower-left corner
//    of the section's bounding box (x_min, y_min): site (i, j) is at that corner plus
//    geometry::site(type, l0, i, j). The base of a flat-bottomed section then lies half a
//    row below the first row, like the edge of a [[bodies]] rectangle.
//  * Zones: a site belongs to a surface when it is inside its outline by the even-odd
//    rule on a horizontal scan line through the site's row (outline segments crossing the
//    row, sorted; sites in [x0, x1), [x2, x3), ...). A segment takes part in row y when
//    y_low <= y < y_high, so a row exactly on a horizontal edge belongs to the surface
//    above it and a site exactly on a slanted or vertical edge to the surface right of it:
//    the half-open convention of rectangles. Surfaces that share a curve share its
//    segments, so every site of a shared interface lands in exactly one zone.
//  * Walls: a wall curve group (base, or a side of type fixed/base) gets every site that
//    is not soil and lies within `wall_thickness` (re) of one of its segments, measured
//    along the segment's outward normal (the strip over the segment), plus the corner
//    region where two wall segments meet at a convex corner (a miter for a turn of up to
//    90 degrees, so a right-angled corner gets the full square; a fan of such miters for
//    sharper corners). Every soil particle then sees a full neighbourhood across a wall
//    curve.
//  * Ids: all particles (soil and wall) sorted by the Morton code of their lattice indices
//    (morton.h); stable for a given scene and model.
// Errors are InputError naming the model's origin (the .geo/.msh file, or the scene for a
// parametric section) or the scene key (lattice.l0) and what was expected.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "embank/core/scene.h"
#include "embank/geometry/particle_lattice.h"

namespace embank::geometry {

struct Segment {
  Vec2d a{0.0, 0.0}, b{0.0, 0.0};  ///< [m]
};

/// One surface of a zone: closed loops of segments (outer boundary and holes, in any
/// order and orientation), so that the even-odd rule gives its interior.
struct ModelSurface {
  int tag = 0;            ///< gmsh surface tag, for messages
  std::int32_t zone = 0;  ///< index into SectionModel::zone_names
  std::vector<Segment> outline;
};

struct NamedPoint {
  std::string name;
  Vec2d position{0.0, 0.0};  ///< [m]
};

struct SectionModel {
  std::string origin;      ///< the file the model came from, or the scene; for messages
  std::string origin_key;  ///< scene key of the model (geometry.file, geometry.section)
  std::vector<std::string> zone_names;
  std::vector<ModelSurface> surfaces;
  /// Physical curve groups by name (base, left, right, surface), as segments.
  std::map<std::string, std::vector<Segment>> curves;
  std::vector<NamedPoint> points;  ///< physical points, in the model's order
};

/// The bounding box of the surfaces' outlines {x_min, y_min, x_max, y_max} [m].
std::array<double, 4> model_bounds(const SectionModel& model);

/// Checks that every surface outline is closed (each vertex joins an even number of its
/// segments) and does not cross itself, that every segment on the outer boundary of the
/// zones (bounding one surface only) is in exactly one of the curve groups, and that the
/// groups hold only such segments. Throws InputError(model.origin, 0, model.origin_key).
void check_section_model(const SectionModel& model);

/// A wall built along a curve group of the model.
struct CurveWall {
  std::string group;           ///< "base", "left" or "right"
  std::int32_t wall = 0;       ///< ParticleLattice::wall of its particles
  std::int32_t zone = 0;       ///< ParticleLattice::zone of its particles
  std::int32_t material = -1;  ///< material index; -1: that of the zone across the segment
};

/// A rectangle of wall particles ([[walls]] of a section scene), half-open like [[bodies]];
/// it takes the free sites (not soil, not in an earlier wall) inside it.
struct RectangleWall {
  std::string name;
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< [m]
  std::int32_t wall = 0, zone = 0, material = 0;
};

struct FillSpec {
  LatticeType type = LatticeType::kHexagonal;
  double l0 = 0.0;                           ///< [m]
  double wall_thickness = 0.0;               ///< [m], at least re
  std::vector<std::int32_t> zone_material;   ///< material index of each model zone
  std::vector<std::string> wall_zone_names;  ///< zone names after the model's, by zone index
  std::vector<CurveWall> curve_walls;        ///< in priority order (earlier claims first)
  std::vector<RectangleWall> rectangle_walls;
  std::vector<NamedPoint> monitors;  ///< snapped to the nearest soil particle
  bool periodic = false;             ///< x-periodic section: checked to be periodic, no side walls
  std::string scene;                 ///< the scene file, for errors about lattice keys
};

struct ZoneReport {
  std::string name;
  std::int32_t material = 0;
  std::size_t particles = 0;
  double area = 0.0;        ///< of its surfaces [m2]
  double area_error = 0.0;  ///< (particles x site area - area) / area
};

struct WallReport {
  std::string name;  ///< zone name of the wall particles
  std::int32_t wall = 0;
  std::size_t particles = 0;
};

struct MonitorReport {
  std::string name;
  Vec2d requested{0.0, 0.0};   ///< [m]
  std::size_t particle = 0;    ///< id of the nearest soil particle (lowest id on ties)
  Vec2d position{0.0, 0.0};    ///< of that particle [m]
  double snap_distance = 0.0;  ///< [m]
};

/// What `embank section` reports about a lattice.
struct LatticeReport {
  Vec2d anchor{0.0, 0.0};                   ///< where site (0, 0)'s cell corner is [m]
  std::array<double, 4> particle_bounds{};  ///< x_min, y_min, x_max, y_max of all particles
  std::vector<ZoneReport> zones;            ///< soil zones, by zone index
  std::vector<WallReport> walls;            ///< wall zones, in zone order
  std::vector<MonitorReport> monitors;
};

struct SectionLattice {
  ParticleLattice lattice;
  LatticeReport report;
};

/// Fills the model (checked with check_section_model first) as described at the top.
/// Throws InputError for: l0 not smaller than the section's width and height
/// (lattice.l0), a zone without sites or thinner than about 2 l0 (no site at least
/// l0 - row_spacing/2 from its outline; lattice.l0), overlapping surfaces (the model's
/// origin), a periodic section whose width is not a whole number of l0 or whose two sides
/// differ, a rectangle wall without a free site.
SectionLattice fill_section(const SectionModel& model, const FillSpec& spec);

/// The nearest soil particle to each point: lowest id among the nearest (the solver's
/// rule, so that both name the same particle).
std::vector<MonitorReport> snap_monitors(const ParticleLattice& lattice,
                                         const std::vector<NamedPoint>& points);

/// Area of the region inside `outline` by the even-odd rule [m2]: exact for polygons
/// (the inside length is linear in y between vertex heights).
double outline_area(const std::vector<Segment>& outline);

/// Whether `p` is inside `outline` by the even-odd rule (a horizontal ray to +x).
bool inside_outline(const std::vector<Segment>& outline, Vec2d p);

}  // namespace embank::geometry
