#include "embank/geometry/fill.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <utility>

#include "embank/core/error.h"
#include "embank/geometry/lattice.h"
#include "embank/geometry/morton.h"

namespace embank::geometry {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec2d add(Vec2d a, Vec2d b) { return {a[0] + b[0], a[1] + b[1]}; }
Vec2d sub(Vec2d a, Vec2d b) { return {a[0] - b[0], a[1] - b[1]}; }
Vec2d scale(Vec2d a, double s) { return {a[0] * s, a[1] * s}; }
double dot(Vec2d a, Vec2d b) { return a[0] * b[0] + a[1] * b[1]; }
double cross(Vec2d a, Vec2d b) { return a[0] * b[1] - a[1] * b[0]; }
double norm(Vec2d a) { return std::hypot(a[0], a[1]); }
Vec2d unit(Vec2d a) { return scale(a, 1.0 / norm(a)); }
Vec2d rotate(Vec2d a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * a[0] - s * a[1], s * a[0] + c * a[1]};
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}
std::string fmt(Vec2d p) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%.6g, %.6g)", p[0], p[1]);
  return buf;
}
std::string in_quotes(const std::string& s) { return "\"" + s + "\""; }

/// A segment with its endpoints in a canonical order, to find the same segment in two
/// outlines (shared curves give bitwise-equal endpoints).
using SegmentKey = std::array<double, 4>;
SegmentKey key_of(const Segment& s) {
  if (s.a < s.b) return {s.a[0], s.a[1], s.b[0], s.b[1]};
  return {s.b[0], s.b[1], s.a[0], s.a[1]};
}

bool degenerate(const Segment& s) { return s.a == s.b; }

/// Even-odd scan lines of a set of segments. crossings() answers for increasing y with a
/// sweep over the segments sorted by their lower end (any order works, only slower).
/// A segment takes part in row y when y_low - tol <= y < y_high - tol: the half-open rule
/// with a tolerance far below the spacing, so that round-off in a site's coordinate does
/// not flip membership; horizontal segments never take part.
class ScanLines {
 public:
  ScanLines(const std::vector<Segment>& segments, double tol) : tol_(tol) {
    for (const Segment& s : segments) {
      if (s.a[1] == s.b[1]) continue;
      const bool up = s.a[1] < s.b[1];
      edges_.push_back(up ? Edge{s.a, s.b} : Edge{s.b, s.a});
    }
    std::sort(edges_.begin(), edges_.end(),
              [](const Edge& p, const Edge& q) { return p.lo[1] < q.lo[1]; });
  }

  /// Sorted x of the crossings of row y.
  void crossings(double y, std::vector<double>& xs) {
    if (y < last_y_) {  // a query below the previous one restarts the sweep
      next_ = 0;
      active_.clear();
    }
    last_y_ = y;
    while (next_ < edges_.size() && edges_[next_].lo[1] - tol_ <= y) active_.push_back(next_++);
    xs.clear();
    std::size_t keep = 0;
    for (const std::size_t e : active_) {
      const Edge& ed = edges_[e];
      if (y >= ed.hi[1] - tol_) continue;  // done for every later row too
      active_[keep++] = e;
      if (y < ed.lo[1] - tol_) continue;
      xs.push_back(ed.lo[0] + (y - ed.lo[1]) * (ed.hi[0] - ed.lo[0]) / (ed.hi[1] - ed.lo[1]));
    }
    active_.resize(keep);
    std::sort(xs.begin(), xs.end());
  }

 private:
  struct Edge {
    Vec2d lo, hi;
  };
  double tol_;
  std::vector<Edge> edges_;
  std::vector<std::size_t> active_;
  std::size_t next_ = 0;
  double last_y_ = -kInf;
};

/// Uniform hash grid of segments for "nearest segment within r" queries.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<Segment>& segments, double cell) : segs_(segments), cell_(cell) {
    for (std::size_t k = 0; k < segs_.size(); ++k) {
      const Segment& s = segs_[k];
      const auto c0 = cell_of(std::min(s.a[0], s.b[0])), c1 = cell_of(std::max(s.a[0], s.b[0]));
      const auto r0 = cell_of(std::min(s.a[1], s.b[1])), r1 = cell_of(std::max(s.a[1], s.b[1]));
      for (std::int64_t r = r0; r <= r1; ++r) {
        for (std::int64_t c = c0; c <= c1; ++c) cells_[key(c, r)].push_back(k);
      }
    }
  }

  /// Distance from p to the nearest segment if one is within r, else infinity.
  double nearest_within(Vec2d p, double r) const {
    double best = kInf;
    for (std::int64_t rr = cell_of(p[1] - r); rr <= cell_of(p[1] + r); ++rr) {
      for (std::int64_t c = cell_of(p[0] - r); c <= cell_of(p[0] + r); ++c) {
        const auto it = cells_.find(key(c, rr));
        if (it == cells_.end()) continue;
        for (const std::size_t k : it->second) best = std::min(best, distance(p, segs_[k]));
      }
    }
    return best <= r ? best : kInf;
  }

  static double distance(Vec2d p, const Segment& s) {
    const Vec2d d = sub(s.b, s.a);
    const double len2 = dot(d, d);
    const double u = len2 > 0.0 ? std::clamp(dot(sub(p, s.a), d) / len2, 0.0, 1.0) : 0.0;
    return norm(sub(p, add(s.a, scale(d, u))));
  }

 private:
  std::int64_t cell_of(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }
  static std::int64_t key(std::int64_t c, std::int64_t r) { return (r << 32) ^ (c & 0xffffffff); }
  const std::vector<Segment>& segs_;
  double cell_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

/// Whether segments p and q cross or overlap other than by sharing an endpoint.
bool segments_cross(const Segment& p, const Segment& q, Vec2d& where) {
  const Vec2d r = sub(p.b, p.a), s = sub(q.b, q.a);
  const double denom = cross(r, s);
  const Vec2d qp = sub(q.a, p.a);
  const double scale_len = std::max(norm(r), norm(s));
  const double eps = 1e-12 * scale_len * scale_len;
  if (std::abs(denom) <= eps) {
    if (std::abs(cross(qp, r)) > eps) return false;  // parallel, apart
    // Collinear: overlapping by more than a point?
    const double rr = dot(r, r);
    double t0 = dot(qp, r) / rr, t1 = t0 + dot(s, r) / rr;
    if (t0 > t1) std::swap(t0, t1);
    const double lo = std::max(t0, 0.0), hi = std::min(t1, 1.0);
    if (hi - lo > 1e-12) {
      where = add(p.a, scale(r, 0.5 * (lo + hi)));
      return true;
    }
    return false;
  }
  const double t = cross(qp, s) / denom, u = cross(qp, r) / denom;
  const double e = 1e-12;
  if (t < -e || t > 1 + e || u < -e || u > 1 + e) return false;
  const bool shared = p.a == q.a || p.a == q.b || p.b == q.a || p.b == q.b;
  if (shared) return false;  // adjacent segments meet at their common vertex
  where = add(p.a, scale(r, t));
  return true;
}

struct Run {
  std::int64_t i0 = 0, i1 = 0;  ///< sites i0..i1 inclusive
  std::int32_t zone = 0;
  std::int32_t surface = 0;
};

struct Claim {
  std::int32_t wall = 0, zone = 0, material = 0;
};

/// The lattice of a section: anchored site positions and the index ranges of an interval.
class AnchoredLattice {
 public:
  AnchoredLattice(LatticeType type, double l0, Vec2d anchor)
      : type_(type), l0_(l0), dy_(row_spacing(type, l0)), anchor_(anchor), tol_(1e-9 * l0) {}

  Vec2d position(std::int64_t i, std::int64_t j) const {
    const LatticeSite s = site(type_, l0_, i, j);
    return {anchor_[0] + s.x, anchor_[1] + s.y};
  }
  double row_y(std::int64_t j) const { return position(0, j)[1]; }
  double tol() const { return tol_; }
  double dy() const { return dy_; }

  /// Rows whose y may lie in [y0, y1] (one extra on each side; the scan decides).
  std::pair<std::int64_t, std::int64_t> rows(double y0, double y1) const {
    return {static_cast<std::int64_t>(std::floor((y0 - anchor_[1]) / dy_ - 0.5)) - 1,
            static_cast<std::int64_t>(std::ceil((y1 - anchor_[1]) / dy_ - 0.5)) + 1};
  }

  /// Sites of row j with a - tol <= x < b - tol, decided on the positions themselves.
  std::pair<std::int64_t, std::int64_t> sites(double a, double b, std::int64_t j) const {
    const double shift = position(0, j)[0] - anchor_[0] - 0.5 * l0_;
    auto i0 = static_cast<std::int64_t>(std::floor((a - anchor_[0] - shift) / l0_ - 0.5)) - 1;
    while (position(i0, j)[0] < a - tol_) ++i0;
    auto i1 = static_cast<std::int64_t>(std::ceil((b - anchor_[0] - shift) / l0_ - 0.5)) + 1;
    while (position(i1, j)[0] >= b - tol_) --i1;
    return {i0, i1};
  }

  /// Calls f(j, i0, i1) for the runs of sites inside `polygon` (even-odd, half-open).
  template <typename F>
  void scan(const std::vector<Segment>& polygon, F&& f) const {
    double y0 = kInf, y1 = -kInf;
    for (const Segment& s : polygon) {
      y0 = std::min({y0, s.a[1], s.b[1]});
      y1 = std::max({y1, s.a[1], s.b[1]});
    }
    if (polygon.empty()) return;
    ScanLines lines(polygon, tol_);
    std::vector<double> xs;
    const auto [j0, j1] = rows(y0, y1);
    for (std::int64_t j = j0; j <= j1; ++j) {
      lines.crossings(row_y(j), xs);
      for (std::size_t k = 0; k + 1 < xs.size(); k += 2) {
        const auto [i0, i1] = sites(xs[k], xs[k + 1], j);
        if (i0 <= i1) f(j, i0, i1);
      }
    }
  }

 private:
  LatticeType type_;
  double l0_, dy_;
  Vec2d anchor_;
  double tol_;
};

std::int64_t site_key(std::int64_t i, std::int64_t j) { return (j << 32) ^ (i & 0xffffffff); }

/// Which surfaces each distinct segment bounds.
std::map<SegmentKey, std::vector<std::int32_t>> segment_owners(const SectionModel& model) {
  std::map<SegmentKey, std::vector<std::int32_t>> owners;
  for (std::size_t k = 0; k < model.surfaces.size(); ++k) {
    for (const Segment& s : model.surfaces[k].outline) {
      if (!degenerate(s)) owners[key_of(s)].push_back(static_cast<std::int32_t>(k));
    }
  }
  return owners;
}

std::string surface_text(const SectionModel& model, std::size_t k) {
  const ModelSurface& s = model.surfaces[k];
  return "zone " + in_quotes(model.zone_names[static_cast<std::size_t>(s.zone)]) + " (surface " +
         std::to_string(s.tag) + ")";
}

}  // namespace

std::array<double, 4> model_bounds(const SectionModel& model) {
  std::array<double, 4> b{kInf, kInf, -kInf, -kInf};
  for (const ModelSurface& s : model.surfaces) {
    for (const Segment& seg : s.outline) {
      for (const Vec2d& p : {seg.a, seg.b}) {
        b[0] = std::min(b[0], p[0]);
        b[1] = std::min(b[1], p[1]);
        b[2] = std::max(b[2], p[0]);
        b[3] = std::max(b[3], p[1]);
      }
    }
  }
  return b;
}

double outline_area(const std::vector<Segment>& outline) {
  std::vector<double> levels;
  for (const Segment& s : outline) {
    levels.push_back(s.a[1]);
    levels.push_back(s.b[1]);
  }
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  ScanLines lines(outline, 0.0);
  std::vector<double> xs;
  double area = 0.0;
  for (std::size_t k = 0; k + 1 < levels.size(); ++k) {
    lines.crossings(0.5 * (levels[k] + levels[k + 1]), xs);
    double length = 0.0;
    for (std::size_t m = 0; m + 1 < xs.size(); m += 2) length += xs[m + 1] - xs[m];
    area += length * (levels[k + 1] - levels[k]);
  }
  return area;
}

bool inside_outline(const std::vector<Segment>& outline, Vec2d p) {
  bool inside = false;
  for (const Segment& s : outline) {
    const Vec2d lo = s.a[1] < s.b[1] ? s.a : s.b, hi = s.a[1] < s.b[1] ? s.b : s.a;
    if (!(lo[1] <= p[1] && p[1] < hi[1])) continue;
    const double x = lo[0] + (p[1] - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1]);
    if (x > p[0]) inside = !inside;
  }
  return inside;
}

void check_section_model(const SectionModel& model) {
  const auto fail = [&](const std::string& what) {
    throw InputError(model.origin, 0, model.origin_key, what);
  };
  if (model.surfaces.empty()) fail("the model has no surface (no zone to fill)");
  for (std::size_t k = 0; k < model.surfaces.size(); ++k) {
    const ModelSurface& surf = model.surfaces[k];
    std::vector<Segment> segs;
    for (const Segment& s : surf.outline) {
      if (!degenerate(s)) segs.push_back(s);
    }
    if (segs.size() < 3) {
      fail("the outline of " + surface_text(model, k) + " has fewer than 3 segments");
    }
    // Closed: every vertex joins an even number of segments.
    std::map<Vec2d, int> degree;
    for (const Segment& s : segs) {
      ++degree[s.a];
      ++degree[s.b];
    }
    for (const auto& [p, d] : degree) {
      if (d % 2 != 0) {
        fail("the outline of " + surface_text(model, k) + " is open at " + fmt(p) +
             ": a curve ends there without another one continuing it (check its Curve Loop)");
      }
    }
    // Not self-intersecting: a sweep over the segments sorted by their left end.
    std::vector<std::size_t> order(segs.size());
    for (std::size_t m = 0; m < order.size(); ++m) order[m] = m;
    const auto x_lo = [&](std::size_t m) { return std::min(segs[m].a[0], segs[m].b[0]); };
    const auto x_hi = [&](std::size_t m) { return std::max(segs[m].a[0], segs[m].b[0]); };
    std::sort(order.begin(), order.end(),
              [&](std::size_t p, std::size_t q) { return x_lo(p) < x_lo(q); });
    for (std::size_t p = 0; p < order.size(); ++p) {
      const Segment& sp = segs[order[p]];
      const double y_lo = std::min(sp.a[1], sp.b[1]), y_hi = std::max(sp.a[1], sp.b[1]);
      for (std::size_t q = p + 1; q < order.size() && x_lo(order[q]) <= x_hi(order[p]); ++q) {
        const Segment& sq = segs[order[q]];
        if (std::max(sq.a[1], sq.b[1]) < y_lo || std::min(sq.a[1], sq.b[1]) > y_hi) continue;
        Vec2d where{};
        if (segments_cross(sp, sq, where)) {
          fail("the outline of " + surface_text(model, k) + " crosses itself at " + fmt(where) +
               " (segments " + fmt(sp.a) + "-" + fmt(sp.b) + " and " + fmt(sq.a) + "-" + fmt(sq.b) +
               ")");
        }
      }
    }
  }
  // Boundary tagging: outer segments (one surface) in exactly one group, groups only there.
  const auto owners = segment_owners(model);
  std::map<SegmentKey, std::string> group_of;
  for (const auto& [name, segs] : model.curves) {
    for (const Segment& s : segs) {
      if (degenerate(s)) continue;
      const SegmentKey key = key_of(s);
      const auto it = owners.find(key);
      const std::string where = "segment " + fmt(s.a) + "-" + fmt(s.b);
      if (it == owners.end()) {
        fail("curve group " + in_quotes(name) + " holds the " + where +
             ", which bounds no surface of the zones");
      }
      if (it->second.size() != 1) {
        fail("curve group " + in_quotes(name) + " holds the " + where + ", which lies between " +
             surface_text(model, static_cast<std::size_t>(it->second[0])) + " and " +
             surface_text(model, static_cast<std::size_t>(it->second[1])) +
             ": an interface is not a boundary");
      }
      const auto [prev, inserted] = group_of.emplace(key, name);
      if (!inserted && prev->second != name) {
        fail("the " + where + " is in both curve groups " + in_quotes(prev->second) + " and " +
             in_quotes(name));
      }
    }
  }
  for (const auto& [key, surfaces] : owners) {
    if (surfaces.size() > 2) {
      fail("the segment " + fmt(Vec2d{key[0], key[1]}) + "-" + fmt(Vec2d{key[2], key[3]}) +
           " bounds more than two surfaces: surfaces overlap");
    }
    if (surfaces.size() == 1 && group_of.count(key) == 0) {
      fail("the segment " + fmt(Vec2d{key[0], key[1]}) + "-" + fmt(Vec2d{key[2], key[3]}) +
           " on the outline of " + surface_text(model, static_cast<std::size_t>(surfaces[0])) +
           " is in no curve group (base, left, right, surface): tag it, or, if it is meant "
           "as an interface, make the zones share the curve");
    }
  }
}

std::vector<MonitorReport> snap_monitors(const ParticleLattice& lattice,
                                         const std::vector<NamedPoint>& points) {
  std::vector<MonitorReport> out;
  for (const NamedPoint& p : points) {
    MonitorReport m;
    m.name = p.name;
    m.requested = p.position;
    double best = kInf;
    for (std::size_t k = 0; k < lattice.size(); ++k) {
      if (lattice.kind[k] != 0) continue;
      const double d = norm(sub(lattice.position[k], p.position));
      if (d < best) {
        best = d;
        m.particle = k;
      }
    }
    if (best == kInf) continue;
    m.position = lattice.position[m.particle];
    m.snap_distance = best;
    out.push_back(m);
  }
  return out;
}

SectionLattice fill_section(const SectionModel& model, const FillSpec& spec) {
  check_section_model(model);
  const double l0 = spec.l0;
  const auto bounds = model_bounds(model);
  const double width = bounds[2] - bounds[0], height = bounds[3] - bounds[1];
  if (!(l0 < width && l0 < height)) {
    throw InputError(spec.scene, 0, "lattice.l0",
                     "l0 = " + fmt(l0) + " m is not smaller than the section (" + fmt(width) +
                         " m wide, " + fmt(height) + " m high): expected l0 < " +
                         fmt(std::min(width, height)) + " m (and about H/20 or finer)");
  }
  const auto nz = static_cast<std::int32_t>(model.zone_names.size());
  if (spec.zone_material.size() != model.zone_names.size()) {
    throw std::invalid_argument("fill_section: one material per zone expected");
  }
  const AnchoredLattice lat(spec.type, l0, {bounds[0], bounds[1]});
  const double dy = lat.dy();

  // Soil: runs of sites per row and surface.
  const auto row_range = lat.rows(bounds[1], bounds[3]);
  const std::int64_t j_lo = row_range.first, j_hi = row_range.second;  // named, so lambdas capture them
  std::vector<std::vector<Run>> rows(static_cast<std::size_t>(j_hi - j_lo + 1));
  for (std::size_t k = 0; k < model.surfaces.size(); ++k) {
    const ModelSurface& surf = model.surfaces[k];
    lat.scan(surf.outline, [&](std::int64_t j, std::int64_t i0, std::int64_t i1) {
      rows[static_cast<std::size_t>(j - j_lo)].push_back(
          {i0, i1, surf.zone, static_cast<std::int32_t>(k)});
    });
  }
  std::vector<std::size_t> zone_count(static_cast<std::size_t>(nz), 0);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    auto& row = rows[r];
    std::sort(row.begin(), row.end(), [](const Run& a, const Run& b) { return a.i0 < b.i0; });
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (k > 0 && row[k].i0 <= row[k - 1].i1) {
        const auto j = static_cast<std::int64_t>(r) + j_lo;
        throw InputError(model.origin, 0, model.origin_key,
                         surface_text(model, static_cast<std::size_t>(row[k - 1].surface)) +
                             " and " +
                             surface_text(model, static_cast<std::size_t>(row[k].surface)) +
                             " overlap at " + fmt(lat.position(row[k].i0, j)) +
                             ": surfaces must share their interfaces, not cover each other");
      }
      zone_count[static_cast<std::size_t>(row[k].zone)] +=
          static_cast<std::size_t>(row[k].i1 - row[k].i0 + 1);
    }
  }
  const auto is_soil = [&](std::int64_t i, std::int64_t j) {
    if (j < j_lo || j > j_hi) return false;
    const auto& row = rows[static_cast<std::size_t>(j - j_lo)];
    auto it = std::upper_bound(row.begin(), row.end(), i,
                               [](std::int64_t v, const Run& run) { return v < run.i0; });
    return it != row.begin() && std::prev(it)->i1 >= i;
  };

  // Zone areas, and zone outlines without the segments two surfaces of the same zone share
  // (a segment between two zones is in the outline of each), for the thickness check.
  std::vector<double> zone_area(static_cast<std::size_t>(nz), 0.0);
  std::vector<std::vector<Segment>> zone_outline(static_cast<std::size_t>(nz));
  {
    std::map<std::pair<std::int32_t, SegmentKey>, int> in_zone;
    for (const ModelSurface& s : model.surfaces) {
      zone_area[static_cast<std::size_t>(s.zone)] += outline_area(s.outline);
      for (const Segment& seg : s.outline) {
        if (!degenerate(seg)) ++in_zone[{s.zone, key_of(seg)}];
      }
    }
    for (const ModelSurface& s : model.surfaces) {
      for (const Segment& seg : s.outline) {
        if (!degenerate(seg) && in_zone[{s.zone, key_of(seg)}] == 1) {
          zone_outline[static_cast<std::size_t>(s.zone)].push_back(seg);
        }
      }
    }
  }
  const double reach = l0 - 0.5 * dy;  // a site this far from the outline: >= 2 l0 across
  for (std::int32_t z = 0; z < nz; ++z) {
    const std::string& name = model.zone_names[static_cast<std::size_t>(z)];
    if (zone_count[static_cast<std::size_t>(z)] == 0) {
      throw InputError(spec.scene, 0, "lattice.l0",
                       "zone " + in_quotes(name) + " (" +
                           fmt(zone_area[static_cast<std::size_t>(z)]) +
                           " m2) holds no lattice site at l0 = " + fmt(l0) +
                           " m: refine l0 or enlarge the zone");
    }
    const SegmentGrid grid(zone_outline[static_cast<std::size_t>(z)], std::max(reach, 1e-3 * l0));
    bool thick = false;
    double deepest = 0.0;
    for (std::size_t r = 0; r < rows.size() && !thick; ++r) {
      const auto j = static_cast<std::int64_t>(r) + j_lo;
      for (const Run& run : rows[r]) {
        if (run.zone != z) continue;
        for (std::int64_t i = run.i0; i <= run.i1 && !thick; ++i) {
          const double d = grid.nearest_within(lat.position(i, j), reach);
          if (d == kInf) {
            thick = true;
          } else {
            deepest = std::max(deepest, d);
          }
        }
        if (thick) break;
      }
    }
    if (!thick) {
      throw InputError(spec.scene, 0, "lattice.l0",
                       "zone " + in_quotes(name) + " is thinner than 2 l0 = " + fmt(2.0 * l0) +
                           " m: no site of it lies " + fmt(reach) +
                           " m (l0 - row spacing/2) from its outline; it is about " +
                           fmt(2.0 * deepest + dy) +
                           " m across. Refine lattice.l0 or thicken the zone");
    }
  }

  // Walls along curve groups: strips over the segments, then convex corners.
  std::unordered_map<std::int64_t, Claim> claims;
  std::vector<std::pair<std::int64_t, std::int64_t>> claim_sites;
  const auto claim_polygon = [&](const std::vector<Segment>& polygon, const Claim& c) {
    lat.scan(polygon, [&](std::int64_t j, std::int64_t i0, std::int64_t i1) {
      for (std::int64_t i = i0; i <= i1; ++i) {
        if (is_soil(i, j)) continue;
        if (claims.emplace(site_key(i, j), c).second) claim_sites.emplace_back(i, j);
      }
    });
  };
  const auto owners = segment_owners(model);
  struct WallSegment {
    Segment s;
    Vec2d normal;  ///< outward
    Claim claim;
  };
  std::vector<WallSegment> wall_segments;
  const double t = spec.wall_thickness;
  for (const CurveWall& cw : spec.curve_walls) {
    const auto it = model.curves.find(cw.group);
    if (it == model.curves.end() || it->second.empty()) {
      throw InputError(
          model.origin, 0, model.origin_key,
          "no curve group " + in_quotes(cw.group) + " for the wall " +
              in_quotes(spec.wall_zone_names.at(static_cast<std::size_t>(cw.zone - nz))));
    }
    for (const Segment& s : it->second) {
      if (degenerate(s)) continue;
      const auto surface = static_cast<std::size_t>(owners.at(key_of(s)).front());
      const ModelSurface& surf = model.surfaces[surface];
      const Vec2d d = sub(s.b, s.a);
      const Vec2d left = unit(Vec2d{-d[1], d[0]});
      const Vec2d mid = scale(add(s.a, s.b), 0.5);
      const double eps = 1e-7 * std::min(norm(d), l0);
      const Vec2d n =
          inside_outline(surf.outline, add(mid, scale(left, eps))) ? scale(left, -1.0) : left;
      const Claim c{
          cw.wall, cw.zone,
          cw.material >= 0 ? cw.material : spec.zone_material[static_cast<std::size_t>(surf.zone)]};
      const Vec2d ta = add(s.a, scale(n, t)), tb = add(s.b, scale(n, t));
      claim_polygon({{s.a, s.b}, {s.b, tb}, {tb, ta}, {ta, s.a}}, c);
      wall_segments.push_back({s, n, c});
    }
  }
  {
    std::map<Vec2d, std::vector<std::size_t>> at_vertex;
    for (std::size_t k = 0; k < wall_segments.size(); ++k) {
      at_vertex[wall_segments[k].s.a].push_back(k);
      at_vertex[wall_segments[k].s.b].push_back(k);
    }
    for (const auto& [v, list] : at_vertex) {
      for (std::size_t p = 0; p < list.size(); ++p) {
        for (std::size_t q = p + 1; q < list.size(); ++q) {
          const WallSegment& w1 = wall_segments[list[p]];
          const WallSegment& w2 = wall_segments[list[q]];
          const Vec2d d1 = unit(sub(w1.s.a == v ? w1.s.b : w1.s.a, v));
          const Vec2d d2 = unit(sub(w2.s.a == v ? w2.s.b : w2.s.a, v));
          if (!(dot(w1.normal, d2) < -1e-9 && dot(w2.normal, d1) < -1e-9)) continue;  // not convex
          const double turn = std::acos(std::clamp(dot(w1.normal, w2.normal), -1.0, 1.0));
          const double sign = cross(w1.normal, w2.normal) >= 0.0 ? 1.0 : -1.0;
          const int steps =
              std::max(1, static_cast<int>(std::ceil(turn / (0.5 * std::numbers::pi) - 1e-9)));
          const double step = turn / steps;
          const double radius = t / std::cos(0.5 * step);
          std::vector<Vec2d> fan{v, add(v, scale(w1.normal, t))};
          for (int m = 0; m < steps; ++m) {
            fan.push_back(add(v, scale(rotate(w1.normal, sign * (m + 0.5) * step), radius)));
          }
          fan.push_back(add(v, scale(w2.normal, t)));
          std::vector<Segment> polygon;
          for (std::size_t m = 0; m < fan.size(); ++m)
            polygon.push_back({fan[m], fan[(m + 1) % fan.size()]});
          claim_polygon(polygon, w1.claim);
        }
      }
    }
  }
  for (const RectangleWall& rw : spec.rectangle_walls) {
    const std::size_t before = claim_sites.size();
    claim_polygon({{{rw.x_min, rw.y_min}, {rw.x_max, rw.y_min}},
                   {{rw.x_max, rw.y_min}, {rw.x_max, rw.y_max}},
                   {{rw.x_max, rw.y_max}, {rw.x_min, rw.y_max}},
                   {{rw.x_min, rw.y_max}, {rw.x_min, rw.y_min}}},
                  {rw.wall, rw.zone, rw.material});
    if (claim_sites.size() == before) {
      throw InputError(spec.scene, 0, "walls[" + std::to_string(rw.wall) + "]",
                       "the rectangle of wall " + in_quotes(rw.name) +
                           " holds no lattice site that is not already soil or wall (it is "
                           "smaller than l0 or covered by the section)");
    }
  }

  // A periodic section: a whole number of l0 wide, the same zones at both ends of a row.
  if (spec.periodic) {
    const double cells = width / l0;
    if (std::abs(cells - std::round(cells)) > 1e-6) {
      throw InputError(spec.scene, 0, "lattice.l0",
                       "a periodic section must be a whole number of l0 wide: it is " + fmt(width) +
                           " m = " + fmt(cells) + " l0 at l0 = " + fmt(l0) + " m");
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const auto& row = rows[r];
      if (row.empty()) continue;
      const auto j = static_cast<std::int64_t>(r) + j_lo;
      const bool at_left = lat.position(row.front().i0, j)[0] < bounds[0] + l0 - lat.tol();
      const bool at_right = lat.position(row.back().i1, j)[0] >= bounds[2] - l0 - lat.tol();
      if (at_left != at_right || (at_left && row.front().zone != row.back().zone)) {
        const auto zone_text = [&](bool touches, const Run& run) {
          return touches ? "zone " + in_quotes(model.zone_names[static_cast<std::size_t>(run.zone)])
                         : std::string("no zone");
        };
        throw InputError(
            model.origin, 0, model.origin_key,
            "the sides of a periodic section must match: the row at y = " + fmt(lat.row_y(j)) +
                " m has " + zone_text(at_left, row.front()) + " at the left side and " +
                zone_text(at_right, row.back()) + " at the right side");
      }
    }
  }

  // Particles in Morton order of their lattice indices.
  std::size_t soil = 0;
  for (const std::size_t c : zone_count) soil += c;
  const std::size_t n = soil + claim_sites.size();
  std::vector<std::int64_t> vi, vj;
  std::vector<Claim> info;
  std::vector<std::int32_t> kind;
  vi.reserve(n);
  vj.reserve(n);
  info.reserve(n);
  kind.reserve(n);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const auto j = static_cast<std::int64_t>(r) + j_lo;
    for (const Run& run : rows[r]) {
      for (std::int64_t i = run.i0; i <= run.i1; ++i) {
        vi.push_back(i);
        vj.push_back(j);
        info.push_back({-1, run.zone, spec.zone_material[static_cast<std::size_t>(run.zone)]});
        kind.push_back(0);
      }
    }
  }
  for (const auto& [i, j] : claim_sites) {
    vi.push_back(i);
    vj.push_back(j);
    info.push_back(claims.at(site_key(i, j)));
    kind.push_back(1);
  }
  const std::vector<std::size_t> order = morton_order(vi, vj);

  SectionLattice out;
  ParticleLattice& pl = out.lattice;
  pl.type = spec.type;
  pl.l0 = l0;
  pl.site_area = site_area(spec.type, l0);
  pl.zone_names = model.zone_names;
  for (const std::string& w : spec.wall_zone_names) pl.zone_names.push_back(w);
  pl.position.resize(n);
  pl.kind.resize(n);
  pl.material.resize(n);
  pl.zone.resize(n);
  pl.wall.resize(n);
  std::array<double, 4> pb{kInf, kInf, -kInf, -kInf};
  for (std::size_t id = 0; id < n; ++id) {
    const std::size_t k = order[id];
    const Vec2d p = lat.position(vi[k], vj[k]);
    pl.position[id] = p;
    pl.kind[id] = kind[k];
    pl.material[id] = info[k].material;
    pl.zone[id] = info[k].zone;
    pl.wall[id] = info[k].wall;
    pb = {std::min(pb[0], p[0]), std::min(pb[1], p[1]), std::max(pb[2], p[0]),
          std::max(pb[3], p[1])};
  }

  LatticeReport& rep = out.report;
  rep.anchor = {bounds[0], bounds[1]};
  rep.particle_bounds = pb;
  for (std::int32_t z = 0; z < nz; ++z) {
    ZoneReport zr;
    zr.name = model.zone_names[static_cast<std::size_t>(z)];
    zr.material = spec.zone_material[static_cast<std::size_t>(z)];
    zr.particles = zone_count[static_cast<std::size_t>(z)];
    zr.area = zone_area[static_cast<std::size_t>(z)];
    zr.area_error = (static_cast<double>(zr.particles) * pl.site_area - zr.area) / zr.area;
    rep.zones.push_back(zr);
  }
  for (std::size_t w = 0; w < spec.wall_zone_names.size(); ++w) {
    WallReport wr;
    wr.name = spec.wall_zone_names[w];
    wr.wall = -1;
    rep.walls.push_back(wr);
  }
  for (std::size_t id = 0; id < n; ++id) {
    if (pl.kind[id] == 0) continue;
    WallReport& wr = rep.walls[static_cast<std::size_t>(pl.zone[id] - nz)];
    wr.wall = pl.wall[id];
    ++wr.particles;
  }
  rep.monitors = snap_monitors(pl, spec.monitors);
  return out;
}

}  // namespace embank::geometry
