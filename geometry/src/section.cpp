#include "embank/geometry/section.h"

#include <algorithm>
#include <map>
#include <utility>

namespace embank::geometry {
namespace {

/// One slope from the crest edge down to the toe, in |x| (the right side's x): the crest
/// edge, then for each berm from the top down the foot of the slope above it and its
/// outer edge, then the toe.
std::vector<Vec2d> slope_profile(const SectionSpec& spec, double n, BermSide side) {
  std::vector<const BermSpec*> berms;
  for (const BermSpec& b : spec.berms) {
    if (b.side == BermSide::kBoth || b.side == side) berms.push_back(&b);
  }
  std::sort(berms.begin(), berms.end(),
            [](const BermSpec* p, const BermSpec* q) { return p->height > q->height; });
  double x = 0.5 * spec.crest_width, y = spec.height;
  std::vector<Vec2d> profile{{x, y}};
  for (const BermSpec* b : berms) {
    x += n * (y - b->height);
    profile.push_back({x, b->height});
    x += b->width;
    profile.push_back({x, b->height});
    y = b->height;
  }
  x += n * y;
  profile.push_back({x, 0.0});
  return profile;
}

class OutlineBuilder {
 public:
  int vertex(Vec2d p) {
    const auto [it, inserted] = index_.emplace(p, static_cast<int>(out_.vertices.size()));
    if (inserted) out_.vertices.push_back(p);
    return it->second;
  }

  void face(const std::string& zone, const std::vector<Vec2d>& points) {
    OutlineFace f;
    f.zone = zone;
    for (const Vec2d& p : points) {
      const int v = vertex(p);
      if (f.loop.empty() || f.loop.back() != v) f.loop.push_back(v);
    }
    while (f.loop.size() > 1 && f.loop.front() == f.loop.back()) f.loop.pop_back();
    for (std::size_t k = 0; k < f.loop.size(); ++k) {
      const int a = f.loop[k], b = f.loop[(k + 1) % f.loop.size()];
      const auto key = std::minmax(a, b);
      if (edge_index_.emplace(key, static_cast<int>(out_.edges.size())).second) {
        out_.edges.push_back({a, b, ""});
      }
      ++uses_[key];
    }
    out_.faces.push_back(std::move(f));
  }

  SectionOutline finish(double x_left, double x_right, double y_bottom) {
    out_.x_left = x_left;
    out_.x_right = x_right;
    out_.y_bottom = y_bottom;
    for (OutlineEdge& e : out_.edges) {
      if (uses_.at(std::minmax(e.a, e.b)) > 1) continue;  // an interface
      const Vec2d p = out_.vertices[static_cast<std::size_t>(e.a)];
      const Vec2d q = out_.vertices[static_cast<std::size_t>(e.b)];
      if (p[0] == q[0] && p[0] == x_left) {
        e.group = "left";
      } else if (p[0] == q[0] && p[0] == x_right) {
        e.group = "right";
      } else if (p[1] == q[1] && p[1] == y_bottom) {
        e.group = "base";
      } else {
        e.group = "surface";
      }
    }
    return std::move(out_);
  }

 private:
  SectionOutline out_;
  std::map<Vec2d, int> index_;
  std::map<std::pair<int, int>, int> edge_index_;
  std::map<std::pair<int, int>, int> uses_;
};

}  // namespace

SectionOutline section_outline(const SectionSpec& spec) {
  const std::vector<Vec2d> right = slope_profile(spec, spec.slope_right, BermSide::kRight);
  std::vector<Vec2d> left = slope_profile(spec, spec.slope_left, BermSide::kLeft);
  for (Vec2d& p : left) p[0] = -p[0];
  const Vec2d toe_left = left.back(), toe_right = right.back();
  const Vec2d crest_center{0.0, spec.height};
  const double x_left = toe_left[0] - spec.margin_left;
  const double x_right = toe_right[0] + spec.margin_right;

  OutlineBuilder b;
  // The embankment, counter-clockwise from the left toe.
  std::vector<Vec2d> body{toe_left};
  for (auto it = right.rbegin(); it != right.rend(); ++it) body.push_back(*it);
  body.push_back(crest_center);
  for (const Vec2d& p : left) body.push_back(p);
  b.face(spec.zone, body);
  // The layers, from the top down.
  double y_top = 0.0;
  for (std::size_t k = 0; k < spec.foundation.size(); ++k) {
    const double y_bottom = y_top - spec.foundation[k].thickness;
    std::vector<Vec2d> layer{{x_left, y_bottom}, {x_right, y_bottom}, {x_right, y_top}};
    if (k == 0) {
      layer.push_back(toe_right);
      layer.push_back(toe_left);
    }
    layer.push_back({x_left, y_top});
    b.face(spec.foundation[k].name, layer);
    y_top = y_bottom;
  }
  SectionOutline out = b.finish(x_left, x_right, y_top);
  out.points = {{"crest_center", crest_center},
                {"crest_left", left.front()},
                {"crest_right", right.front()},
                {"toe_left", toe_left},
                {"toe_right", toe_right}};
  return out;
}

SectionModel section_model(const SectionOutline& outline, const std::string& origin,
                           const std::string& origin_key) {
  SectionModel m;
  m.origin = origin;
  m.origin_key = origin_key;
  for (std::size_t f = 0; f < outline.faces.size(); ++f) {
    const OutlineFace& face = outline.faces[f];
    m.zone_names.push_back(face.zone);
    ModelSurface s;
    s.tag = static_cast<int>(f) + 1;
    s.zone = static_cast<std::int32_t>(f);
    for (std::size_t k = 0; k < face.loop.size(); ++k) {
      s.outline.push_back(
          {outline.vertices[static_cast<std::size_t>(face.loop[k])],
           outline.vertices[static_cast<std::size_t>(face.loop[(k + 1) % face.loop.size()])]});
    }
    m.surfaces.push_back(std::move(s));
  }
  for (const OutlineEdge& e : outline.edges) {
    if (e.group.empty()) continue;
    m.curves[e.group].push_back({outline.vertices[static_cast<std::size_t>(e.a)],
                                 outline.vertices[static_cast<std::size_t>(e.b)]});
  }
  m.points = outline.points;
  return m;
}

}  // namespace embank::geometry
