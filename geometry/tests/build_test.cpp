// Lattices of whole scenes (build.h), the example scenes, and the built scenes in the solver.

#include "embank/geometry/build.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "embank/core/error.h"
#include "embank/seismic/base_motion.h"
#include "embank/solver/simulation.h"

namespace embank::geometry {
namespace {

namespace fs = std::filesystem;

fs::path scenes() { return fs::path(EMBANK_SOURCE_DIR) / "scenes"; }

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/embank_build_test_XXXXXX";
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

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// scenes/levee/levee.toml at the analysis resolution l0 = 0.25 m (the numbers its README
/// shows for the lattice; the scene itself runs at the demo resolution).
std::string levee_text() {
  std::string text = read(scenes() / "levee" / "levee.toml");
  const auto at = text.find("\nl0 = ");
  EXPECT_NE(at, std::string::npos);
  const auto end = text.find('\n', at + 1);
  return text.replace(at, end - at, "\nl0 = 0.25");
}
Scene levee_scene() { return parse_scene(levee_text(), "levee.toml", scenes() / "levee"); }

::testing::AssertionResult input_error(const std::function<void()>& f, const std::string& file,
                                       const std::string& key,
                                       std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const InputError& e) {
    if (e.file() != file || e.key() != key) {
      return ::testing::AssertionFailure()
             << "file " << e.file() << " key " << e.key() << ": " << e.what();
    }
    for (const auto& s : fragments) {
      if (std::string(e.what()).find(s) == std::string::npos) {
        return ::testing::AssertionFailure() << "lacks '" << s << "': " << e.what();
      }
    }
    return ::testing::AssertionSuccess() << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

void expect_same_lattice(const BuiltScene& a, const BuiltScene& b) {
  EXPECT_EQ(a.lattice.zone_names, b.lattice.zone_names);
  ASSERT_EQ(a.lattice.size(), b.lattice.size());
  EXPECT_EQ(a.lattice.position, b.lattice.position);
  EXPECT_EQ(a.lattice.kind, b.lattice.kind);
  EXPECT_EQ(a.lattice.material, b.lattice.material);
  EXPECT_EQ(a.lattice.zone, b.lattice.zone);
  EXPECT_EQ(a.lattice.wall, b.lattice.wall);
  ASSERT_EQ(a.scene.walls.size(), b.scene.walls.size());
  for (std::size_t w = 0; w < a.scene.walls.size(); ++w) {
    EXPECT_EQ(a.scene.walls[w].name, b.scene.walls[w].name);
    EXPECT_EQ(a.scene.walls[w].material, b.scene.walls[w].material);
  }
  ASSERT_EQ(a.report.monitors.size(), b.report.monitors.size());
  for (std::size_t k = 0; k < a.report.monitors.size(); ++k) {
    EXPECT_EQ(a.report.monitors[k].name, b.report.monitors[k].name);
    EXPECT_EQ(a.report.monitors[k].particle, b.report.monitors[k].particle);
  }
}

TEST(BuildScene, ParametricAndGeoPathsGiveTheSameLattice) {
  for (const char* name : {"levee", "road_embankment", "gl1999_slope"}) {
    SCOPED_TRACE(name);
    const fs::path dir = scenes() / name;
    const BuiltScene parametric = build_scene(load_scene(dir / (std::string(name) + ".toml")));
    const BuiltScene imported = build_scene(load_scene(dir / (std::string(name) + "_geo.toml")));
    expect_same_lattice(parametric, imported);
    for (const ZoneReport& z : parametric.report.zones) {
      EXPECT_LT(std::abs(z.area_error), 0.01) << z.name;  // l0 <= H/20 in all three
    }
  }
}

TEST(BuildScene, LeveeNumbers) {
  // The numbers scenes/levee/README.md shows.
  const BuiltScene b = build_scene(levee_scene());
  ASSERT_EQ(b.report.zones.size(), 2u);
  EXPECT_EQ(b.report.zones[0].name, "embankment");
  EXPECT_EQ(b.report.zones[0].particles, 1484u);
  EXPECT_DOUBLE_EQ(b.report.zones[0].area, 80.0);
  EXPECT_EQ(b.report.zones[1].particles, 4232u);
  EXPECT_DOUBLE_EQ(b.report.zones[1].area, 230.0);
  ASSERT_EQ(b.report.walls.size(), 1u);
  EXPECT_EQ(b.report.walls[0].particles, 552u);  // 3 rows of 184 under the 46 m base
  EXPECT_EQ(b.lattice.size(), 1484u + 4232u + 552u);
  EXPECT_EQ(b.lattice.zone_names, (std::vector<std::string>{"embankment", "foundation", "base"}));
}

TEST(BuildScene, TheSolverSceneCarriesTheSectionsWallsAndMonitors) {
  const Scene scene = levee_scene();
  const BuiltScene b = build_scene(scene);
  EXPECT_NO_THROW(validate_scene(b.scene));
  ASSERT_EQ(b.scene.walls.size(), 1u);
  EXPECT_EQ(b.scene.walls[0].name, "base");
  EXPECT_EQ(b.scene.walls[0].material, "foundation");
  EXPECT_EQ(b.scene.walls[0].motion.type, MotionType::kSynthetic);
  EXPECT_LT(b.scene.walls[0].y_max, -5.0 + 1e-9 + 0.5 * 0.25);
  ASSERT_EQ(b.scene.monitors.size(), 8u);
  EXPECT_EQ(b.scene.monitors[0].name, "crest_center");
  EXPECT_EQ(b.scene.monitors[5].name, "slope_left");
  EXPECT_EQ(b.scene.monitors[7].name, "foundation_mid");
  for (std::size_t k = 0; k < b.lattice.size(); ++k) {
    EXPECT_EQ(b.lattice.wall[k], b.lattice.kind[k] == 1 ? 0 : -1);
  }
  // The input scene is unchanged: no walls, its three monitors.
  EXPECT_TRUE(scene.walls.empty());
  EXPECT_EQ(scene.monitors.size(), 3u);
}

TEST(BuildScene, RectanglesScenesAreUnchanged) {
  const Scene scene = load_scene(scenes() / "shaken_block" / "shaken_block.toml");
  const ParticleLattice a = build_lattice(scene);
  const ParticleLattice b = rectangles_lattice(scene);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.material, b.material);
  EXPECT_EQ(a.zone, b.zone);
  EXPECT_EQ(a.wall, b.wall);
  EXPECT_EQ(a.zone_names, b.zone_names);
  const BuiltScene built = build_scene(scene);
  EXPECT_EQ(scene_to_json(built.scene), scene_to_json(scene));
  EXPECT_EQ(built.report.zones.size(), 1u);
  EXPECT_EQ(built.report.monitors.size(), 3u);
}

TEST(BuildScene, SideBoundaries) {
  // road_embankment: sides of type "base" are part of the base wall.
  const BuiltScene road =
      build_scene(load_scene(scenes() / "road_embankment" / "road_embankment.toml"));
  ASSERT_EQ(road.scene.walls.size(), 1u);
  bool left = false, right = false;
  for (std::size_t k = 0; k < road.lattice.size(); ++k) {
    if (road.lattice.kind[k] == 0) continue;
    EXPECT_EQ(road.lattice.wall[k], 0);
    left = left || road.lattice.position[k][0] < -24.0;
    right = right || road.lattice.position[k][0] > 24.0;
  }
  EXPECT_TRUE(left && right);
  // gl1999: a fixed side is a wall of its own, without motion.
  const BuiltScene gl = build_scene(load_scene(scenes() / "gl1999_slope" / "gl1999_slope.toml"));
  ASSERT_EQ(gl.scene.walls.size(), 2u);
  EXPECT_EQ(gl.scene.walls[1].name, "left");
  EXPECT_EQ(gl.scene.walls[1].motion.type, MotionType::kFixed);
  EXPECT_EQ(gl.lattice.zone_names, (std::vector<std::string>{"slope", "base", "left"}));
  for (std::size_t k = 0; k < gl.lattice.size(); ++k) {
    if (gl.lattice.wall[k] == 1) {
      EXPECT_LT(gl.lattice.position[k][0], -6.0);
    }
  }
}

TEST(BuildScene, SoilParticleSidesAddNoWalls) {
  // roller, dashpot and free_field act on the outermost soil particles: the lattice and
  // the walls are those of free sides, and the solver finds one side particle (or one
  // tied pair) per lattice row of the foundation (docs/boundaries.md).
  Scene scene = load_scene(scenes() / "levee" / "levee.toml");
  scene.lattice.l0 *= 2.0;  // coarser, for time
  const BuiltScene free = build_scene(scene);
  std::set<long long> rows;
  double x_lo = 1e9;
  for (std::size_t k = 0; k < free.lattice.size(); ++k)
    if (free.lattice.kind[k] == 0) x_lo = std::min(x_lo, free.lattice.position[k][0]);
  for (std::size_t k = 0; k < free.lattice.size(); ++k)
    if (free.lattice.kind[k] == 0 && free.lattice.position[k][0] < x_lo + 0.75 * scene.lattice.l0)
      rows.insert(std::llround(free.lattice.position[k][1] * 1e6));
  EXPECT_GT(rows.size(), 4u);
  for (const SideBoundary type : {SideBoundary::kRoller, SideBoundary::kDashpot, SideBoundary::kFreeField}) {
    scene.geometry.left.type = scene.geometry.right.type = type;
    BuiltScene b = build_scene(scene);
    EXPECT_EQ(b.lattice.size(), free.lattice.size());
    EXPECT_EQ(b.scene.walls.size(), free.scene.walls.size());
    seismic::resolve_motions(b.scene);
    solver::Simulation sim(b.scene, b.lattice);
    if (type == SideBoundary::kFreeField) {
      EXPECT_EQ(sim.side_particle_count(), 0u);
      EXPECT_EQ(sim.tied_pairs().size(), rows.size());
    } else {
      EXPECT_EQ(sim.side_particle_count(), 2 * rows.size());
      EXPECT_TRUE(sim.tied_pairs().empty());
    }
  }
}

TEST(BuildScene, PeriodicSection) {
  std::string text = levee_text();
  text = replaced(text, "left = { type = \"free_field\" }", "left = { type = \"periodic\" }");
  text = replaced(text, "right = { type = \"free_field\" }", "right = { type = \"periodic\" }");
  const std::string periodic = replaced(text, "x_min = -30.0\nx_max = 30.0",
                                        "x_min = -23.0\nx_max = 23.0\nperiodic_x = true");
  const BuiltScene b = build_scene(parse_scene(periodic, "periodic.toml", scenes() / "levee"));
  EXPECT_EQ(b.scene.walls.size(), 1u);  // the base only
  const std::string shifted = replaced(text, "x_min = -30.0\nx_max = 30.0",
                                       "x_min = -24.0\nx_max = 22.0\nperiodic_x = true");
  EXPECT_TRUE(
      input_error([&] { build_scene(parse_scene(shifted, "shifted.toml", scenes() / "levee")); },
                  "shifted.toml", "domain.x_min",
                  {"a periodic section's period is its width", "domain.x_min = -23"}));
}

TEST(BuildScene, SceneErrors) {
  const std::string levee = levee_text();
  const fs::path dir = scenes() / "levee";
  const auto built = [&](const std::string& text) {
    build_scene(parse_scene(text, "t.toml", dir));
  };
  // A zone thinner than 2 l0.
  EXPECT_TRUE(input_error(
      [&] {
        built(replaced(levee, "thickness = 5.0",
                       "thickness = 5.0\n[[geometry.section.foundation]]\nname = "
                       "\"thin\"\nmaterial = \"fill\"\nthickness = 0.3"));
      },
      "t.toml", "lattice.l0", {"zone \"thin\" is thinner than 2 l0 = 0.5 m"}));
  // l0 larger than the section.
  EXPECT_TRUE(input_error([&] { built(replaced(levee, "l0 = 0.25", "l0 = 11.0")); }, "t.toml",
                          "lattice.l0", {"not smaller than the section (46 m wide, 10 m high)"}));
  // A domain too small.
  EXPECT_TRUE(input_error([&] { built(replaced(levee, "x_max = 30.0", "x_max = 20.0")); }, "t.toml",
                          "domain", {"span [-23", "outside the domain [-30, 20]"}));
  // Names the section takes for itself.
  EXPECT_TRUE(input_error(
      [&] {
        built(levee +
              "[[walls]]\nname = \"base\"\nmaterial = \"fill\"\nx_min = 0\nx_max = 1\ny_min = "
              "6\ny_max = 7\n");
      },
      "t.toml", "walls[0].name", {"\"base\" is the name of a wall the section builds"}));
  EXPECT_TRUE(input_error(
      [&] { built(levee + "[[monitors]]\nname = \"crest_left\"\nx = -2\ny = 5\n"); }, "t.toml",
      "monitors[3].name", {"\"crest_left\" is also a named point of the section, at (-3, 5)"}));
  EXPECT_NO_THROW(built(levee + "[[monitors]]\nname = \"crest_left\"\nx = -3\ny = 5\n"));
}

TEST(BuildScene, UserWallsAreAddedAfterTheSection) {
  const std::string levee = levee_text();
  const std::string text =
      levee +
      "[[walls]]\nname = \"sheet_pile\"\nmaterial = \"foundation\"\nx_min = 15.0\nx_max = 15.5\n"
      "y_min = 0.0\ny_max = 3.0\n";
  const BuiltScene b = build_scene(parse_scene(text, "t.toml", scenes() / "levee"));
  ASSERT_EQ(b.scene.walls.size(), 2u);
  EXPECT_EQ(b.scene.walls[0].name, "sheet_pile");  // the user's keep their index
  EXPECT_EQ(b.scene.walls[1].name, "base");
  EXPECT_EQ(b.lattice.zone_names,
            (std::vector<std::string>{"embankment", "foundation", "sheet_pile", "base"}));
  std::size_t pile = 0;
  for (std::size_t k = 0; k < b.lattice.size(); ++k) {
    if (b.lattice.wall[k] != 0) continue;
    ++pile;
    EXPECT_EQ(b.lattice.zone[k], 2);
    EXPECT_GE(b.lattice.position[k][1], 0.0);
  }
  EXPECT_EQ(pile, 2u * 14u);  // 2 sites per row (0.5 m at l0 = 0.25), 14 rows in 3 m
  EXPECT_NO_THROW(validate_scene(b.scene));
}

TEST(BuildScene, ImportedNamesMustMatchTheScene) {
  const TempDir tmp;
  const std::string geo = read(scenes() / "levee" / "levee.geo");
  const std::string scene = read(scenes() / "levee" / "levee_geo.toml");
  const auto built_with = [&](const std::string& geo_text, const std::string& scene_text) {
    const fs::path g = tmp.write("levee.geo", geo_text);
    build_scene(parse_scene(scene_text, "t.toml", tmp.path()));
    return g;
  };
  const std::string file = (tmp.path() / "levee.geo").string();
  EXPECT_TRUE(input_error(
      [&] {
        built_with(
            replaced(geo, "Physical Surface(\"foundation\")", "Physical Surface(\"ground\")"),
            scene);
      },
      file, "geometry.file",
      {"the file has physical surfaces \"embankment\", \"ground\"",
       "the scene expects surfaces \"embankment\", \"foundation\"",
       "missing from the file: \"foundation\"", "not in the scene: \"ground\""}));
  EXPECT_TRUE(input_error(
      [&] { built_with(replaced(geo, "Physical Curve(\"base\") = {6};\n", ""), scene); }, file,
      "geometry.file",
      {"missing physical curve \"base\" (the base wall is built along it)",
       "curves \"left\", \"right\", \"surface\""}));
  EXPECT_TRUE(input_error(
      [&] {
        built_with(replaced(geo, "Physical Curve(\"left\")", "Physical Curve(\"west\")"), scene);
      },
      file, "geometry.file", {"physical curve \"west\" is not a boundary name"}));
  EXPECT_TRUE(input_error(
      [&] {
        built_with(replaced(replaced(geo, "Physical Curve(\"left\") = {10};\n", ""),
                            "Physical Curve(\"surface\") = {2, 3, 4, 5, 8, 9};",
                            "Physical Curve(\"surface\") = {2, 3, 4, 5, 8, 9, 10};"),
                   replaced(replaced(scene, "left = { type = \"free_field\" }", "left = { type = \"fixed\" }"),
                            "right = { type = \"free_field\" }", "right = { type = \"free\" }"));
      },
      file, "geometry.file",
      {"missing physical curve \"left\" (geometry.left.type = \"fixed\" needs it)"}));
  // An open outline: the loop of the embankment misses its left slope.
  EXPECT_TRUE(input_error(
      [&] {
        built_with(replaced(replaced(geo, "Curve Loop(1) = {1, 2, 3, 4, 5};",
                                     "Curve Loop(1) = {1, 2, 3, 4};"),
                            "Physical Curve(\"surface\") = {2, 3, 4, 5, 8, 9};",
                            "Physical Curve(\"surface\") = {2, 3, 4, 8, 9};"),
                   scene);
      },
      file, "geometry.file", {"zone \"embankment\" (surface 1) is open at"}));
  // A self-intersecting outline: the crest points swapped make the embankment a bow tie.
  EXPECT_TRUE(input_error(
      [&] {
        built_with(replaced(replaced(geo, "Point(3) = {3, 5, 0};", "Point(3) = {-3, 5, 0};"),
                            "Point(5) = {-3, 5, 0};", "Point(5) = {3, 5, 0};"),
                   scene);
      },
      file, "geometry.file", {"crosses itself"}));
}

TEST(BuildScene, WrittenModelsReadBackToTheSameLattice) {
  const TempDir tmp;
  const Scene scene = load_scene(scenes() / "road_embankment" / "road_embankment.toml");
  BuildOptions opt;
  opt.model_files = {tmp.path() / "road.geo_unrolled", tmp.path() / "road.msh"};
  const BuiltScene original = build_scene(scene, opt);
  const std::string geo_scene = read(scenes() / "road_embankment" / "road_embankment_geo.toml");
  for (const char* file : {"road.geo_unrolled", "road.msh"}) {
    SCOPED_TRACE(file);
    const std::string text = replaced(geo_scene, "file = \"road_embankment.geo\"",
                                      std::string("file = \"") + file + "\"");
    expect_same_lattice(original, build_scene(parse_scene(text, "t.toml", tmp.path())));
  }
}

TEST(SolverRuns, ExampleScenesStepInTheSolver) {
  for (const char* name : {"levee", "road_embankment", "gl1999_slope"}) {
    SCOPED_TRACE(name);
    Scene scene = load_scene(scenes() / name / (std::string(name) + ".toml"));
    scene.lattice.l0 *= 2.0;  // coarser, for time (still thick enough zones)
    scene.geostatic.enabled = false;
    BuiltScene b = build_scene(scene);
    seismic::resolve_motions(b.scene);
    solver::Simulation sim(b.scene, b.lattice);
    EXPECT_EQ(sim.particles().size(), b.lattice.size());
    ASSERT_EQ(sim.monitors().size(), b.report.monitors.size());
    for (std::size_t k = 0; k < sim.monitors().size(); ++k) {
      EXPECT_EQ(sim.monitors()[k].particle, b.report.monitors[k].particle);
      EXPECT_DOUBLE_EQ(sim.monitors()[k].snap_distance, b.report.monitors[k].snap_distance);
    }
    sim.begin_stage("dynamic");
    for (int s = 0; s < 50; ++s) EXPECT_NO_THROW(sim.step(false, s % 10 == 0));
  }
}

}  // namespace
}  // namespace embank::geometry
