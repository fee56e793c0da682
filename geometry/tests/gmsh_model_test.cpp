// The gmsh wrapper (gmsh_model.h): the session's pitfalls, building a model from an
// outline and reading models back from .geo and .msh files.

#include "embank/geometry/gmsh_model.h"

#include <omp.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>
#include <sstream>
#include <string>

#include "embank/core/error.h"

namespace embank::geometry {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/embank_gmsh_test_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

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

using SegmentSet = std::set<std::array<double, 4>>;
SegmentSet segment_set(const std::vector<Segment>& segs) {
  SegmentSet out;
  for (const Segment& s : segs) {
    out.insert(s.a < s.b ? std::array<double, 4>{s.a[0], s.a[1], s.b[0], s.b[1]}
                         : std::array<double, 4>{s.b[0], s.b[1], s.a[0], s.a[1]});
  }
  return out;
}

::testing::AssertionResult input_error(const std::function<void()>& f, const std::string& file,
                                       const std::string& key, const std::string& fragment) {
  try {
    f();
  } catch (const InputError& e) {
    if (e.file() != file || e.key() != key) {
      return ::testing::AssertionFailure()
             << "file " << e.file() << " key " << e.key() << ": " << e.what();
    }
    if (std::string(e.what()).find(fragment) == std::string::npos) {
      return ::testing::AssertionFailure() << "lacks '" << fragment << "': " << e.what();
    }
    return ::testing::AssertionSuccess() << e.what();
  } catch (...) {
    return ::testing::AssertionFailure() << "threw something else than an InputError";
  }
  return ::testing::AssertionFailure() << "did not throw";
}

TEST(GmshSession, RestoresOpenMpThreadsAndPrintsNothing) {
  omp_set_num_threads(3);
  const TempDir tmp;
  const fs::path capture = tmp.path() / "stdout.txt";
  std::fflush(stdout);
  const int saved = dup(STDOUT_FILENO);
  FILE* sink = std::fopen(capture.c_str(), "w");
  ASSERT_NE(sink, nullptr);
  dup2(fileno(sink), STDOUT_FILENO);
  {
    const GmshSession session;
    EXPECT_EQ(omp_get_max_threads(), 3);
    add_outline_model(section_outline(levee_spec()));
    extract_model("levee.toml", "geometry.section", 0.1);
    write_model(tmp.path() / "levee.msh", 1.0);
    write_model(tmp.path() / "levee.geo_unrolled", 1.0);
    open_model_file(tmp.path() / "levee.msh", "geometry.file");
    extract_model("levee.msh", "geometry.file", 0.1);
  }
  std::fflush(stdout);
  dup2(saved, STDOUT_FILENO);
  close(saved);
  std::fclose(sink);
  EXPECT_EQ(omp_get_max_threads(), 3);  // gmsh's 1 does not survive the session
  EXPECT_EQ(fs::file_size(capture), 0u);
  EXPECT_GT(fs::file_size(tmp.path() / "levee.msh"), 0u);
  omp_set_num_threads(1);
}

TEST(GmshSession, OneAtATime) {
  const GmshSession first;
  EXPECT_THROW(GmshSession(), std::logic_error);
}

TEST(GmshModel, OutlineReadsBackAsTheOutline) {
  SectionSpec spec = levee_spec();
  spec.berms.push_back({BermSide::kLeft, 2.5, 1.5});
  const SectionOutline outline = section_outline(spec);
  const SectionModel direct = section_model(outline, "s.toml", "geometry.section");
  const GmshSession session;
  add_outline_model(outline, {{"user", {1.0, -1.0}}});
  const SectionModel m = extract_model("s.toml", "geometry.section", 0.1);
  EXPECT_EQ(m.zone_names, direct.zone_names);
  ASSERT_EQ(m.surfaces.size(), direct.surfaces.size());
  for (std::size_t k = 0; k < m.surfaces.size(); ++k) {
    EXPECT_EQ(m.surfaces[k].zone, direct.surfaces[k].zone);
    EXPECT_EQ(segment_set(m.surfaces[k].outline), segment_set(direct.surfaces[k].outline));
  }
  ASSERT_EQ(m.curves.size(), direct.curves.size());
  for (const auto& [name, segs] : direct.curves) {
    EXPECT_EQ(segment_set(m.curves.at(name)), segment_set(segs)) << name;
  }
  ASSERT_EQ(m.points.size(), 6u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(m.points[k].name, direct.points[k].name);
    EXPECT_EQ(m.points[k].position, direct.points[k].position);
  }
  EXPECT_EQ(m.points[5].name, "user");
  EXPECT_EQ(m.points[5].position, (Vec2d{1.0, -1.0}));
}

TEST(GmshModel, MissingAndBrokenFilesAreInputErrors) {
  const TempDir tmp;
  const GmshSession session;
  const fs::path missing = tmp.path() / "nope.geo";
  EXPECT_TRUE(input_error([&] { open_model_file(missing, "geometry.file"); }, missing.string(),
                          "geometry.file", "gmsh file not found"));
  const fs::path bad = tmp.write("bad.geo", "Point(1) = {0, 0, 0};\nLine(1) = {1, 2;\n");
  EXPECT_TRUE(input_error([&] { open_model_file(bad, "geometry.file"); }, bad.string(),
                          "geometry.file", "gmsh: "));
}

TEST(GmshModel, AFileThatCrashesGmshIsAnInputError) {
  // A .msh whose physical name has dimension 5: gmsh 4.8's reader indexes past its
  // per-dimension tables and dies (SIGSEGV). The file is opened in a child first, so this
  // process reports it instead of crashing.
  const TempDir tmp;
  const GmshSession gmsh_open;  // gmsh initialised for this test
  add_outline_model(section_outline(levee_spec()));
  write_model(tmp.path() / "good.msh", 2.0);
  std::ifstream in(tmp.path() / "good.msh");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("$PhysicalNames\n");
  ASSERT_NE(at, std::string::npos);
  const std::size_t first = text.find('\n', text.find('\n', at) + 1) + 1;  // the first name's line
  ASSERT_EQ(text.compare(first, 2, "0 "), 0) << text.substr(first, 20);
  text[first] = '5';
  const fs::path bad = tmp.write("bad.msh", text);
  EXPECT_TRUE(input_error([&] { open_model_file(bad, "geometry.file"); }, bad.string(), "geometry.file",
                          "gmsh crashed reading the file"));
  // The good file still opens in this process afterwards.
  EXPECT_NO_THROW(open_model_file(tmp.path() / "good.msh", "geometry.file"));
}

TEST(GmshModel, CurvedBoundariesAreSampledFinely) {
  // A half disc of radius 5 on a flat base: the arc is sampled at steps of at most 0.05.
  const TempDir tmp;
  const fs::path geo = tmp.write("dome.geo", R"(
Point(1) = {-5, 0, 0};
Point(2) = {0, 0, 0};
Point(3) = {5, 0, 0};
Circle(1) = {3, 2, 1};
Line(2) = {1, 3};
Curve Loop(1) = {1, 2};
Plane Surface(1) = {1};
Physical Surface("dome") = {1};
Physical Curve("base") = {2};
Physical Curve("surface") = {1};
)");
  const GmshSession session;
  open_model_file(geo, "geometry.file");
  const SectionModel m = extract_model(geo.string(), "geometry.file", 0.05);
  EXPECT_NO_THROW(check_section_model(m));
  ASSERT_EQ(m.surfaces.size(), 1u);
  EXPECT_GE(m.surfaces[0].outline.size(),
            1u + static_cast<std::size_t>(5.0 * std::numbers::pi / 0.05));
  for (const Segment& s : m.curves.at("surface")) {
    EXPECT_LE(std::hypot(s.b[0] - s.a[0], s.b[1] - s.a[1]), 0.05 + 1e-12);
  }
  const double exact = 0.5 * std::numbers::pi * 25.0;
  EXPECT_NEAR(outline_area(m.surfaces[0].outline), exact, 2e-4 * exact);
}

TEST(GmshModel, MshFilesUseTheirMesh) {
  const TempDir tmp;
  const SectionOutline outline = section_outline(levee_spec());
  const SectionModel direct = section_model(outline, "s", "geometry.section");
  const GmshSession session;
  add_outline_model(outline);
  write_model(tmp.path() / "levee.msh", 2.0);
  open_model_file(tmp.path() / "levee.msh", "geometry.file");
  const SectionModel m = extract_model("levee.msh", "geometry.file", 0.1);
  EXPECT_NO_THROW(check_section_model(m));
  EXPECT_EQ(m.zone_names, direct.zone_names);
  ASSERT_EQ(m.surfaces.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    // The mesh splits the straight edges into pieces of about 2 m: same area, more segments.
    EXPECT_GT(m.surfaces[k].outline.size(), direct.surfaces[k].outline.size());
    EXPECT_NEAR(outline_area(m.surfaces[k].outline), outline_area(direct.surfaces[k].outline),
                1e-9);
  }
  EXPECT_EQ(m.points.size(), 5u);
}

TEST(GmshModel, ModelErrors) {
  const TempDir tmp;
  const std::string square = R"(
Point(1) = {0, 0, 0}; Point(2) = {4, 0, 0}; Point(3) = {4, 3, 0}; Point(4) = {0, 3, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
)";
  const GmshSession session;
  const fs::path none = tmp.write("none.geo", square + "Physical Curve(\"base\") = {1};\n");
  open_model_file(none, "geometry.file");
  EXPECT_TRUE(input_error([&] { extract_model(none.string(), "geometry.file", 0.1); },
                          none.string(), "geometry.file", "surface 1 is in no physical surface"));
  const fs::path unnamed = tmp.write("unnamed.geo", square + "Physical Surface(7) = {1};\n");
  open_model_file(unnamed, "geometry.file");
  EXPECT_TRUE(input_error([&] { extract_model(unnamed.string(), "geometry.file", 0.1); },
                          unnamed.string(), "geometry.file", "physical surface 7 has no name"));
  const fs::path points = tmp.write(
      "points.geo", square + "Physical Surface(\"a\") = {1};\nPhysical Point(\"two\") = {1, 2};\n");
  open_model_file(points, "geometry.file");
  EXPECT_TRUE(input_error([&] { extract_model(points.string(), "geometry.file", 0.1); },
                          points.string(), "geometry.file",
                          "holds 2 points; a monitor is one point"));
}

}  // namespace
}  // namespace embank::geometry
