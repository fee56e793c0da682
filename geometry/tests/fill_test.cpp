// Filling sections with particles (fill.h), the parametric outline (section.h) and the
// Morton order (morton.h), without gmsh.

#include "embank/geometry/fill.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "embank/core/error.h"
#include "embank/geometry/lattice.h"
#include "embank/geometry/morton.h"
#include "embank/geometry/section.h"

namespace embank::geometry {
namespace {

std::vector<Segment> polygon(std::initializer_list<Vec2d> points) {
  std::vector<Vec2d> p(points);
  std::vector<Segment> s;
  for (std::size_t k = 0; k < p.size(); ++k) s.push_back({p[k], p[(k + 1) % p.size()]});
  return s;
}

/// The levee of scenes/levee: crest 6, H 5, slopes 1:2, margins 10, foundation 5.
SectionSpec levee_spec() {
  SectionSpec s;
  s.crest_width = 6.0;
  s.height = 5.0;
  s.slope_left = 2.0;
  s.slope_right = 2.0;
  s.margin_left = 10.0;
  s.margin_right = 10.0;
  s.material = "fill";
  s.foundation.push_back({"foundation", "foundation", 5.0});
  return s;
}

FillSpec fill_spec(const SectionModel& m, double l0, LatticeType type = LatticeType::kHexagonal) {
  FillSpec f;
  f.type = type;
  f.l0 = l0;
  f.wall_thickness = 2.9 * l0;
  f.scene = "test.toml";
  for (std::size_t z = 0; z < m.zone_names.size(); ++z)
    f.zone_material.push_back(static_cast<std::int32_t>(z));
  return f;
}

/// A base wall (zone after the model's) on the spec.
void add_base(FillSpec& f, const SectionModel& m, std::int32_t material = -1) {
  const auto nz = static_cast<std::int32_t>(m.zone_names.size());
  f.wall_zone_names.push_back("base");
  f.curve_walls.push_back({"base", 0, nz, material});
}

::testing::AssertionResult throws_input(const std::function<void()>& f, const std::string& key,
                                        std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const InputError& e) {
    if (e.key() != key)
      return ::testing::AssertionFailure() << "key " << e.key() << ": " << e.what();
    for (const auto& s : fragments) {
      if (std::string(e.what()).find(s) == std::string::npos) {
        return ::testing::AssertionFailure() << "lacks '" << s << "': " << e.what();
      }
    }
    return ::testing::AssertionSuccess() << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

/// A one-zone model of a closed polygon with all of its edges in `group`... except the
/// bottom edges (y == y_min) in "base".
SectionModel one_zone(const std::vector<Segment>& outline, const std::string& zone = "soil") {
  SectionModel m;
  m.origin = "model.geo";
  m.origin_key = "geometry.file";
  m.zone_names = {zone};
  m.surfaces.push_back({1, 0, outline});
  double y_min = 1e300;
  for (const Segment& s : outline) y_min = std::min({y_min, s.a[1], s.b[1]});
  for (const Segment& s : outline) {
    m.curves[s.a[1] == y_min && s.b[1] == y_min ? "base" : "surface"].push_back(s);
  }
  return m;
}

// ---- Morton order ------------------------------------------------------------------------

TEST(Morton, InterleavesBitsInZOrder) {
  EXPECT_EQ(spread_bits(0b1011u), 0b1000101ull);
  EXPECT_EQ(morton_code(0, 0), 0u);
  EXPECT_EQ(morton_code(1, 0), 1u);
  EXPECT_EQ(morton_code(0, 1), 2u);
  EXPECT_EQ(morton_code(1, 1), 3u);
  EXPECT_EQ(morton_code(2, 0), 4u);
  EXPECT_EQ(morton_code(0xffffffffu, 0xffffffffu), ~0ull);
  // Every 2^k x 2^k aligned block is a contiguous code range.
  std::set<std::uint64_t> block;
  for (std::uint32_t v = 4; v < 8; ++v) {
    for (std::uint32_t u = 8; u < 12; ++u) block.insert(morton_code(u, v));
  }
  EXPECT_EQ(*block.rbegin() - *block.begin(), 15u);
}

TEST(Morton, OrderSortsByTheCodeOfTheShiftedIndices) {
  const std::vector<std::int64_t> i{-3, -2, -3, -2, 5};
  const std::vector<std::int64_t> j{-7, -7, -6, -6, -7};
  const auto order = morton_order(i, j);
  // Shifted: (0,0) (1,0) (0,1) (1,1) (8,0): codes 0 1 2 3 64.
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_THROW(morton_order({0, std::int64_t{1} << 33}, {0, 0}), std::invalid_argument);
}

// ---- Outline of a parametric section -------------------------------------------------------

TEST(SectionOutline, LeveeVerticesGroupsAndPoints) {
  const SectionOutline o = section_outline(levee_spec());
  EXPECT_DOUBLE_EQ(o.x_left, -23.0);
  EXPECT_DOUBLE_EQ(o.x_right, 23.0);
  EXPECT_DOUBLE_EQ(o.y_bottom, -5.0);
  ASSERT_EQ(o.faces.size(), 2u);
  EXPECT_EQ(o.faces[0].zone, "embankment");
  EXPECT_EQ(o.faces[1].zone, "foundation");
  std::map<std::string, Vec2d> points;
  for (const NamedPoint& p : o.points) points[p.name] = p.position;
  EXPECT_EQ(points.at("crest_center"), (Vec2d{0.0, 5.0}));
  EXPECT_EQ(points.at("crest_left"), (Vec2d{-3.0, 5.0}));
  EXPECT_EQ(points.at("crest_right"), (Vec2d{3.0, 5.0}));
  EXPECT_EQ(points.at("toe_left"), (Vec2d{-13.0, 0.0}));
  EXPECT_EQ(points.at("toe_right"), (Vec2d{13.0, 0.0}));
  std::map<std::string, int> groups;
  for (const OutlineEdge& e : o.edges) ++groups[e.group];
  EXPECT_EQ(groups["base"], 1);
  EXPECT_EQ(groups["left"], 1);
  EXPECT_EQ(groups["right"], 1);
  EXPECT_EQ(groups["surface"], 6);  // two slopes, two crest halves, two margins
  EXPECT_EQ(groups[""], 1);         // the interface toe_left - toe_right
  const SectionModel m = section_model(o, "levee.toml", "geometry.section");
  EXPECT_NO_THROW(check_section_model(m));
  EXPECT_NEAR(outline_area(m.surfaces[0].outline), 80.0, 1e-12);
  EXPECT_NEAR(outline_area(m.surfaces[1].outline), 230.0, 1e-12);
}

TEST(SectionOutline, BermsMoveTheToeOut) {
  SectionSpec s = levee_spec();
  s.slope_right = 1.5;
  s.berms = {{BermSide::kBoth, 2.0, 3.0}, {BermSide::kRight, 4.0, 1.0}};
  const SectionOutline o = section_outline(s);
  std::map<std::string, Vec2d> points;
  for (const NamedPoint& p : o.points) points[p.name] = p.position;
  // Right: 3 + 1.5 (5 - 4) + 1 + 1.5 (4 - 2) + 3 + 1.5 * 2 = 14.5; left: 3 + 2 * 5 + 3 = 16.
  EXPECT_DOUBLE_EQ(points.at("toe_right")[0], 14.5);
  EXPECT_DOUBLE_EQ(points.at("toe_left")[0], -16.0);
  // Area: the trapezoid of the crest and slopes plus the berms' rectangles under the benches.
  const SectionModel m = section_model(o, "s", "geometry.section");
  const double plain = 5.0 * 6.0 + 0.5 * 5.0 * 5.0 * (2.0 + 1.5);
  const double berms = 3.0 * 2.0 + 3.0 * 2.0 + 1.0 * 4.0;
  EXPECT_NEAR(outline_area(m.surfaces[0].outline), plain + berms, 1e-12);
  EXPECT_NO_THROW(check_section_model(m));
}

TEST(SectionOutline, VerticalFaceAtTheEndIsTheSideAndNoFoundationPutsTheBaseAtTheToes) {
  SectionSpec s;  // Griffiths and Lane example 1
  s.crest_width = 12.0;
  s.height = 10.0;
  s.slope_left = 0.0;
  s.slope_right = 2.0;
  s.zone = "slope";
  s.material = "soil";
  const SectionOutline o = section_outline(s);
  EXPECT_DOUBLE_EQ(o.x_left, -6.0);
  EXPECT_DOUBLE_EQ(o.x_right, 26.0);
  EXPECT_DOUBLE_EQ(o.y_bottom, 0.0);
  const SectionModel m = section_model(o, "s", "geometry.section");
  ASSERT_EQ(m.curves.at("base").size(), 1u);
  EXPECT_EQ(m.curves.at("base")[0].a, (Vec2d{-6.0, 0.0}));
  EXPECT_EQ(m.curves.at("base")[0].b, (Vec2d{26.0, 0.0}));
  ASSERT_EQ(m.curves.at("left").size(), 1u);  // the face behind the crest
  EXPECT_EQ(m.curves.count("right"), 0u);     // the slope reaches the base
  EXPECT_NEAR(outline_area(m.surfaces[0].outline), 220.0, 1e-12);
}

// ---- Model checks --------------------------------------------------------------------------

TEST(SectionModelCheck, OpenOutline) {
  SectionModel m = one_zone(polygon({{0, 0}, {4, 0}, {4, 3}, {0, 3}}));
  m.surfaces[0].outline.pop_back();  // the left side missing
  m.curves["surface"].pop_back();
  EXPECT_TRUE(throws_input([&] { check_section_model(m); }, "geometry.file",
                           {"model.geo", "zone \"soil\" (surface 1) is open at (0, 0)"}));
}

TEST(SectionModelCheck, SelfIntersectingOutline) {
  const SectionModel m = one_zone(polygon({{0, 0}, {4, 0}, {0, 3}, {4, 3}}));  // a bow tie
  EXPECT_TRUE(throws_input([&] { check_section_model(m); }, "geometry.file",
                           {"crosses itself at (2, 1.5)"}));
}

TEST(SectionModelCheck, BoundaryTagging) {
  // An outer segment without a group.
  SectionModel m = one_zone(polygon({{0, 0}, {4, 0}, {4, 3}, {0, 3}}));
  m.curves["surface"].pop_back();
  EXPECT_TRUE(throws_input([&] { check_section_model(m); }, "geometry.file",
                           {"segment (0, 0)-(0, 3)", "is in no curve group"}));
  // A segment in two groups.
  m = one_zone(polygon({{0, 0}, {4, 0}, {4, 3}, {0, 3}}));
  m.curves["left"].push_back(m.curves["surface"].back());
  EXPECT_TRUE(
      throws_input([&] { check_section_model(m); }, "geometry.file", {"in both curve groups"}));
  // An interface tagged as a boundary.
  const SectionModel levee = section_model(section_outline(levee_spec()), "l", "geometry.section");
  SectionModel tagged = levee;
  tagged.curves["surface"].push_back({{-13.0, 0.0}, {13.0, 0.0}});
  EXPECT_TRUE(throws_input([&] { check_section_model(tagged); }, "geometry.section",
                           {"lies between zone \"embankment\"", "an interface is not a boundary"}));
  // A group segment on no outline.
  tagged = levee;
  tagged.curves["base"].push_back({{-30.0, -5.0}, {-23.0, -5.0}});
  EXPECT_TRUE(throws_input([&] { check_section_model(tagged); }, "geometry.section",
                           {"bounds no surface"}));
}

// ---- Filling -------------------------------------------------------------------------------

TEST(Fill, SitesAreExactlyThoseInsideByTheHalfOpenRule) {
  // A slanted quadrilateral: every lattice site near it is soil iff its centre is inside.
  const SectionModel m = one_zone(polygon({{0.1, 0.05}, {7.3, 0.05}, {5.2, 3.7}, {1.4, 2.9}}));
  for (const LatticeType type : {LatticeType::kHexagonal, LatticeType::kSquare}) {
    const double l0 = 0.17;
    const SectionLattice s = fill_section(m, fill_spec(m, l0, type));
    std::set<std::pair<long long, long long>> got;
    for (const Vec2d& p : s.lattice.position)
      got.insert({std::llround(p[0] * 1e6), std::llround(p[1] * 1e6)});
    EXPECT_EQ(got.size(), s.lattice.size());  // no doubles
    std::size_t inside = 0;
    for (std::int64_t j = -2; j < 40; ++j) {
      for (std::int64_t i = -2; i < 60; ++i) {
        const LatticeSite st = site(type, l0, i, j);
        const Vec2d p{0.1 + st.x, 0.05 + st.y};  // anchored at the lower-left corner
        if (inside_outline(m.surfaces[0].outline, p)) {
          ++inside;
          EXPECT_TRUE(got.count({std::llround(p[0] * 1e6), std::llround(p[1] * 1e6)}))
              << p[0] << " " << p[1];
        }
      }
    }
    EXPECT_EQ(inside, s.lattice.size());
  }
}

TEST(Fill, AreaWithinOnePercentAtHOver20) {
  // Embankments of several shapes: each zone's particle count x site area within 1 % of
  // its area at l0 = H/20, both lattices. The foundation is 5 m thick (23.09 hexagonal
  // rows at l0 = 0.25) and the anchor puts the base on a row boundary.
  for (const auto& [crest, slope_l, slope_r] :
       {std::tuple{6.0, 2.0, 2.0}, std::tuple{4.0, 1.5, 3.0}, std::tuple{10.0, 2.5, 1.8},
        std::tuple{3.0, 3.0, 3.0}}) {
    SectionSpec s = levee_spec();
    s.crest_width = crest;
    s.slope_left = slope_l;
    s.slope_right = slope_r;
    const SectionModel m = section_model(section_outline(s), "s", "geometry.section");
    for (const LatticeType type : {LatticeType::kHexagonal, LatticeType::kSquare}) {
      const SectionLattice f = fill_section(m, fill_spec(m, s.height / 20.0, type));
      for (const ZoneReport& z : f.report.zones) {
        EXPECT_LT(std::abs(z.area_error), 0.01)
            << z.name << " crest " << crest << " slopes " << slope_l << " " << slope_r;
        EXPECT_NEAR(static_cast<double>(z.particles) * f.lattice.site_area,
                    (1.0 + z.area_error) * z.area, 1e-9 * z.area);
      }
    }
  }
}

TEST(Fill, AreaErrorConvergesAndIsBoundedByTheRowRounding) {
  // A layer between two horizontal edges holds a whole number of rows: its error is that
  // of rounding its thickness to rows (here 4 m = 18.48 rows at l0 = 0.25: -2.6 %), and
  // it shrinks as l0 does.
  const SectionModel m = one_zone(polygon({{0, 0}, {20, 0}, {20, 4}, {0, 4}}));
  double previous = 1.0;
  for (const double l0 : {0.25, 0.125, 0.0625}) {
    const SectionLattice f = fill_section(m, fill_spec(m, l0));
    const double dy = row_spacing(LatticeType::kHexagonal, l0);
    const double rows = std::ceil(4.0 / dy - 0.5);
    EXPECT_NEAR(f.report.zones[0].area_error, rows * dy / 4.0 - 1.0, 1e-12);
    EXPECT_LE(std::abs(f.report.zones[0].area_error), 0.5 * dy / 4.0 + 1e-12);
    EXPECT_LE(std::abs(f.report.zones[0].area_error), previous);
    previous = std::abs(f.report.zones[0].area_error);
  }
}

TEST(Fill, TwoLayerZoneAssignmentNoGapsNoDoubles) {
  // Two layers sharing the edge y = 1.3; a row exactly on it belongs to the upper one.
  SectionModel m;
  m.origin = "two.geo";
  m.origin_key = "geometry.file";
  m.zone_names = {"upper", "lower"};
  m.surfaces.push_back(
      {1, 0, {{{0, 1.3}, {6, 1.3}}, {{6, 1.3}, {6, 3}}, {{6, 3}, {0, 3}}, {{0, 3}, {0, 1.3}}}});
  m.surfaces.push_back(
      {2, 1, {{{0, 0}, {6, 0}}, {{6, 0}, {6, 1.3}}, {{6, 1.3}, {0, 1.3}}, {{0, 1.3}, {0, 0}}}});
  m.curves["base"] = {{{0, 0}, {6, 0}}};
  m.curves["left"] = {{{0, 0}, {0, 1.3}}, {{0, 1.3}, {0, 3}}};
  m.curves["right"] = {{{6, 0}, {6, 1.3}}, {{6, 1.3}, {6, 3}}};
  m.curves["surface"] = {{{6, 3}, {0, 3}}};
  for (const double l0 : {0.1, 0.13, 1.3 / 5.5 / row_spacing(LatticeType::kHexagonal, 1.0)}) {
    // The last l0 puts row 5 on the interface (y = 5.5 dy = 1.3 in exact arithmetic; the
    // tolerance of the half-open rule absorbs the round-off).
    const SectionLattice f = fill_section(m, fill_spec(m, l0));
    const SectionModel whole = one_zone(polygon({{0, 0}, {6, 0}, {6, 3}, {0, 3}}));
    const SectionLattice all = fill_section(whole, fill_spec(whole, l0));
    EXPECT_EQ(f.lattice.size(), all.lattice.size()) << "gaps or doubles at l0 = " << l0;
    EXPECT_EQ(f.lattice.position, all.lattice.position);  // same sites, same ids
    for (std::size_t k = 0; k < f.lattice.size(); ++k) {
      const double y = f.lattice.position[k][1];
      EXPECT_EQ(f.lattice.zone[k], y >= 1.3 - 1e-9 * l0 ? 0 : 1) << y;
      EXPECT_EQ(f.lattice.material[k], f.lattice.zone[k]);
    }
  }
}

TEST(Fill, BaseWallIsAtLeastReThickAndCompletesTheNeighbourhoods) {
  const SectionModel m = section_model(section_outline(levee_spec()), "l", "geometry.section");
  const double l0 = 0.5, re = 2.9 * l0;
  FillSpec spec = fill_spec(m, l0);
  add_base(spec, m);
  const SectionLattice f = fill_section(m, spec);
  const ParticleLattice& lat = f.lattice;
  std::set<std::pair<long long, long long>> present;
  for (const Vec2d& p : lat.position)
    present.insert({std::llround(p[0] * 1e6), std::llround(p[1] * 1e6)});
  const auto has = [&](Vec2d p) {
    return present.count({std::llround(p[0] * 1e6), std::llround(p[1] * 1e6)}) > 0;
  };
  std::size_t walls = 0;
  for (std::size_t k = 0; k < lat.size(); ++k) {
    if (lat.kind[k] == 0) continue;
    ++walls;
    const Vec2d p = lat.position[k];
    EXPECT_LT(p[1], -5.0);
    EXPECT_GE(p[1], -5.0 - re);
    EXPECT_GE(p[0], -23.0);
    EXPECT_LT(p[0], 23.0);
    EXPECT_EQ(lat.zone[k], 2);
    EXPECT_EQ(lat.wall[k], 0);
    EXPECT_EQ(lat.material[k], 1);  // the foundation's, across the base
  }
  EXPECT_EQ(walls, f.report.walls.at(0).particles);
  // Every lattice site within re of a soil particle and below the base (inside the
  // section's width) is a wall particle.
  const double dy = row_spacing(LatticeType::kHexagonal, l0);
  for (std::size_t k = 0; k < lat.size(); ++k) {
    if (lat.kind[k] != 0 || lat.position[k][1] > -5.0 + re) continue;
    for (int dj = -4; dj <= 0; ++dj) {
      for (int di = -4; di <= 4; ++di) {
        const Vec2d q{lat.position[k][0] + di * l0 + ((dj % 2 != 0) ? 0.5 * l0 : 0.0),
                      lat.position[k][1] + dj * dy};
        if (q[1] >= -5.0 || q[0] < -23.0 || q[0] >= 23.0) continue;
        if (std::hypot(q[0] - lat.position[k][0], q[1] - lat.position[k][1]) >= re) continue;
        EXPECT_TRUE(has(q)) << "missing wall site " << q[0] << " " << q[1];
      }
    }
  }
}

TEST(Fill, SideWallsAndTheirCorners) {
  // A box-like layer with walls on base, left and right: the corners below are filled.
  const SectionModel m = one_zone(polygon({{0, 0}, {6, 0}, {6, 3}, {0, 3}}));
  SectionModel tagged = m;
  tagged.curves.clear();
  tagged.curves["base"] = {m.surfaces[0].outline[0]};
  tagged.curves["right"] = {m.surfaces[0].outline[1]};
  tagged.curves["surface"] = {m.surfaces[0].outline[2]};
  tagged.curves["left"] = {m.surfaces[0].outline[3]};
  const double l0 = 0.2, t = 2.9 * l0;
  FillSpec spec = fill_spec(tagged, l0, LatticeType::kSquare);
  spec.wall_zone_names = {"base", "left", "right"};
  spec.curve_walls = {{"base", 0, 1, -1}, {"left", 1, 2, -1}, {"right", 2, 3, -1}};
  const SectionLattice f = fill_section(tagged, spec);
  std::map<std::int32_t, std::size_t> per_wall;
  bool corner_left = false, corner_right = false;
  for (std::size_t k = 0; k < f.lattice.size(); ++k) {
    if (f.lattice.kind[k] == 0) continue;
    const Vec2d p = f.lattice.position[k];
    ++per_wall[f.lattice.wall[k]];
    EXPECT_GE(p[0], -t);
    EXPECT_LT(p[0], 6.0 + t);
    EXPECT_GE(p[1], -t);
    EXPECT_LT(p[1], 3.0);  // no wall above the sides' top
    if (p[0] < 0.0 && p[1] < 0.0) {
      corner_left = true;
      EXPECT_EQ(f.lattice.wall[k], 0);  // the base claims its corners
    }
    if (p[0] > 6.0 && p[1] < 0.0) corner_right = true;
  }
  EXPECT_TRUE(corner_left);
  EXPECT_TRUE(corner_right);
  // Square lattice, t = 0.58: 3 rows of 30 under the base, corners 3 x 3 each, 3 columns
  // of 15 on each side.
  EXPECT_EQ(per_wall[0], 3u * 30u + 2u * 9u);
  EXPECT_EQ(per_wall[1], 3u * 15u);
  EXPECT_EQ(per_wall[2], 3u * 15u);
}

TEST(Fill, MonitorsSnapToTheNearestSoilParticle) {
  const SectionModel m = section_model(section_outline(levee_spec()), "l", "geometry.section");
  FillSpec spec = fill_spec(m, 0.25);
  add_base(spec, m);
  spec.monitors = m.points;
  spec.monitors.push_back({"below", {0.0, -20.0}});  // far under the base wall
  const SectionLattice f = fill_section(m, spec);
  ASSERT_EQ(f.report.monitors.size(), 6u);
  for (const MonitorReport& r : f.report.monitors) {
    EXPECT_EQ(f.lattice.kind[r.particle], 0) << r.name;
    double best = 1e300;
    for (std::size_t k = 0; k < f.lattice.size(); ++k) {
      if (f.lattice.kind[k] != 0) continue;
      best = std::min(best, std::hypot(f.lattice.position[k][0] - r.requested[0],
                                       f.lattice.position[k][1] - r.requested[1]));
    }
    EXPECT_DOUBLE_EQ(r.snap_distance, best) << r.name;
    EXPECT_EQ(r.position, f.lattice.position[r.particle]);
  }
  // The crest centre is a half row-spacing band above the top row, straight above a site.
  EXPECT_NEAR(f.report.monitors[0].snap_distance, 5.0 - f.report.monitors[0].position[1], 1e-12);
  EXPECT_LT(f.report.monitors[0].snap_distance, row_spacing(LatticeType::kHexagonal, 0.25));
  EXPECT_GT(f.report.monitors[5].snap_distance, 14.0);  // snapped to soil, not to the wall
}

TEST(Fill, IdsFollowTheMortonOrderAndAreStable) {
  const SectionModel m = section_model(section_outline(levee_spec()), "l", "geometry.section");
  FillSpec spec = fill_spec(m, 0.25);
  add_base(spec, m);
  const SectionLattice a = fill_section(m, spec);
  const SectionLattice b = fill_section(m, spec);
  EXPECT_EQ(a.lattice.position, b.lattice.position);
  EXPECT_EQ(a.lattice.zone, b.lattice.zone);
  // Recover the lattice indices from the positions and check the codes increase.
  const double l0 = 0.25, dy = row_spacing(LatticeType::kHexagonal, l0);
  std::vector<std::int64_t> vi, vj;
  for (const Vec2d& p : a.lattice.position) {
    const auto j = std::llround((p[1] - a.report.anchor[1]) / dy - 0.5);
    const double shift = (j % 2 != 0) ? 0.5 : 0.0;
    vi.push_back(std::llround((p[0] - a.report.anchor[0]) / l0 - 0.5 - shift));
    vj.push_back(j);
  }
  const auto i_min = *std::min_element(vi.begin(), vi.end());
  const auto j_min = *std::min_element(vj.begin(), vj.end());
  for (std::size_t k = 1; k < vi.size(); ++k) {
    EXPECT_LT(morton_code(static_cast<std::uint32_t>(vi[k - 1] - i_min),
                          static_cast<std::uint32_t>(vj[k - 1] - j_min)),
              morton_code(static_cast<std::uint32_t>(vi[k] - i_min),
                          static_cast<std::uint32_t>(vj[k] - j_min)));
  }
  // Locality: most particles find the site above them within 64 ids (in row order none
  // would: a row is 184 sites).
  std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> id_of;
  for (std::size_t k = 0; k < vi.size(); ++k) id_of[{vi[k], vj[k]}] = k;
  std::size_t pairs = 0, near = 0;
  for (std::size_t k = 0; k < vi.size(); ++k) {
    const auto up = id_of.find({vi[k], vj[k] + 1});
    if (up == id_of.end()) continue;
    ++pairs;
    if (std::abs(static_cast<double>(up->second) - static_cast<double>(k)) < 64.0) ++near;
  }
  EXPECT_GT(static_cast<double>(near), 0.7 * static_cast<double>(pairs));
}

TEST(Fill, Errors) {
  const SectionModel m =
      section_model(section_outline(levee_spec()), "levee.toml", "geometry.section");
  // l0 larger than the section.
  EXPECT_TRUE(throws_input([&] { fill_section(m, fill_spec(m, 12.0)); }, "lattice.l0",
                           {"l0 = 12 m is not smaller than the section (46 m wide, 10 m high)"}));
  // A zone thinner than 2 l0: a 0.4 m layer at l0 = 0.25.
  SectionSpec thin = levee_spec();
  thin.foundation.insert(thin.foundation.begin(), LayerSpec{"crust", "fill", 0.4});
  const SectionModel mt = section_model(section_outline(thin), "t", "geometry.section");
  EXPECT_TRUE(throws_input([&] { fill_section(mt, fill_spec(mt, 0.25)); }, "lattice.l0",
                           {"zone \"crust\" is thinner than 2 l0 = 0.5 m", "m across"}));
  // ... and no error once the layer is 2 l0 thick.
  thin.foundation[0].thickness = 0.5;
  const SectionModel mt2 = section_model(section_outline(thin), "t", "geometry.section");
  EXPECT_NO_THROW(fill_section(mt2, fill_spec(mt2, 0.25)));
  // A zone without a site.
  thin.foundation[0].thickness = 0.05;
  const SectionModel mt3 = section_model(section_outline(thin), "t", "geometry.section");
  EXPECT_TRUE(throws_input([&] { fill_section(mt3, fill_spec(mt3, 0.25)); }, "lattice.l0",
                           {"zone \"crust\"", "holds no lattice site"}));
  // Overlapping surfaces.
  SectionModel overlap = one_zone(polygon({{0, 0}, {4, 0}, {4, 3}, {0, 3}}));
  overlap.zone_names.push_back("other");
  overlap.surfaces.push_back({2, 1, polygon({{1, 1}, {2, 1}, {2, 2}, {1, 2}})});
  overlap.curves["surface"].insert(overlap.curves["surface"].end(),
                                   overlap.surfaces[1].outline.begin(),
                                   overlap.surfaces[1].outline.end());
  EXPECT_TRUE(throws_input([&] { fill_section(overlap, fill_spec(overlap, 0.2)); }, "geometry.file",
                           {"overlap at", "surfaces must share their interfaces"}));
}

TEST(Fill, PeriodicSection) {
  SectionSpec s = levee_spec();
  s.margin_left = 10.0;
  s.margin_right = 10.0;  // 46 m wide: 184 l0 at 0.25
  SectionModel m = section_model(section_outline(s), "l", "geometry.section");
  FillSpec spec = fill_spec(m, 0.25);
  spec.periodic = true;
  add_base(spec, m);
  const SectionLattice f = fill_section(m, spec);
  std::map<long long, std::size_t> per_row;
  for (std::size_t k = 0; k < f.lattice.size(); ++k) {
    const double y = f.lattice.position[k][1];
    if (y < 0.0) ++per_row[std::llround(y * 1e6)];  // foundation and base rows
  }
  for (const auto& [y, n] : per_row) EXPECT_EQ(n, 184u) << y * 1e-6;
  // Not a whole number of l0 wide.
  EXPECT_TRUE(throws_input(
      [&] {
        fill_section(m, [&] {
          FillSpec p = spec;
          p.l0 = 0.3;
          p.wall_thickness = 0.87;
          return p;
        }());
      },
      "lattice.l0", {"a periodic section must be a whole number of l0 wide"}));
  // Different zones at the two sides: the embankment's vertical right face is the right
  // side, the left side has only the foundation.
  s.slope_right = 0.0;
  s.margin_right = 0.0;
  s.margin_left = 7.0;  // 33 m: 132 l0
  m = section_model(section_outline(s), "l", "geometry.section");
  spec = fill_spec(m, 0.25);
  spec.periodic = true;
  EXPECT_TRUE(
      throws_input([&] { fill_section(m, spec); }, "geometry.section",
                   {"the sides of a periodic section must match", "no zone at the left side"}));
}

}  // namespace
}  // namespace embank::geometry
