// The [geometry] keys of the scene: parsing, defaults, cross checks, round trips and
// validate_scene on scenes built in code. What needs the section itself (its outline, zones
// and lattice) is tested in geometry/tests.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "embank/core/error.h"
#include "embank/core/scene.h"

namespace embank {
namespace {

namespace fs = std::filesystem;

fs::path data_dir() { return fs::path(EMBANK_SOURCE_DIR) / "core" / "tests" / "data"; }

// The head every scene below shares: 9 lines, so that a test's own lines start at 10.
constexpr std::string_view kHead = R"(format_version = 1
lattice = { l0 = 0.25 }
domain = { x_min = -40, x_max = 40, y_min = -10, y_max = 10 }
time = { duration = 0.1 }
[[materials]]
name = "fill"
E = 2e7
nu = 0.3
density = 1800
)";

// A levee with every [geometry] key written out, one per line (lines 10 on).
constexpr std::string_view kLevee = R"([[materials]]
name = "foundation"
E = 5e7
nu = 0.3
density = 1900
[geometry]
source = "section"
base = { material = "foundation", motion = { type = "ricker", amplitude = 1.0, frequency = 2.0 } }
left = { type = "fixed", material = "foundation" }
right = { type = "base" }
[geometry.section]
crest_width = 6.0
height = 5.0
slope_left = 2.0
slope_right = 2.5
margin_left = 10.0
margin_right = 12.0
zone = "levee"
material = "fill"
[[geometry.section.berms]]
side = "left"
height = 2.0
width = 3.0
[[geometry.section.berms]]
height = 1.0
width = 1.5
[[geometry.section.foundation]]
name = "upper"
material = "foundation"
thickness = 2.0
[[geometry.section.foundation]]
name = "lower"
material = "fill"
thickness = 3.0
)";

std::string levee() { return std::string(kHead) + std::string(kLevee); }

/// `text` with the line equal to `old_line` replaced by `new_line`; `line` is its number.
struct Edited {
  std::string text;
  int line = 0;
};

Edited replace_line(const std::string& text, std::string_view old_line, std::string_view new_line,
                    int occurrence = 1) {
  std::string out;
  int number = 0, found = 0;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    ++number;
    if (found == 0 && line == old_line && --occurrence == 0) {
      out += std::string(new_line) + "\n";
      found = number;
    } else {
      out += line + "\n";
    }
    if (end == std::string::npos) break;
    start = end + 1;
  }
  if (found == 0) ADD_FAILURE() << "no line " << old_line;
  return {out, found};
}

Scene parse(const std::string& text, const fs::path& dir = data_dir()) {
  return parse_scene(text, "levee.toml", dir);
}

::testing::AssertionResult fails(const std::function<void()>& f, const std::string& file, int line,
                                 const std::string& key,
                                 std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const InputError& e) {
    if (e.file() != file || e.line() != line || e.key() != key) {
      return ::testing::AssertionFailure() << "got file '" << e.file() << "' line " << e.line()
                                           << " key '" << e.key() << "': " << e.what();
    }
    for (const auto& fragment : fragments) {
      if (std::string(e.what()).find(fragment) == std::string::npos) {
        return ::testing::AssertionFailure() << "message lacks '" << fragment << "': " << e.what();
      }
    }
    return ::testing::AssertionSuccess() << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw an InputError";
}

::testing::AssertionResult text_fails(const std::string& text, int line, const std::string& key,
                                      std::initializer_list<std::string> fragments) {
  return fails([&] { parse(text); }, "levee.toml", line, key, fragments);
}

::testing::AssertionResult edit_fails(std::string_view old_line, std::string_view new_line,
                                      const std::string& key,
                                      std::initializer_list<std::string> fragments) {
  const Edited e = replace_line(levee(), old_line, new_line);
  return text_fails(e.text, e.line, key, fragments);
}

/// A scratch folder with a (syntactically irrelevant) .geo file, removed at the end.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/embank_geometry_scene_XXXXXX";
    dir_ = mkdtemp(tmpl);
    std::ofstream(dir_ / "levee.geo") << "Point(1) = {0, 0, 0};\n";
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

constexpr std::string_view kFileTail = R"([geometry]
source = "file"
file = "levee.geo"
base = { motion = { type = "sine", amplitude = 0.5, frequency = 1.0 } }
[[geometry.zones]]
name = "embankment"
material = "fill"
)";

std::string file_scene() { return std::string(kHead) + std::string(kFileTail); }

TEST(GeometryScene, SectionSceneHasEveryValue) {
  const Scene s = parse(levee());
  const GeometrySpec& g = s.geometry;
  EXPECT_TRUE(s.bodies.empty());
  EXPECT_EQ(g.source, GeometrySource::kSection);
  const SectionSpec& sec = g.section;
  EXPECT_DOUBLE_EQ(sec.crest_width, 6.0);
  EXPECT_DOUBLE_EQ(sec.height, 5.0);
  EXPECT_DOUBLE_EQ(sec.slope_left, 2.0);
  EXPECT_DOUBLE_EQ(sec.slope_right, 2.5);
  EXPECT_DOUBLE_EQ(sec.margin_left, 10.0);
  EXPECT_DOUBLE_EQ(sec.margin_right, 12.0);
  EXPECT_EQ(sec.zone, "levee");
  EXPECT_EQ(sec.material, "fill");
  ASSERT_EQ(sec.berms.size(), 2u);
  EXPECT_EQ(sec.berms[0].side, BermSide::kLeft);
  EXPECT_DOUBLE_EQ(sec.berms[0].height, 2.0);
  EXPECT_DOUBLE_EQ(sec.berms[0].width, 3.0);
  EXPECT_EQ(sec.berms[1].side, BermSide::kBoth);  // the default
  ASSERT_EQ(sec.foundation.size(), 2u);
  EXPECT_EQ(sec.foundation[0].name, "upper");
  EXPECT_EQ(sec.foundation[1].material, "fill");
  EXPECT_DOUBLE_EQ(sec.foundation[1].thickness, 3.0);
  EXPECT_EQ(g.base.material, "foundation");
  EXPECT_EQ(g.base.motion.type, MotionType::kRicker);
  EXPECT_DOUBLE_EQ(g.base.motion.frequency, 2.0);
  EXPECT_EQ(g.left.type, SideBoundary::kFixed);
  EXPECT_EQ(g.left.material, "foundation");
  EXPECT_EQ(g.right.type, SideBoundary::kBase);
  EXPECT_EQ(g.right.material, "");
  EXPECT_TRUE(g.file.empty());
  EXPECT_TRUE(g.zones.empty());
}

TEST(GeometryScene, MinimalSectionGetsTheDefaults) {
  const Scene s = parse(std::string(kHead) + R"([geometry]
source = "section"
section = { crest_width = 4, height = 2, slope_left = 1.5, slope_right = 1.5, material = "fill" }
)");
  const GeometrySpec& g = s.geometry;
  EXPECT_DOUBLE_EQ(g.section.margin_left, 0.0);
  EXPECT_DOUBLE_EQ(g.section.margin_right, 0.0);
  EXPECT_EQ(g.section.zone, "embankment");
  EXPECT_TRUE(g.section.berms.empty());
  EXPECT_TRUE(g.section.foundation.empty());
  EXPECT_EQ(g.base.material, "");
  EXPECT_EQ(g.base.motion.type, MotionType::kFixed);
  EXPECT_EQ(g.left.type, SideBoundary::kFree);
  EXPECT_EQ(g.right.type, SideBoundary::kFree);
}

TEST(GeometryScene, WithoutGeometryTheSourceIsRectangles) {
  const Scene s = parse(std::string(kHead) +
                        "[[bodies]]\nname = \"b\"\nmaterial = \"fill\"\n"
                        "x_min = 0\nx_max = 1\ny_min = 0\ny_max = 1\n");
  EXPECT_EQ(s.geometry.source, GeometrySource::kRectangles);
  EXPECT_EQ(scene_to_json(s)["geometry"], (nlohmann::json{{"source", "rectangles"}}));
}

TEST(GeometryScene, FileIsResolvedAgainstTheSceneFolder) {
  const TempDir tmp;
  const Scene s = parse(file_scene(), tmp.path());
  EXPECT_EQ(s.geometry.source, GeometrySource::kFile);
  EXPECT_EQ(s.geometry.file, tmp.path() / "levee.geo");
  EXPECT_TRUE(s.geometry.file.is_absolute());
  ASSERT_EQ(s.geometry.zones.size(), 1u);
  EXPECT_EQ(s.geometry.zones[0].name, "embankment");
  EXPECT_EQ(s.geometry.zones[0].material, "fill");
  EXPECT_EQ(s.geometry.base.motion.type, MotionType::kSine);
}

TEST(GeometryScene, FileErrors) {
  const TempDir tmp;
  const auto at = [&](const std::string& text, int line, const std::string& key,
                      std::initializer_list<std::string> fragments) {
    return fails([&] { parse(text, tmp.path()); }, "levee.toml", line, key, fragments);
  };
  const std::string text = file_scene();
  EXPECT_TRUE(at(replace_line(text, "file = \"levee.geo\"", "file = \"dam.geo\"").text, 12,
                 "geometry.file", {"gmsh file not found", (tmp.path() / "dam.geo").string()}));
  std::ofstream(tmp.path() / "levee.step") << "x";
  EXPECT_TRUE(at(replace_line(text, "file = \"levee.geo\"", "file = \"levee.step\"").text, 12,
                 "geometry.file", {"expected a gmsh .geo, .geo_unrolled or .msh file"}));
  const std::string no_zones =
      replace_line(replace_line(text, "[[geometry.zones]]", "#").text, "name = \"embankment\"", "#")
          .text;
  EXPECT_TRUE(at(replace_line(no_zones, "material = \"fill\"", "#").text, 10, "geometry.zones",
                 {"expected at least 1 [[geometry.zones]] entry"}));
  EXPECT_TRUE(at(replace_line(text, "name = \"embankment\"", "name = \"left\"").text, 15,
                 "geometry.zones[0].name", {"\"left\" is the name of a section wall zone"}));
  // The file is required for source = "file" and does not apply to a section.
  EXPECT_TRUE(at(replace_line(text, "file = \"levee.geo\"", "#").text, 10, "geometry.file",
                 {"missing required key", "for source = \"file\""}));
  EXPECT_TRUE(at(replace_line(text, "source = \"file\"", "source = \"section\"").text, 12,
                 "geometry.file", {"does not apply when source = \"section\""}));
}

TEST(GeometryScene, BodiesAndGeometry) {
  // No body and no geometry: the old rule, with the alternative named.
  EXPECT_TRUE(text_fails(std::string(kHead), 1, "bodies",
                         {"expected at least 1 [[bodies]] entry, found 0", "[geometry]"}));
  // A section and bodies together.
  const std::string both = levee() +
                           "[[bodies]]\nname = \"b\"\nmaterial = \"fill\"\n"
                           "x_min = 0\nx_max = 1\ny_min = 0\ny_max = 1\n";
  EXPECT_TRUE(
      text_fails(both, 44, "bodies", {"cannot be combined with geometry.source = \"section\""}));
  // Section keys without source = "section" are refused by the variant.
  EXPECT_TRUE(
      text_fails(replace_line(levee(), "source = \"section\"", "source = \"rectangles\"").text, 17,
                 "geometry.base", {"does not apply when source = \"rectangles\""}));
  // A section needs its required keys; the message names the [geometry.section] line.
  EXPECT_TRUE(text_fails(replace_line(levee(), "crest_width = 6.0", "").text, 20,
                         "geometry.section.crest_width", {"missing required key (float, m, > 0)"}));
}

TEST(GeometryScene, SideBoundaries) {
  // roller and dashpot are one-sided; free_field joins both sides, like periodic.
  for (const char* type : {"roller", "dashpot"}) {
    const Scene s = parse(replace_line(levee(), "left = { type = \"fixed\", material = \"foundation\" }",
                                       std::string("left = { type = \"") + type + "\" }")
                              .text);
    EXPECT_EQ(s.geometry.left.type, std::string(type) == "roller" ? SideBoundary::kRoller : SideBoundary::kDashpot);
  }
  EXPECT_TRUE(
      text_fails(replace_line(levee(), "left = { type = \"fixed\", material = \"foundation\" }",
                              "left = { type = \"free_field\" }")
                     .text,
                 19, "geometry.right.type",
                 {"must be \"free_field\" too because geometry.left.type = \"free_field\""}));
  EXPECT_TRUE(
      text_fails(replace_line(levee(), "left = { type = \"fixed\", material = \"foundation\" }",
                              "left = { type = \"periodic\" }")
                     .text,
                 19, "geometry.right.type",
                 {"must be \"periodic\" too because geometry.left.type = \"periodic\""}));
  EXPECT_TRUE(
      edit_fails("left = { type = \"fixed\", material = \"foundation\" }",
                 "left = { type = \"sliding\" }", "geometry.left.type",
                 {"expected one of \"free\", \"fixed\", \"base\", \"periodic\", \"roller\", \"dashpot\", "
                  "\"free_field\""}));
}

TEST(GeometryScene, PeriodicSidesNeedAPeriodicDomain) {
  std::string text = replace_line(levee(), "left = { type = \"fixed\", material = \"foundation\" }",
                                  "left = { type = \"periodic\" }")
                         .text;
  text = replace_line(text, "right = { type = \"base\" }", "right = { type = \"periodic\" }").text;
  EXPECT_TRUE(text_fails(text, 3, "domain.periodic_x", {"must be true", "\"periodic\""}));
  text = replace_line(text, "domain = { x_min = -40, x_max = 40, y_min = -10, y_max = 10 }",
                      "domain = { x_min = -40, x_max = 40, y_min = -10, y_max = 10, "
                      "periodic_x = true }")
             .text;
  const Scene s = parse(text);
  EXPECT_EQ(s.geometry.left.type, SideBoundary::kPeriodic);
  EXPECT_TRUE(s.domain.periodic_x);
  const std::string periodic_domain =
      replace_line(levee(), "domain = { x_min = -40, x_max = 40, y_min = -10, y_max = 10 }",
                   "domain = { x_min = -40, x_max = 40, y_min = -10, y_max = 10, "
                   "periodic_x = true }")
          .text;
  EXPECT_TRUE(text_fails(periodic_domain, 18, "geometry.left.type",
                         {"must be \"periodic\"", "domain.periodic_x = true"}));
}

TEST(GeometryScene, SectionCrossChecks) {
  EXPECT_TRUE(edit_fails("height = 2.0", "height = 5.0", "geometry.section.berms[0].height",
                         {"expected < geometry.section.height (= 5)", "below the crest"}));
  EXPECT_TRUE(edit_fails("height = 1.0", "height = 2.0", "geometry.section.berms[1].height",
                         {"berms[0] is at the same height on the left slope"}));
  // The same height on different slopes is fine.
  const std::string right = replace_line(levee(), "side = \"left\"", "side = \"right\"").text;
  EXPECT_NO_THROW(parse(replace_line(right, "height = 1.0", "height = 3.0").text));
  EXPECT_TRUE(edit_fails("name = \"upper\"", "name = \"levee\"",
                         "geometry.section.foundation[0].name",
                         {"duplicate zone name \"levee\"", "geometry.section.zone"}));
  EXPECT_TRUE(edit_fails("name = \"lower\"", "name = \"upper\"",
                         "geometry.section.foundation[1].name", {"duplicate name \"upper\""}));
  EXPECT_TRUE(edit_fails("zone = \"levee\"", "zone = \"base\"", "geometry.section.zone",
                         {"\"base\" is the name of a section wall zone"}));
  EXPECT_TRUE(edit_fails("slope_left = 2.0", "slope_left = -1", "geometry.section.slope_left",
                         {"expected >= 0"}));
  EXPECT_TRUE(edit_fails("material = \"fill\"", "material = \"clay\"", "geometry.section.material",
                         {"\"clay\" is not the name of any [[materials]] entry"}));
}

TEST(GeometryScene, MarginsNeedAFoundation) {
  const std::string text = std::string(kHead) + R"([geometry]
source = "section"
[geometry.section]
crest_width = 12
height = 10
slope_left = 0
slope_right = 2
margin_right = 5
material = "fill"
)";
  EXPECT_TRUE(text_fails(text, 17, "geometry.section.margin_right",
                         {"must be 0 without [[geometry.section.foundation]] layers"}));
  EXPECT_NO_THROW(parse(replace_line(text, "margin_right = 5", "margin_right = 0").text));
}

TEST(GeometryScene, BaseMotionTableIsReadRelativeToTheScene) {
  const std::string text =
      replace_line(levee(),
                   "base = { material = \"foundation\", motion = { type = \"ricker\", amplitude = "
                   "1.0, frequency = 2.0 } }",
                   "base = { motion = { type = \"table\", file = \"ground_motion.csv\" } }")
          .text;
  const Scene s = parse(text);
  EXPECT_EQ(s.geometry.base.motion.type, MotionType::kTable);
  EXPECT_EQ(s.geometry.base.motion.file, data_dir() / "ground_motion.csv");
  EXPECT_EQ(s.geometry.base.motion.table.size(), 4u);
  const std::string missing =
      replace_line(text, "base = { motion = { type = \"table\", file = \"ground_motion.csv\" } }",
                   "base = { motion = { type = \"table\", file = \"nope.csv\" } }")
          .text;
  EXPECT_TRUE(text_fails(missing, 17, "geometry.base.motion.file", {"table file not found"}));
}

TEST(GeometryScene, TomlRoundTripGivesAnEqualScene) {
  const TempDir tmp;
  for (const Scene& original : {parse(levee()), parse(file_scene(), tmp.path())}) {
    const std::string text = scene_to_toml(original);
    const Scene back = parse_scene(text, "roundtrip.toml", "/nonexistent");
    EXPECT_EQ(scene_to_json(back), scene_to_json(original)) << text;
    EXPECT_EQ(scene_to_toml(back), text);
  }
  const nlohmann::json j = scene_to_json(parse(levee()));
  EXPECT_EQ(j["geometry"]["source"], "section");
  EXPECT_FALSE(j["geometry"].contains("file"));  // not a key of the section variant
  EXPECT_FALSE(j["geometry"].contains("zones"));
  EXPECT_EQ(j["geometry"]["section"]["berms"][1]["side"], "both");
  EXPECT_EQ(j["geometry"]["base"]["motion"]["type"], "ricker");
  EXPECT_EQ(j["geometry"]["right"]["type"], "base");
}

Scene code_built_section() {
  Scene s;
  s.source = "case.cpp";
  s.lattice.l0 = 0.5;
  s.domain = {-30.0, 30.0, -10.0, 10.0, false};
  s.time.duration = 0.1;
  s.materials.push_back({"soil", "linear_elastic", 1e7, 0.3, 1800.0});
  s.geometry.source = GeometrySource::kSection;
  s.geometry.section.crest_width = 6.0;
  s.geometry.section.height = 5.0;
  s.geometry.section.slope_left = 2.0;
  s.geometry.section.slope_right = 2.0;
  s.geometry.section.material = "soil";
  s.geometry.section.foundation.push_back({"foundation", "soil", 5.0});
  s.geometry.section.margin_left = 5.0;
  return s;
}

::testing::AssertionResult invalid(const Scene& s, const std::string& key,
                                   std::initializer_list<std::string> fragments) {
  return fails([&] { validate_scene(s); }, "case.cpp", 0, key, fragments);
}

TEST(GeometryScene, ValidateSceneChecksTheSameRules) {
  EXPECT_NO_THROW(validate_scene(code_built_section()));
  Scene s = code_built_section();
  s.geometry.right.type = SideBoundary::kRoller;
  EXPECT_NO_THROW(validate_scene(s));
  s.geometry.right.type = SideBoundary::kFreeField;
  EXPECT_TRUE(invalid(s, "geometry.left.type", {"free_field"}));
  s.geometry.left.type = SideBoundary::kFreeField;
  EXPECT_NO_THROW(validate_scene(s));
  s = code_built_section();
  s.geometry.section.foundation.clear();
  EXPECT_TRUE(invalid(s, "geometry.section.margin_left", {"without"}));
  s = code_built_section();
  s.geometry.section.berms.push_back({BermSide::kRight, 6.0, 1.0});
  EXPECT_TRUE(invalid(s, "geometry.section.berms[0].height", {"below the crest"}));
  s = code_built_section();
  s.geometry.section.height = 0.0;
  EXPECT_TRUE(invalid(s, "geometry.section.height", {"> 0"}));
  s = code_built_section();
  s.geometry.base.motion.type = MotionType::kTable;
  s.geometry.base.motion.table = {{0.0, 0.0}};
  EXPECT_TRUE(invalid(s, "geometry.base.motion.table", {"at least 2 rows"}));
  s = code_built_section();
  s.bodies.push_back({"b", "soil", 0.0, 1.0, 0.0, 1.0});
  EXPECT_TRUE(invalid(s, "bodies", {"cannot be combined"}));
  // A section scene with walls appended (what the geometry module hands the solver) is valid.
  s = code_built_section();
  WallSpec base;
  base.name = "base";
  base.material = "soil";
  base.x_min = -23.0;
  base.x_max = 13.0;
  base.y_min = -6.0;
  base.y_max = -5.0;
  s.walls.push_back(base);
  s.monitors.push_back({"crest_center", {0.0, 5.0}});
  EXPECT_NO_THROW(validate_scene(s));
}

}  // namespace
}  // namespace embank
