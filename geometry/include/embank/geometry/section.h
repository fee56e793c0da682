#pragma once
// The outline of a parametric embankment section ([geometry.section], SectionSpec): a
// planar straight-line graph of vertices, edges and faces that gmsh_model.h turns into a
// gmsh model (points, lines, curve loops, plane surfaces, physical groups) and that
// section_model() turns directly into the SectionModel fill.h fills.
//
// Coordinates (SectionSpec): x = 0 at the crest centre, y = 0 at the toe level, crest at
// y = H; foundation layers below y = 0 from the top down, total depth D. On each side the
// slope falls at 1:n from the crest edge, interrupted by the side's berms (a bench of
// `width` at `height`), down to the toe at y = 0; the ground runs `margin` beyond the toe.
// The section spans x_left = toe_left - margin_left to x_right = toe_right + margin_right.
//
// Faces: the embankment (toe_left, toe_right, the right slope up to the crest, the crest,
// the left slope down) and one rectangle [x_left, x_right] x [y_bottom, y_top] per layer;
// the top layer's upper edge is split at the toes so that it shares the edge toe_left-
// toe_right with the embankment. Edge groups: `base` the horizontal edges at y = -D (the
// embankment's bottom when there is no foundation), `left`/`right` the vertical edges at
// x_left/x_right, `surface` every other edge on the outer boundary, none for interfaces.
// Named points: crest_center (0, H), crest_left (-c/2, H), crest_right (c/2, H),
// toe_left, toe_right (on y = 0), all vertices of the outline.

#include <string>
#include <vector>

#include "embank/core/scene.h"
#include "embank/geometry/fill.h"

namespace embank::geometry {

struct OutlineEdge {
  int a = 0, b = 0;   ///< vertex indices
  std::string group;  ///< "base", "left", "right", "surface", or "" for an interface
};

struct OutlineFace {
  std::string zone;
  std::vector<int> loop;  ///< vertex indices, counter-clockwise, not repeating the first
};

struct SectionOutline {
  std::vector<Vec2d> vertices;     ///< distinct
  std::vector<OutlineEdge> edges;  ///< distinct, each a->b in the first face that uses it
  std::vector<OutlineFace> faces;  ///< the embankment first, then the layers top to bottom
  std::vector<NamedPoint> points;  ///< the five named points, in the order above
  double x_left = 0.0, x_right = 0.0, y_bottom = 0.0;  ///< [m]
};

/// The outline of a section that passed the scene checks (scene.cpp: berms below the
/// crest, no two at one height on a slope, margins only with a foundation).
SectionOutline section_outline(const SectionSpec& spec);

/// The outline as a SectionModel with zones in face order (embankment, layers), curve
/// groups from the edge groups and the named points; `origin`/`origin_key` for messages.
SectionModel section_model(const SectionOutline& outline, const std::string& origin,
                           const std::string& origin_key);

}  // namespace embank::geometry
