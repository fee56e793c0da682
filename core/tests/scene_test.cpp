#include "embank/core/scene.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "embank/core/error.h"

namespace embank {
namespace {

namespace fs = std::filesystem;

fs::path source_dir() { return EMBANK_SOURCE_DIR; }
fs::path data_dir() { return source_dir() / "core" / "tests" / "data"; }

// A valid scene with every key written out, one per line, so that a test can replace one
// line and know the line number the error must report.
constexpr std::string_view kBase = R"(format_version = 1
[meta]
title = "test"
description = "unit test scene"
[lattice]
l0 = 0.1
re_ratio = 2.9
type = "hexagonal"
[domain]
x_min = 0.0
x_max = 10.0
y_min = 0.0
y_max = 5.0
periodic_x = false
[physics]
gravity = [0.0, -9.81]
[time]
duration = 1.0
dt = "auto"
courant = 0.2
[damping]
ratio = 0.05
f1 = 1.0
f2 = 10.0
reference_wall = "base"
[geostatic]
enabled = true
local_damping = 0.8
force_tolerance = 1e-5
kinetic_tolerance = 1e-10
max_steps = 1000
[output]
snapshot_interval = 0.1
history_interval = 0.01
[[materials]]
name = "sand"
model = "linear_elastic"
E = 1e7
nu = 0.3
density = 1800
[[materials]]
name = "steel"
E = 2e11
nu = 0.3
density = 7800
[[bodies]]
name = "soil"
material = "sand"
x_min = 0.0
x_max = 10.0
y_min = 0.0
y_max = 2.0
[[walls]]
name = "base"
material = "steel"
x_min = 0.0
x_max = 10.0
y_min = -0.3
y_max = 0.0
motion = { type = "ricker", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }
[[walls]]
name = "side"
material = "steel"
x_min = -0.3
x_max = 0.0
y_min = 0.0
y_max = 2.0
[[monitors]]
name = "crest"
x = 5.0
y = 2.0
)";

std::vector<std::string> base_lines() {
  std::vector<std::string> lines;
  std::istringstream in{std::string(kBase)};
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

int base_line_count() { return static_cast<int>(base_lines().size()); }

/// kBase with the `occurrence`-th line equal to `old_line` replaced by `new_line`
/// (a single line, so that later line numbers do not move).
struct Edited {
  std::string text;
  int line;  ///< 1-based number of the replaced line
};

Edited replace_line(std::string_view old_line, std::string_view new_line, int occurrence = 1) {
  std::vector<std::string> lines = base_lines();
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] == old_line && --occurrence == 0) {
      lines[i] = std::string(new_line);
      return {join_lines(lines), static_cast<int>(i + 1)};
    }
  }
  ADD_FAILURE() << "kBase has no line " << old_line;
  return {"", 0};
}

/// `head` (on line 1 on) followed by kBase with its lines `first`..`last` (1-based)
/// commented out, so that a root-level key can replace a table without moving lines.
std::string head_and_base_without(std::string_view head, int first, int last) {
  std::vector<std::string> lines = base_lines();
  for (int i = first; i <= last; ++i) lines[static_cast<std::size_t>(i - 1)] = std::string("#");
  std::string text(head);
  text += join_lines(lines);
  return text;
}

/// kBase followed by `tail`; the tail's first line is base_line_count() + 1.
std::string with_tail(std::string_view tail) { return std::string(kBase) + std::string(tail); }

Scene parse(const std::string& text, const fs::path& base_dir = data_dir()) {
  return parse_scene(text, "test.toml", base_dir);
}

/// Runs `f` and checks that it throws an InputError for `file`, `line` and `key` whose
/// message contains the location prefix and every fragment.
::testing::AssertionResult throws_input_error(const std::function<void()>& f,
                                              const std::string& file, int line,
                                              const std::string& key,
                                              std::initializer_list<std::string> fragments) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string what = e.what();
    std::string prefix = file;
    if (line > 0) prefix += ":" + std::to_string(line);
    prefix += ": ";
    if (!key.empty()) prefix += key + ": ";
    if (e.file() != file || e.line() != line || e.key() != key) {
      return ::testing::AssertionFailure() << "got file '" << e.file() << "' line " << e.line()
                                           << " key '" << e.key() << "': " << what;
    }
    if (what.rfind(prefix, 0) != 0) {
      return ::testing::AssertionFailure()
             << "message does not start with '" << prefix << "': " << what;
    }
    for (const auto& fragment : fragments) {
      if (what.find(fragment) == std::string::npos) {
        return ::testing::AssertionFailure() << "message lacks '" << fragment << "': " << what;
      }
    }
    return ::testing::AssertionSuccess() << what;
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw a non-InputError: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

::testing::AssertionResult text_fails(const std::string& text, int line, const std::string& key,
                                      std::initializer_list<std::string> fragments) {
  return throws_input_error([&] { parse(text); }, "test.toml", line, key, fragments);
}

::testing::AssertionResult edit_fails(std::string_view old_line, std::string_view new_line,
                                      const std::string& key,
                                      std::initializer_list<std::string> fragments,
                                      int occurrence = 1) {
  const Edited e = replace_line(old_line, new_line, occurrence);
  return text_fails(e.text, e.line, key, fragments);
}

/// A scratch folder removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The hash of the working directory keeps concurrent runs from two build trees apart.
    path_ = fs::temp_directory_path() /
            ("embank_scene_test_" + std::string(info->name()) + "_" +
             std::to_string(std::hash<std::string>{}(fs::current_path().string())));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  fs::path write(const std::string& name, const std::string& content) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << content;
    return p;
  }

 private:
  fs::path path_;
};

/// kBase with a table-driven third wall reading `file`; the `file` key is on the returned
/// line.
Edited with_table_wall(const std::string& file) {
  const std::string tail =
      "[[walls]]\nname = \"shaker\"\nmaterial = \"steel\"\nx_min = 10.0\n"
      "x_max = 10.3\ny_min = 0.0\ny_max = 2.0\n[walls.motion]\n"
      "type = \"table\"\nfile = \"" +
      file + "\"\n";
  return {with_tail(tail), base_line_count() + 10};
}

// ---- Valid scenes ---------------------------------------------------------------------------

TEST(SceneParse, FullSceneFileHasEveryValue) {
  const Scene s = load_scene(data_dir() / "scene_full.toml");
  EXPECT_EQ(s.source, data_dir() / "scene_full.toml");
  EXPECT_EQ(s.format_version, 1);
  EXPECT_EQ(s.title, "layer on shaken base");
  EXPECT_EQ(s.description, "unit test scene with every section");
  EXPECT_DOUBLE_EQ(s.lattice.l0, 0.05);
  EXPECT_DOUBLE_EQ(s.lattice.re_ratio, 3.1);
  EXPECT_EQ(s.lattice.type, LatticeType::kSquare);
  EXPECT_EQ(s.lattice.n0, NumberDensity::kInterior);
  EXPECT_DOUBLE_EQ(s.domain.x_min, -1.0);
  EXPECT_DOUBLE_EQ(s.domain.x_max, 11.0);
  EXPECT_DOUBLE_EQ(s.domain.y_min, -1.0);  // an integer where a float is expected
  EXPECT_DOUBLE_EQ(s.domain.y_max, 6.0);
  EXPECT_TRUE(s.domain.periodic_x);
  EXPECT_EQ(s.physics.gravity, (Vec2d{0.0, -9.8}));
  EXPECT_DOUBLE_EQ(s.time.duration, 2.5);
  ASSERT_TRUE(s.time.dt.has_value());
  EXPECT_DOUBLE_EQ(*s.time.dt, 1e-4);
  EXPECT_DOUBLE_EQ(s.time.courant, 0.25);
  EXPECT_DOUBLE_EQ(s.damping.ratio, 0.02);
  EXPECT_DOUBLE_EQ(s.damping.f1, 0.5);
  EXPECT_DOUBLE_EQ(s.damping.f2, 20.0);
  EXPECT_EQ(s.damping.reference_wall, "base");
  EXPECT_TRUE(s.geostatic.enabled);
  EXPECT_DOUBLE_EQ(s.geostatic.local_damping, 0.7);
  EXPECT_DOUBLE_EQ(s.geostatic.force_tolerance, 1e-6);
  EXPECT_DOUBLE_EQ(s.geostatic.kinetic_tolerance, 1e-12);
  EXPECT_EQ(s.geostatic.max_steps, 50000);
  EXPECT_DOUBLE_EQ(s.output.snapshot_interval, 0.1);
  EXPECT_DOUBLE_EQ(s.output.history_interval, 0.001);

  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "sand");
  EXPECT_EQ(s.materials[0].model, "linear_elastic");
  EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 5e7);
  EXPECT_DOUBLE_EQ(s.materials[0].poisson_ratio, 0.25);
  EXPECT_DOUBLE_EQ(s.materials[0].density, 1900.0);
  EXPECT_DOUBLE_EQ(s.materials[1].youngs_modulus, 2.1e11);

  ASSERT_EQ(s.bodies.size(), 1u);
  EXPECT_EQ(s.bodies[0].name, "layer");
  EXPECT_EQ(s.bodies[0].material, "sand");
  EXPECT_DOUBLE_EQ(s.bodies[0].x_max, 10.0);
  EXPECT_DOUBLE_EQ(s.bodies[0].y_max, 3.0);

  ASSERT_EQ(s.walls.size(), 3u);
  const MotionSpec& table = s.walls[0].motion;
  EXPECT_EQ(table.type, MotionType::kTable);
  EXPECT_EQ(table.quantity, MotionQuantity::kAcceleration);
  EXPECT_EQ(table.file, data_dir() / "ground_motion.csv");
  EXPECT_TRUE(table.file.is_absolute());
  const std::vector<std::pair<double, double>> rows{
      {0.0, 0.0}, {0.01, 0.5}, {0.02, -0.25}, {0.03, 0.0}};
  EXPECT_EQ(table.table, rows);

  const MotionSpec& sweep = s.walls[1].motion;
  EXPECT_EQ(sweep.type, MotionType::kSweep);
  EXPECT_EQ(sweep.quantity, MotionQuantity::kVelocity);
  EXPECT_DOUBLE_EQ(sweep.direction[0], 0.6);  // [3, 4] normalised
  EXPECT_DOUBLE_EQ(sweep.direction[1], 0.8);
  EXPECT_DOUBLE_EQ(sweep.amplitude, 0.1);
  EXPECT_DOUBLE_EQ(sweep.frequency, 1.0);
  EXPECT_DOUBLE_EQ(sweep.f_end, 8.0);
  EXPECT_DOUBLE_EQ(sweep.duration, 2.0);
  EXPECT_DOUBLE_EQ(sweep.t0, 0.1);

  EXPECT_EQ(s.walls[2].motion.type, MotionType::kFixed);  // no motion table: fixed

  ASSERT_EQ(s.monitors.size(), 2u);
  EXPECT_EQ(s.monitors[0].name, "surface");
  EXPECT_EQ(s.monitors[0].position, (Vec2d{5.0, 3.0}));
  EXPECT_EQ(s.monitors[1].position, (Vec2d{5.0, 1.5}));
}

TEST(SceneParse, MinimalSceneGetsTheDefaults) {
  const Scene s = parse(R"(
format_version = 1
lattice = { l0 = 0.2 }
domain = { x_min = 0, x_max = 4, y_min = 0, y_max = 2 }
time = { duration = 0 }
[[materials]]
name = "clay"
E = 3e6
nu = 0.45
density = 1600
[[bodies]]
name = "b"
material = "clay"
x_min = 0
x_max = 4
y_min = 0
y_max = 1
)");
  const Scene d;  // the struct defaults are the documented defaults
  EXPECT_EQ(s.source, "test.toml");
  EXPECT_EQ(s.title, "");
  EXPECT_DOUBLE_EQ(s.lattice.re_ratio, 2.9);
  EXPECT_EQ(s.lattice.type, LatticeType::kHexagonal);
  EXPECT_EQ(s.lattice.n0, NumberDensity::kParticle);
  EXPECT_FALSE(s.domain.periodic_x);
  EXPECT_EQ(s.physics.gravity, d.physics.gravity);
  EXPECT_FALSE(s.time.dt.has_value());
  EXPECT_DOUBLE_EQ(s.time.courant, 0.2);
  EXPECT_DOUBLE_EQ(s.damping.ratio, 0.0);
  EXPECT_DOUBLE_EQ(s.damping.f1, 1.0);
  EXPECT_DOUBLE_EQ(s.damping.f2, 10.0);
  EXPECT_EQ(s.damping.reference_wall, "");
  EXPECT_FALSE(s.geostatic.enabled);
  EXPECT_DOUBLE_EQ(s.geostatic.local_damping, 0.8);
  EXPECT_DOUBLE_EQ(s.geostatic.force_tolerance, 1e-5);
  EXPECT_DOUBLE_EQ(s.geostatic.kinetic_tolerance, 1e-10);
  EXPECT_EQ(s.geostatic.max_steps, 200000);
  EXPECT_DOUBLE_EQ(s.output.snapshot_interval, 0.0);
  EXPECT_DOUBLE_EQ(s.output.history_interval, 0.0);
  EXPECT_EQ(s.materials[0].model, "linear_elastic");
  EXPECT_TRUE(s.walls.empty());
  EXPECT_TRUE(s.monitors.empty());
}

TEST(SceneParse, BaseSceneAndMotionDefaults) {
  const Scene s = parse(std::string(kBase));
  ASSERT_EQ(s.walls.size(), 2u);
  const MotionSpec& ricker = s.walls[0].motion;
  EXPECT_EQ(ricker.type, MotionType::kRicker);
  EXPECT_EQ(ricker.quantity, MotionQuantity::kAcceleration);
  EXPECT_EQ(ricker.direction, (Vec2d{1.0, 0.0}));
  EXPECT_DOUBLE_EQ(ricker.amplitude, 2.0);
  EXPECT_DOUBLE_EQ(ricker.frequency, 5.0);
  EXPECT_DOUBLE_EQ(ricker.t0, 0.3);
  EXPECT_EQ(s.walls[1].motion.type, MotionType::kFixed);
  EXPECT_EQ(s.material_index("steel"), 1);
  EXPECT_EQ(s.material_index("sand"), 0);
  EXPECT_EQ(s.material_index("rock"), -1);
}

TEST(SceneParse, TimeStepIsAutoOrAPositiveNumber) {
  EXPECT_FALSE(parse(std::string(kBase)).time.dt.has_value());
  const Scene fixed = parse(replace_line("dt = \"auto\"", "dt = 2e-5").text);
  ASSERT_TRUE(fixed.time.dt.has_value());
  EXPECT_DOUBLE_EQ(*fixed.time.dt, 2e-5);
  EXPECT_TRUE(edit_fails("dt = \"auto\"", "dt = \"fast\"", "time.dt",
                         {"expected float or \"auto\"", "got string \"fast\""}));
  EXPECT_TRUE(edit_fails("dt = \"auto\"", "dt = 0", "time.dt", {"> 0"}));
  EXPECT_TRUE(edit_fails("dt = \"auto\"", "dt = -1e-3", "time.dt", {"> 0", "negative dt"}));
}

TEST(SceneParse, MotionAsSubTableAndDirectionIsNormalised) {
  const Scene s = parse(with_tail(R"([[walls]]
name = "top"
material = "steel"
x_min = 0.0
x_max = 10.0
y_min = 2.0
y_max = 2.3
[walls.motion]
type = "sine"
quantity = "displacement"
direction = [0, -2]
amplitude = 0.01
frequency = 2
duration = 0
)"));
  ASSERT_EQ(s.walls.size(), 3u);
  const MotionSpec& m = s.walls[2].motion;
  EXPECT_EQ(m.type, MotionType::kSine);
  EXPECT_EQ(m.quantity, MotionQuantity::kDisplacement);
  EXPECT_EQ(m.direction, (Vec2d{0.0, -1.0}));
  EXPECT_DOUBLE_EQ(m.frequency, 2.0);
}

// ---- Error classes --------------------------------------------------------------------------

TEST(SceneErrors, MissingFileNamesThePath) {
  const fs::path missing = data_dir() / "no_such_scene.toml";
  EXPECT_TRUE(throws_input_error([&] { load_scene(missing); }, missing.string(), 0, "",
                                 {"file not found", missing.string()}));
}

TEST(SceneErrors, SyntaxErrorHasTheLine) {
  EXPECT_TRUE(
      text_fails("format_version = 1\n[lattice]\nl0 = = 0.1\n", 3, "", {"TOML syntax error"}));
  EXPECT_TRUE(text_fails("format_version = 1\n\n[lattice\n", 3, "", {"TOML syntax error"}));
}

TEST(SceneErrors, FormatVersionMustBeTheInteger1) {
  EXPECT_TRUE(edit_fails("format_version = 1", "", "format_version",
                         {"missing required key", "integer", "exactly 1"}));
  EXPECT_TRUE(edit_fails("format_version = 1", "format_version = 2", "format_version",
                         {"unsupported value 2: expected exactly 1"}));
  EXPECT_TRUE(edit_fails("format_version = 1", "format_version = 1.0", "format_version",
                         {"expected integer, got float 1"}));
  EXPECT_TRUE(edit_fails("format_version = 1", "format_version = \"1\"", "format_version",
                         {"expected integer, got string \"1\""}));
  // The version is checked before anything else: a newer file's unknown keys do not mask it.
  EXPECT_TRUE(
      text_fails("format_version = 2\nnew_key = 1\n", 1, "format_version", {"expected exactly 1"}));
}

TEST(SceneErrors, UnknownKeyListsTheAllowedKeys) {
  EXPECT_TRUE(edit_fails("re_ratio = 2.9", "re_ration = 2.9", "lattice.re_ration",
                         {"unknown key", "allowed keys here: l0, re_ratio, type, n0"}));
  EXPECT_TRUE(edit_fails("density = 7800", "rho = 7800", "materials[1].rho",
                         {"unknown key", "E, nu, density"}));
  EXPECT_TRUE(edit_fails("[output]", "[outputs]", "outputs", {"unknown key", "output"}));
  EXPECT_TRUE(edit_fails("y = 2.0", "z = 2.0", "monitors[0].z", {"unknown key", "name, x, y"}));
}

TEST(SceneErrors, MotionKeysThatDoNotApplyToTheType) {
  EXPECT_TRUE(
      edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                 "motion = { type = \"fixed\", frequency = 5.0 }", "walls[0].motion.frequency",
                 {"does not apply when type = \"fixed\"", "allowed keys then: type"}));
  EXPECT_TRUE(edit_fails(
      "motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
      "motion = { type = \"ricker\", frequency = 5.0, duration = 1.0 }", "walls[0].motion.duration",
      {"does not apply when type = \"ricker\"", "frequency"}));
  EXPECT_TRUE(
      edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                 "motion = { type = \"table\", file = \"ground_motion.csv\", amplitude = 1.0 }",
                 "walls[0].motion.amplitude",
                 {"does not apply when type = \"table\"",
                  "allowed keys then: type, quantity, direction, "
                  "file"}));
  EXPECT_TRUE(
      edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                 "motion = { type = \"sine\", frequency = 5.0, f_end = 9.0 }",
                 "walls[0].motion.f_end", {"does not apply when type = \"sine\""}));
  EXPECT_TRUE(
      edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                 "motion = { type = \"quake\" }", "walls[0].motion.type",
                 {"expected one of \"fixed\", \"ricker\", \"sine\", \"sweep\", \"table\"",
                  "got string \"quake\""}));
}

TEST(SceneErrors, MotionRequiredKeysAndRanges) {
  const std::string ricker =
      "motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }";
  EXPECT_TRUE(edit_fails(ricker, "motion = { type = \"ricker\", amplitude = 2.0 }",
                         "walls[0].motion.frequency",
                         {"missing required key", "Hz", "> 0", "for type = \"ricker\""}));
  EXPECT_TRUE(edit_fails(ricker, "motion = { type = \"ricker\", frequency = 0 }",
                         "walls[0].motion.frequency", {"value 0 out of range", "> 0"}));
  EXPECT_TRUE(edit_fails(ricker, "motion = { type = \"sweep\", frequency = 1, f_end = 5 }",
                         "walls[0].motion.duration",
                         {"missing required key", "for type = \"sweep\""}));
  EXPECT_TRUE(edit_fails(
      ricker, "motion = { type = \"sweep\", frequency = 1, f_end = 5, duration = 0 }",
      "walls[0].motion.duration", {"value 0 out of range", "> 0", "for type = \"sweep\""}));
  EXPECT_TRUE(edit_fails(ricker,
                         "motion = { type = \"sweep\", frequency = 1, f_end = 0, duration = 1 }",
                         "walls[0].motion.f_end", {"> 0"}));
  EXPECT_TRUE(edit_fails(ricker, "motion = { type = \"sine\", frequency = 1, duration = -1 }",
                         "walls[0].motion.duration", {">= 0", "negative duration"}));
  EXPECT_TRUE(edit_fails(ricker, "motion = { type = \"table\" }", "walls[0].motion.file",
                         {"missing required key", "string"}));
  EXPECT_TRUE(edit_fails(ricker,
                         "motion = { type = \"ricker\", frequency = 1, direction = [0.0, 0] }",
                         "walls[0].motion.direction", {"non-zero"}));
  EXPECT_TRUE(edit_fails(ricker,
                         "motion = { type = \"ricker\", frequency = 1, quantity = \"jerk\" }",
                         "walls[0].motion.quantity", {"\"acceleration\", \"velocity\""}));
}

TEST(SceneErrors, MissingMotionKeyInSubTableReportsTheSubTableLine) {
  const std::string tail =
      "[[walls]]\nname = \"top\"\nmaterial = \"steel\"\nx_min = 0\n"
      "x_max = 1\ny_min = 2\ny_max = 3\n[walls.motion]\ntype = \"sine\"\n";
  EXPECT_TRUE(text_fails(with_tail(tail), base_line_count() + 8, "walls[2].motion.frequency",
                         {"missing required key"}));
}

TEST(SceneErrors, WrongTypeSaysExpectedAndGot) {
  EXPECT_TRUE(
      edit_fails("l0 = 0.1", "l0 = \"0.1\"", "lattice.l0", {"expected float, got string \"0.1\""}));
  EXPECT_TRUE(edit_fails("max_steps = 1000", "max_steps = 1000.5", "geostatic.max_steps",
                         {"expected integer, got float 1000.5"}));
  EXPECT_TRUE(edit_fails("periodic_x = false", "periodic_x = 0", "domain.periodic_x",
                         {"expected boolean, got integer 0"}));
  EXPECT_TRUE(edit_fails("name = \"sand\"", "name = 3", "materials[0].name",
                         {"expected string, got integer 3"}));
  EXPECT_TRUE(edit_fails("type = \"hexagonal\"", "n0 = \"surface\"", "lattice.n0",
                         {"expected one of \"particle\", \"interior\""}));
  EXPECT_TRUE(edit_fails("type = \"hexagonal\"", "type = \"hex\"", "lattice.type",
                         {"expected one of \"hexagonal\", \"square\"", "got string \"hex\""}));
  EXPECT_TRUE(edit_fails("gravity = [0.0, -9.81]", "gravity = [0.0, -9.81, 0.0]", "physics.gravity",
                         {"expected array of 2 floats, got 3 elements"}));
  EXPECT_TRUE(edit_fails("gravity = [0.0, -9.81]", "gravity = [0.0, \"down\"]",
                         "physics.gravity[1]", {"expected float, got string \"down\""}));
  EXPECT_TRUE(edit_fails("gravity = [0.0, -9.81]", "gravity = -9.81", "physics.gravity",
                         {"expected array of 2 floats, got float -9.81"}));
  EXPECT_TRUE(edit_fails("E = 1e7", "E = nan", "materials[0].E", {"expected a finite float"}));
  EXPECT_TRUE(edit_fails("max_steps = 1000", "max_steps = 3000000000", "geostatic.max_steps",
                         {"does not fit a 32-bit int"}));
  ASSERT_EQ(base_lines()[20], "[damping]");
  EXPECT_TRUE(text_fails(head_and_base_without("damping = 0.1\n", 21, 25), 1, "damping",
                         {"expected table, got float 0.1"}));
  ASSERT_EQ(base_lines()[52], "[[walls]]");
  ASSERT_EQ(base_lines()[66], "y_max = 2.0");
  EXPECT_TRUE(text_fails(head_and_base_without("walls = 3\n", 53, 67), 1, "walls",
                         {"expected array of tables, got integer 3"}));
  EXPECT_TRUE(
      text_fails(head_and_base_without("walls = [{ name = \"w\", material = \"steel\", x_min = 0, "
                                       "x_max = 1, y_min = 0, y_max = 1 }, 2]\n",
                                       53, 67),
                 1, "walls[1]", {"expected table, got integer 2"}));
}

TEST(SceneErrors, IntegersAreAcceptedWhereFloatsAreExpected) {
  const Scene s = parse(replace_line("E = 1e7", "E = 10000000").text);
  EXPECT_DOUBLE_EQ(s.materials[0].youngs_modulus, 1e7);
}

struct RangeCase {
  std::string old_line;
  std::string new_line;
  std::string key;
  std::string expected;
};

class SceneRangeErrors : public ::testing::TestWithParam<RangeCase> {};

TEST_P(SceneRangeErrors, NameKeyLineAndRange) {
  const RangeCase& c = GetParam();
  EXPECT_TRUE(edit_fails(c.old_line, c.new_line, c.key, {"out of range", c.expected}));
}

INSTANTIATE_TEST_SUITE_P(
    Declared, SceneRangeErrors,
    ::testing::Values(
        RangeCase{"E = 1e7", "E = 0", "materials[0].E", "expected > 0"},
        RangeCase{"E = 2e11", "E = -2e11", "materials[1].E", "(negative E)"},
        RangeCase{"nu = 0.3", "nu = 0.5", "materials[0].nu", "expected in (-1, 0.5)"},
        RangeCase{"nu = 0.3", "nu = -1", "materials[0].nu", "expected in (-1, 0.5)"},
        RangeCase{"density = 1800", "density = -1800", "materials[0].density", "negative density"},
        RangeCase{"density = 1800", "density = 0", "materials[0].density", "expected > 0"},
        RangeCase{"l0 = 0.1", "l0 = 0", "lattice.l0", "expected > 0"},
        RangeCase{"re_ratio = 2.9", "re_ratio = 0.99", "lattice.re_ratio", "expected in [1, 4]"},
        RangeCase{"re_ratio = 2.9", "re_ratio = 30", "lattice.re_ratio", "expected in [1, 4]"},
        RangeCase{"duration = 1.0", "duration = -1", "time.duration", "expected >= 0"},
        RangeCase{"courant = 0.2", "courant = 0", "time.courant", "expected in (0, 1]"},
        RangeCase{"courant = 0.2", "courant = 1.01", "time.courant", "expected in (0, 1]"},
        RangeCase{"ratio = 0.05", "ratio = 1", "damping.ratio", "expected in [0, 1)"},
        RangeCase{"ratio = 0.05", "ratio = -0.1", "damping.ratio", "expected in [0, 1)"},
        RangeCase{"f1 = 1.0", "f1 = 0", "damping.f1", "expected > 0"},
        RangeCase{"f2 = 10.0", "f2 = 1.0", "damping.f2", "expected > f1 (= 1)"},
        RangeCase{"local_damping = 0.8", "local_damping = 1", "geostatic.local_damping",
                  "expected in (0, 1)"},
        RangeCase{"force_tolerance = 1e-5", "force_tolerance = 0", "geostatic.force_tolerance",
                  "expected > 0"},
        RangeCase{"kinetic_tolerance = 1e-10", "kinetic_tolerance = -1",
                  "geostatic.kinetic_tolerance", "expected > 0"},
        RangeCase{"max_steps = 1000", "max_steps = 0", "geostatic.max_steps", "expected >= 1"},
        RangeCase{"snapshot_interval = 0.1", "snapshot_interval = -0.1", "output.snapshot_interval",
                  "expected >= 0"},
        RangeCase{"history_interval = 0.01", "history_interval = -1", "output.history_interval",
                  "expected >= 0"},
        RangeCase{"x_max = 10.0", "x_max = 0", "domain.x_max", "expected > x_min (= 0)"},
        RangeCase{"y_max = 5.0", "y_max = -1", "domain.y_max", "expected > y_min (= 0)"}));

TEST(SceneErrors, DefaultOutOfRangeAgainstASiblingReportsTheTableLine) {
  std::vector<std::string> lines = base_lines();
  ASSERT_EQ(lines[20], "[damping]");
  lines[22] = "f1 = 20";
  lines[23] = "#";  // f2 falls back to its default, 10
  EXPECT_TRUE(text_fails(join_lines(lines), 21, "damping.f2",
                         {"value 10 (the default) out of range", "> f1 (= 20)"}));
}

TEST(SceneErrors, MissingRequiredKeyReportsTheEnclosingTableLine) {
  const Edited e = replace_line("E = 2e11", "");
  // The second [[materials]] header is 2 lines above E.
  EXPECT_TRUE(
      text_fails(e.text, e.line - 2, "materials[1].E", {"missing required key (float, Pa, > 0)"}));
  const Edited l0 = replace_line("l0 = 0.1", "");
  EXPECT_TRUE(text_fails(l0.text, l0.line - 1, "lattice.l0", {"missing required key", "m"}));
  // A missing table reports its required keys at the root (line 1).
  const std::string no_time =
      std::string(kBase).replace(std::string(kBase).find("[time]\n"), 7, "[timing]\n");
  EXPECT_TRUE(text_fails(no_time, 17, "timing", {"unknown key"}));
  std::vector<std::string> lines = base_lines();
  lines[4] = "#";  // [lattice]
  lines[5] = "#";  // l0
  lines[6] = "#";  // re_ratio
  lines[7] = "#";  // type
  EXPECT_TRUE(text_fails(join_lines(lines), 1, "lattice.l0", {"missing required key"}));
  const Edited name = replace_line("name = \"crest\"", "");
  EXPECT_TRUE(
      text_fails(name.text, name.line - 1, "monitors[0].name", {"missing required key (string)"}));
}

TEST(SceneErrors, AtLeastOneMaterialAndOneBody) {
  EXPECT_TRUE(
      text_fails("format_version = 1\nlattice = { l0 = 0.1 }\n"
                 "domain = { x_min = 0, x_max = 1, y_min = 0, y_max = 1 }\n"
                 "time = { duration = 1 }\n",
                 1, "materials", {"expected at least 1 [[materials]] entry, found 0"}));
  EXPECT_TRUE(
      text_fails("format_version = 1\nlattice = { l0 = 0.1 }\n"
                 "domain = { x_min = 0, x_max = 1, y_min = 0, y_max = 1 }\n"
                 "time = { duration = 1 }\n"
                 "materials = [{ name = \"m\", E = 1, nu = 0, density = 1 }]\n"
                 "bodies = []\n",
                 6, "bodies", {"expected at least 1 [[bodies]] entry, found 0"}));
}

// ---- Cross checks ---------------------------------------------------------------------------

TEST(SceneCrossChecks, MaterialMustExist) {
  EXPECT_TRUE(edit_fails("material = \"sand\"", "material = \"clay\"", "bodies[0].material",
                         {"\"clay\" is not the name of any [[materials]] entry",
                          "defined names: \"sand\", \"steel\""}));
  EXPECT_TRUE(edit_fails("material = \"steel\"", "material = \"iron\"", "walls[1].material",
                         {"\"iron\"", "defined names: \"sand\", \"steel\""}, 2));
}

TEST(SceneCrossChecks, RectanglesNeedPositiveExtent) {
  EXPECT_TRUE(edit_fails("x_max = 10.0", "x_max = -1.0", "bodies[0].x_max",
                         {"out of range", "> x_min (= 0)"}, 2));
  EXPECT_TRUE(edit_fails("y_max = 2.0", "y_max = 0.0", "bodies[0].y_max", {"> y_min (= 0)"}));
  EXPECT_TRUE(edit_fails("y_max = 0.0", "y_max = -0.3", "walls[0].y_max", {"> y_min (= -0.3)"}));
}

TEST(SceneCrossChecks, NamesAreUniqueWithinEachArray) {
  EXPECT_TRUE(
      edit_fails("name = \"steel\"", "name = \"sand\"", "materials[1].name",
                 {"duplicate name \"sand\"", "already used by materials[0].name (line 36)"}));
  EXPECT_TRUE(edit_fails("name = \"side\"", "name = \"base\"", "walls[1].name",
                         {"duplicate name \"base\"", "walls[0].name"}));
  EXPECT_TRUE(text_fails(with_tail("[[monitors]]\nname = \"crest\"\nx = 1\ny = 1\n"),
                         base_line_count() + 2, "monitors[1].name", {"duplicate name"}));
  EXPECT_TRUE(text_fails(with_tail("[[bodies]]\nname = \"soil\"\nmaterial = \"sand\"\n"
                                   "x_min = 0\nx_max = 1\ny_min = 2\ny_max = 3\n"),
                         base_line_count() + 2, "bodies[1].name", {"duplicate name \"soil\""}));
  // The same name in different arrays is fine.
  EXPECT_NO_THROW(parse(replace_line("name = \"crest\"", "name = \"soil\"").text));
}

// The Maxwell element must relax well above the fitted band (docs/formulation.md, Damping).
// A spacing that would fill the domain with more sites than lattice.max_particles is
// refused before any is built (it ran out of memory after 17 s), naming the count, the
// limit and how to raise it; the limit can be raised.
TEST(SceneCrossChecks, DomainThatWouldHoldTooManyParticlesIsRefused) {
  // The base scene's domain is 10 m x 5 m: about 6.4e8 sites at l0 = 3e-4 m.
  EXPECT_TRUE(edit_fails("l0 = 0.1", "l0 = 0.0003", "lattice.l0",
                         {"holds up to 6.42e+08 lattice sites", "lattice.max_particles = 5000000",
                          "raise lattice.max_particles"}));
  const Edited e = replace_line("l0 = 0.1", "l0 = 0.003\nmax_particles = 7000000");
  EXPECT_NO_THROW(parse(e.text));
}

// A body outside the domain would leave it at the first step ("run unstable"): refused at
// the body's key. Walls may lie outside (a base under the domain's floor).
TEST(SceneCrossChecks, BodiesLieInsideTheDomain) {
  EXPECT_TRUE(edit_fails("x_max = 10.0", "x_max = 12.0", "bodies[0].x_max",
                         {"lies outside the domain (domain.x_max 10)", "[0, 10] x [0, 5]"}, 2));
  EXPECT_TRUE(edit_fails("y_min = 0.0", "y_min = -1.0", "bodies[0].y_min",
                         {"lies outside the domain (domain.y_min 0)"}, 2));
}

// A periodic period that is not a whole number of spacings puts the sites of one edge
// closer than l0 to the images of the other's: refused, with a period that works.
TEST(SceneCrossChecks, PeriodicPeriodIsAWholeNumberOfSpacings) {
  Edited e = replace_line("periodic_x = false", "periodic_x = true");
  EXPECT_NO_THROW(parse(e.text));  // 10 m = 100 l0
  const std::string domain_edge = "x_max = 10.0\n";
  e.text.replace(e.text.find(domain_edge), domain_edge.size(), "x_max = 10.05\n");
  EXPECT_TRUE(text_fails(
      e.text, 11, "domain.x_max",
      {"period x_max - x_min = 10.05 m must be a whole number of lattice spacings l0 = 0.1 m",
       "for example x_max = 10"}));
}

TEST(SceneCrossChecks, MaxwellCutoffLiesWellAboveTheBand) {
  EXPECT_TRUE(edit_fails("f1 = 1.0", "cutoff = 20.0", "damping.cutoff",
                         {"expected 0 (Rayleigh's dashpot) or at least 3 f2 = 30"}));
  EXPECT_EQ(parse(replace_line("f1 = 1.0", "cutoff = 30.0").text).damping.cutoff, 30.0);
  EXPECT_EQ(parse(std::string(kBase)).damping.cutoff, 0.0);
}

TEST(SceneCrossChecks, ReferenceWallMustNameAWall) {
  EXPECT_TRUE(edit_fails(
      "reference_wall = \"base\"", "reference_wall = \"floor\"", "damping.reference_wall",
      {"\"floor\" is not the name of any [[walls]] entry", "\"base\", \"side\""}));
  EXPECT_NO_THROW(
      parse(replace_line("reference_wall = \"base\"", "reference_wall = \"side\"").text));
  EXPECT_NO_THROW(parse(replace_line("reference_wall = \"base\"", "reference_wall = \"\"").text));
}

TEST(SceneCrossChecks, RollingFrictionNeedsSpin) {
  EXPECT_TRUE(text_fails(with_tail("[contact]\nmode = \"on\"\nrolling_friction = 0.1\n"), base_line_count() + 3,
                         "contact.rolling_friction", {"needs contact.spin = true"}));
  const Scene s = parse(with_tail("[contact]\nmode = \"on\"\nspin = true\nrolling_friction = 0.1\n"));
  EXPECT_TRUE(s.contact.spin);
  EXPECT_EQ(s.contact.rolling_friction, 0.1);
}

TEST(SceneCrossChecks, SeveralMovingWallsWithDampingNeedAReferenceWall) {
  std::vector<std::string> lines = base_lines();
  ASSERT_EQ(lines[24], "reference_wall = \"base\"");
  ASSERT_EQ(lines[61], "name = \"side\"");
  lines[61] = "motion = { type = \"sine\", frequency = 1.0 }";
  lines.insert(lines.begin() + 61, "name = \"side\"");
  const std::string named = join_lines(lines);
  EXPECT_NO_THROW(parse(named));
  lines[24] = "reference_wall = \"\"";
  EXPECT_TRUE(text_fails(join_lines(lines), 25, "damping.reference_wall",
                         {"must name a wall", "\"base\", \"side\""}));
  lines[24] = "#";  // absent: the [damping] line
  EXPECT_TRUE(text_fails(join_lines(lines), 21, "damping.reference_wall", {"must name a wall"}));
  lines[21] = "ratio = 0.0";
  EXPECT_NO_THROW(parse(join_lines(lines)));
}

// ---- Motion tables --------------------------------------------------------------------------

TEST(SceneMotionTable, ReadsWhitespaceAndCommaColumnsRelativeToTheScene) {
  TempDir dir;
  dir.write("record.txt", "# t a\n\n0 1\n  0.5\t-2e-1  \n1.0,3\n+1.5 , 4\r\n");
  const Edited e = with_table_wall("record.txt");
  dir.write("scene.toml", e.text);
  const Scene s = load_scene(dir.path() / "scene.toml");
  const MotionSpec& m = s.walls[2].motion;
  EXPECT_EQ(m.type, MotionType::kTable);
  EXPECT_EQ(m.file, fs::absolute(dir.path() / "record.txt").lexically_normal());
  const std::vector<std::pair<double, double>> rows{{0, 1}, {0.5, -0.2}, {1.0, 3}, {1.5, 4}};
  EXPECT_EQ(m.table, rows);
}

TEST(SceneMotionTable, ErrorsNameTheTableFileAndLine) {
  TempDir dir;
  const std::string key = "walls[2].motion.file";
  const auto table_error = [&](const std::string& content, int line,
                               std::initializer_list<std::string> fragments) {
    const fs::path file = dir.write("t.csv", content);
    return throws_input_error([&] { parse(with_table_wall("t.csv").text, dir.path()); },
                              file.string(), line, key, fragments);
  };
  EXPECT_TRUE(table_error("0 0\n1 abc\n", 2, {"value is not a finite number: \"abc\""}));
  EXPECT_TRUE(table_error("# h\nzero 0\n1 1\n", 2, {"time is not a finite number"}));
  EXPECT_TRUE(table_error("0 0 0\n", 1, {"expected 2 columns", "got 3"}));
  EXPECT_TRUE(table_error("0,0\n1\n", 2, {"expected 2 columns", "got 1"}));
  EXPECT_TRUE(table_error("0, 0\n1,,2\n", 2, {"got 3"}));
  EXPECT_TRUE(
      table_error("0 0\n1 1\n\n1 2\n", 4, {"time 1 is not strictly increasing (previous row: 1)"}));
  EXPECT_TRUE(table_error("# only one row\n0 0\n", 0, {"expected at least 2 rows", "found 1"}));
  EXPECT_TRUE(table_error("", 0, {"found 0"}));

  const Edited missing = with_table_wall("absent.csv");
  EXPECT_TRUE(throws_input_error([&] { parse(missing.text, dir.path()); }, "test.toml",
                                 missing.line, key,
                                 {"table file not found", (dir.path() / "absent.csv").string()}));
}

// ---- Outputs --------------------------------------------------------------------------------

TEST(SceneOutput, JsonHasTheTomlShape) {
  const Scene s = load_scene(data_dir() / "scene_full.toml");
  const nlohmann::json j = scene_to_json(s);
  EXPECT_EQ(j["format_version"], 1);
  EXPECT_EQ(j["meta"]["title"], "layer on shaken base");
  EXPECT_EQ(j["lattice"]["type"], "square");
  EXPECT_EQ(j["time"]["dt"], 1e-4);
  EXPECT_EQ(j["materials"][0]["E"], 5e7);
  EXPECT_EQ(j["materials"][0]["nu"], 0.25);
  EXPECT_EQ(j["walls"][0]["motion"]["type"], "table");
  EXPECT_EQ(j["walls"][0]["motion"]["file"], (data_dir() / "ground_motion.csv").string());
  EXPECT_FALSE(j["walls"][0]["motion"].contains("table"));
  EXPECT_FALSE(j["walls"][0]["motion"].contains("amplitude"));  // not a table-motion key
  EXPECT_EQ(j["walls"][1]["motion"]["f_end"], 8.0);
  EXPECT_EQ(j["walls"][2]["motion"], (nlohmann::json{{"type", "fixed"}}));
  EXPECT_EQ(j["monitors"][1]["x"], 5.0);
  EXPECT_EQ(parse(std::string(kBase)).time.dt, std::nullopt);
  EXPECT_EQ(scene_to_json(parse(std::string(kBase)))["time"]["dt"], "auto");
}

TEST(SceneOutput, TomlRoundTripGivesAnEqualScene) {
  for (const Scene& original :
       {load_scene(data_dir() / "scene_full.toml"), parse(std::string(kBase))}) {
    const std::string text = scene_to_toml(original);
    const Scene back = parse_scene(text, "roundtrip.toml", "/nonexistent");
    EXPECT_EQ(scene_to_json(back), scene_to_json(original)) << text;
    ASSERT_EQ(back.walls.size(), original.walls.size());
    for (std::size_t i = 0; i < back.walls.size(); ++i) {
      EXPECT_EQ(back.walls[i].motion.table, original.walls[i].motion.table);
      EXPECT_EQ(back.walls[i].motion.direction, original.walls[i].motion.direction);
    }
    EXPECT_EQ(scene_to_toml(back), text);
  }
  // Written numbers are short where that is exact.
  const std::string text = scene_to_toml(parse(std::string(kBase)));
  EXPECT_NE(text.find("l0 = 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("gravity = [ 0.0, -9.81 ]"), std::string::npos) << text;
}

TEST(SceneOutput, TomlOfACodeBuiltSceneReadsBack) {
  Scene s = parse(std::string(kBase));
  s.time.dt = 0.1 + 0.2;  // not representable in short decimal
  s.walls[1].motion.type = MotionType::kSine;
  s.walls[1].motion.frequency = 1.0 / 3.0;
  s.walls[1].motion.direction = {0.0, 1.0};
  s.damping.reference_wall = "base";
  s.monitors.clear();
  const Scene back = parse_scene(scene_to_toml(s), "roundtrip.toml", "");
  EXPECT_EQ(scene_to_json(back), scene_to_json(s));
  EXPECT_EQ(*back.time.dt, 0.1 + 0.2);
}

// ---- validate_scene -------------------------------------------------------------------------

Scene code_built_scene() {
  Scene s;
  s.source = "case.cpp";
  s.lattice.l0 = 0.1;
  s.domain = {0.0, 4.0, 0.0, 2.0, false};
  s.time.duration = 1.0;
  s.materials.push_back({"soil", "linear_elastic", 1e7, 0.3, 1800.0});
  s.bodies.push_back({"layer", "soil", 0.0, 4.0, 0.0, 1.0});
  WallSpec wall;
  wall.name = "base";
  wall.material = "soil";
  wall.x_min = 0.0;
  wall.x_max = 4.0;
  wall.y_min = -0.2;
  wall.y_max = 0.0;
  wall.motion.type = MotionType::kTable;
  wall.motion.table = {{0.0, 0.0}, {1.0, 1.0}};
  s.walls.push_back(wall);
  return s;
}

::testing::AssertionResult invalid(const Scene& s, const std::string& key,
                                   std::initializer_list<std::string> fragments) {
  return throws_input_error([&] { validate_scene(s); }, "case.cpp", 0, key, fragments);
}

TEST(SceneValidate, AcceptsValidScenes) {
  EXPECT_NO_THROW(validate_scene(code_built_scene()));
  EXPECT_NO_THROW(validate_scene(load_scene(data_dir() / "scene_full.toml")));
  EXPECT_NO_THROW(validate_scene(parse(std::string(kBase))));
}

TEST(SceneValidate, UsesTheDeclaredRanges) {
  Scene s = code_built_scene();
  s.materials[0].poisson_ratio = 0.5;
  EXPECT_TRUE(invalid(s, "materials[0].nu", {"out of range", "expected in (-1, 0.5)"}));
  s = code_built_scene();
  s.materials[0].density = -1.0;
  EXPECT_TRUE(invalid(s, "materials[0].density", {"negative density"}));
  s = code_built_scene();
  s.time.dt = 0.0;
  EXPECT_TRUE(invalid(s, "time.dt", {"> 0"}));
  s = code_built_scene();
  s.lattice.re_ratio = 0.5;
  EXPECT_TRUE(invalid(s, "lattice.re_ratio", {"in [1, 4]"}));
  s = code_built_scene();
  s.damping.f2 = 0.5;
  EXPECT_TRUE(invalid(s, "damping.f2", {"> f1 (= 1)"}));
  s = code_built_scene();
  s.bodies[0].y_max = -1.0;
  EXPECT_TRUE(invalid(s, "bodies[0].y_max", {"> y_min (= 0)"}));
  s = code_built_scene();
  s.domain.x_max = s.domain.x_min;
  EXPECT_TRUE(invalid(s, "domain.x_max", {"> x_min (= 0)"}));
  s = code_built_scene();
  s.geostatic.max_steps = 0;
  EXPECT_TRUE(invalid(s, "geostatic.max_steps", {">= 1"}));
  s = code_built_scene();
  s.lattice.l0 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(invalid(s, "lattice.l0", {"finite"}));
  s = code_built_scene();
  s.walls[0].motion.type = MotionType::kSweep;
  s.walls[0].motion.frequency = 1.0;
  s.walls[0].motion.f_end = 2.0;
  EXPECT_TRUE(invalid(s, "walls[0].motion.duration", {"> 0", "for type = \"sweep\""}));
  s.walls[0].motion.duration = 1.0;
  s.walls[0].motion.direction = {0.0, 0.0};
  EXPECT_TRUE(invalid(s, "walls[0].motion.direction", {"non-zero"}));
}

TEST(SceneValidate, ChecksReferencesNamesAndCounts) {
  Scene s = code_built_scene();
  s.bodies[0].material = "rock";
  EXPECT_TRUE(invalid(s, "bodies[0].material", {"\"rock\"", "defined names: \"soil\""}));
  s = code_built_scene();
  s.damping.reference_wall = "roof";
  EXPECT_TRUE(invalid(s, "damping.reference_wall", {"\"roof\"", "\"base\""}));
  s = code_built_scene();
  s.materials.push_back(s.materials[0]);
  EXPECT_TRUE(invalid(s, "materials[1].name", {"duplicate name \"soil\""}));
  s = code_built_scene();
  s.bodies.clear();
  EXPECT_TRUE(invalid(s, "bodies", {"at least 1"}));
  s = code_built_scene();
  s.materials[0].name.clear();
  EXPECT_TRUE(invalid(s, "bodies[0].material", {"not the name"}));
  s = code_built_scene();
  s.format_version = 2;
  EXPECT_TRUE(invalid(s, "format_version", {"exactly 1"}));
  s = code_built_scene();
  s.walls.push_back(s.walls[0]);
  s.walls[1].name = "top";
  s.damping.ratio = 0.05;
  EXPECT_TRUE(invalid(s, "damping.reference_wall", {"must name a wall"}));
}

TEST(SceneValidate, ChecksTableRows) {
  Scene s = code_built_scene();
  s.walls[0].motion.table = {{0.0, 0.0}};
  EXPECT_TRUE(invalid(s, "walls[0].motion.table", {"at least 2 rows"}));
  s.walls[0].motion.table = {{0.0, 0.0}, {1.0, 0.0}, {0.5, 1.0}};
  EXPECT_TRUE(invalid(s, "walls[0].motion.table[2]", {"not strictly increasing"}));
}

// ---- Schema documentation -----------------------------------------------------------------------

TEST(SceneSchema, TextListsSectionsKeysAndRanges) {
  const std::string text = scene_schema_text();
  for (const char* fragment : {"[lattice]", "[[materials]]", "[walls.motion]", "re_ratio",
                               "in (-1, 0.5)", "kg/m3", "required", "\"auto\"",
                               "sweep: amplitude, frequency (required), f_end (required), "
                               "duration (required, > 0)"}) {
    EXPECT_NE(text.find(fragment), std::string::npos) << fragment << "\n" << text;
  }
}

TEST(SceneSchema, JsonIsMachineReadable) {
  const nlohmann::json j = scene_schema_json();
  EXPECT_EQ(j["format_version"], 1);
  const auto find = [](const nlohmann::json& keys, const std::string& name) {
    for (const auto& k : keys) {
      if (k["key"] == name) return k;
    }
    return nlohmann::json();
  };
  const nlohmann::json materials = find(j["keys"], "materials");
  EXPECT_EQ(materials["type"], "table_array");
  EXPECT_EQ(materials["min_items"], 1);
  const nlohmann::json nu = find(materials["section"]["keys"], "nu");
  EXPECT_EQ(nu["type"], "float");
  EXPECT_EQ(nu["required"], true);
  EXPECT_EQ(nu["range"]["min"]["value"], -1.0);
  EXPECT_EQ(nu["range"]["min"]["open"], true);
  EXPECT_EQ(nu["range"]["max"]["value"], 0.5);
  const nlohmann::json lattice = find(j["keys"], "lattice");
  const nlohmann::json re = find(lattice["section"]["keys"], "re_ratio");
  EXPECT_EQ(re["default"], 2.9);
  EXPECT_EQ(re["unit"], "-");
  const nlohmann::json walls = find(j["keys"], "walls");
  const nlohmann::json motion = find(walls["section"]["keys"], "motion");
  EXPECT_EQ(motion["section"]["discriminator"], "type");
  EXPECT_EQ(motion["section"]["variants"].size(), 7u);
}

TEST(SceneSchema, MarkdownDocIsUpToDate) {
  const fs::path doc = source_dir() / "docs" / "scene-format.md";
  const std::string expected = scene_schema_markdown();
  if (const char* update = std::getenv("EMBANK_UPDATE_DOCS"); update && *update) {
    std::ofstream(doc, std::ios::binary) << expected;
  }
  std::ifstream in(doc, std::ios::binary);
  ASSERT_TRUE(in) << doc << " is missing; regenerate it with `embank scene schema --markdown > "
                  << doc.string() << "` or EMBANK_UPDATE_DOCS=1 core_tests";
  std::ostringstream actual;
  actual << in.rdbuf();
  EXPECT_EQ(actual.str(), expected)
      << doc << " is stale; regenerate it with `embank scene schema --markdown > " << doc.string()
      << "` or EMBANK_UPDATE_DOCS=1 core_tests --gtest_filter=SceneSchema.*";
  EXPECT_NE(expected.find("generated by `embank scene schema --markdown`"), std::string::npos);
  EXPECT_NE(expected.find("| `nu` | float | required | in (-1, 0.5) | - |"), std::string::npos)
      << expected;
}

// ---- [[stages]] and the record / synthetic motions ------------------------------------------

TEST(SceneStages, WithoutStagesTheGeostaticAndTimeTablesGiveTheStages) {
  const Scene s = parse(std::string(kBase));
  ASSERT_TRUE(s.stages.empty());
  const auto st = s.run_stages();
  ASSERT_EQ(st.size(), 2u);
  EXPECT_EQ(st[0].type, StageType::kGeostatic);
  EXPECT_EQ(st[0].name, "geostatic");
  EXPECT_EQ(st[0].max_steps, 1000);
  EXPECT_EQ(st[1].type, StageType::kDynamic);
  EXPECT_DOUBLE_EQ(st[1].duration, 1.0);
  const Scene no_geo = parse(replace_line("enabled = true", "enabled = false").text);
  ASSERT_EQ(no_geo.run_stages().size(), 1u);
  EXPECT_EQ(no_geo.run_stages()[0].name, "dynamic");
}

TEST(SceneStages, StagesAreReadNamedAndRoundTrip) {
  std::string text = replace_line("enabled = true", "enabled = false").text;
  text = text.replace(text.find("duration = 1.0"), 14, "duration = 0.0");
  text += "[[stages]]\ntype = \"geostatic\"\nmax_steps = 50\n"
          "[[stages]]\ntype = \"dynamic\"\nduration = 2.5\n"
          "[[stages]]\ntype = \"settle\"\nduration = 3.0\nvelocity_tolerance = 0.01\n"
          "[[stages]]\ntype = \"dynamic\"\nduration = 1.0\n";
  const Scene s = parse(text);
  ASSERT_EQ(s.stages.size(), 4u);
  EXPECT_EQ(s.stages[0].max_steps, 50);
  EXPECT_EQ(s.stages[2].type, StageType::kSettle);
  EXPECT_DOUBLE_EQ(s.stages[2].velocity_tolerance, 0.01);
  EXPECT_EQ(s.stages[3].name, "dynamic_2");
  EXPECT_EQ(s.run_stages().size(), 4u);
  const Scene back = parse(scene_to_toml(s));
  EXPECT_EQ(scene_to_json(back), scene_to_json(s));
}

TEST(SceneStages, StagesExcludeTheSugarKeysAndNeedTheirKeys) {
  // [geostatic] enabled together with [[stages]].
  EXPECT_TRUE(text_fails(with_tail("[[stages]]\ntype = \"dynamic\"\nduration = 1.0\n"), 27,
                         "geostatic.enabled", {"must be false with [[stages]]"}));
  std::string no_geo = replace_line("enabled = true", "enabled = false").text;
  EXPECT_TRUE(text_fails(no_geo + "[[stages]]\ntype = \"dynamic\"\nduration = 1.0\n", 18,
                         "time.duration", {"must be 0"}));
  no_geo = no_geo.replace(no_geo.find("duration = 1.0"), 14, "duration = 0.0");
  const int first = static_cast<int>(base_lines().size()) + 1;
  EXPECT_TRUE(text_fails(no_geo + "[[stages]]\ntype = \"dynamic\"\n", first, "stages[0].duration",
                         {"missing required key"}));
  EXPECT_TRUE(text_fails(no_geo + "[[stages]]\ntype = \"dynamic\"\nduration = 1.0\nmax_steps = 3\n",
                         first + 3, "stages[0].max_steps", {"does not apply"}));
}

TEST(SceneMotionRecord, RecordAndSyntheticKeysAreReadWithDefaults) {
  const Edited e = replace_line(
      "motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
      "motion = { type = \"synthetic\", pga_g = 0.3, duration = 10.0, seed = 7 }");
  const Scene s = parse(e.text);
  const MotionSpec& m = s.walls[0].motion;
  EXPECT_EQ(m.type, MotionType::kSynthetic);
  EXPECT_DOUBLE_EQ(m.pga_g, 0.3);
  EXPECT_DOUBLE_EQ(m.duration, 10.0);
  EXPECT_EQ(m.seed, 7);
  EXPECT_DOUBLE_EQ(m.ground_frequency, 2.5);
  EXPECT_EQ(scene_to_json(parse(scene_to_toml(s))), scene_to_json(s));

  const Edited r = replace_line(
      "motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
      "motion = { type = \"record\", file = \"ground_motion.csv\", unit = \"g\", pga_g = 0.2 }");
  const Scene sr = parse(r.text);
  const MotionSpec& mr = sr.walls[0].motion;
  EXPECT_EQ(mr.type, MotionType::kRecord);
  EXPECT_TRUE(mr.file.is_absolute());
  EXPECT_EQ(mr.unit, "g");
  EXPECT_EQ(mr.format, "auto");
  EXPECT_EQ(mr.processing, "baseline:1 taper:0.05 bandpass:0.1:25");
  EXPECT_FALSE(mr.allow_drift);
  EXPECT_TRUE(mr.table.empty());  // read by seismic::resolve_motions before the solver is built
  EXPECT_EQ(scene_to_json(parse(scene_to_toml(sr))), scene_to_json(sr));
}

TEST(SceneMotionRecord, MissingRecordFileAndSyntheticWithoutPgaAreErrors) {
  EXPECT_TRUE(edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                         "motion = { type = \"record\", file = \"no_such_record.AT2\" }",
                         "walls[0].motion.file", {"record file not found", "no_such_record.AT2"}));
  EXPECT_TRUE(edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                         "motion = { type = \"synthetic\", duration = 10.0 }", "walls[0].motion.pga_g",
                         {"missing required key"}));
  EXPECT_TRUE(edit_fails("motion = { type = \"ricker\", amplitude = 2.0, frequency = 5.0, t0 = 0.3 }",
                         "motion = { type = \"record\", file = \"ground_motion.csv\", amplitude = 1 }",
                         "walls[0].motion.amplitude", {"does not apply"}));
}

// ---- Struct defaults are the schema's defaults ----------------------------------------------

// Each key is declared once, with its default, in the schema, and bound to a struct member
// whose own initialiser is the default of a Scene built in code. A scene written with only
// its required keys and the same scene built in code must give the same resolved tree: every
// default of the schema equals its member's initialiser, in every table and variant.
TEST(SceneDefaults, StructDefaultsEqualTheSchemaDefaults) {
  const Scene parsed = parse(R"(
format_version = 1
lattice = { l0 = 0.2 }
domain = { x_min = 0, x_max = 4, y_min = -1, y_max = 2 }
[[materials]]
name = "clay"
E = 3e6
nu = 0.45
density = 1600
[[materials]]
name = "sand"
model = "drucker_prager"
E = 5e7
nu = 0.3
density = 1900
[[bodies]]
name = "b"
material = "clay"
x_min = 0
x_max = 4
y_min = 0
y_max = 1
[[walls]]
name = "w_fixed"
material = "sand"
x_min = 0
x_max = 1
y_min = -1
y_max = 0
[[walls]]
name = "w_ricker"
material = "sand"
x_min = 1
x_max = 2
y_min = -1
y_max = 0
motion = { type = "ricker", frequency = 2 }
[[walls]]
name = "w_sine"
material = "sand"
x_min = 2
x_max = 3
y_min = -1
y_max = 0
motion = { type = "sine", frequency = 2 }
[[walls]]
name = "w_sweep"
material = "sand"
x_min = 3
x_max = 4
y_min = -1
y_max = -0.5
motion = { type = "sweep", frequency = 1, f_end = 5, duration = 2 }
[[walls]]
name = "w_record"
material = "sand"
x_min = 3
x_max = 4
y_min = -0.5
y_max = 0
motion = { type = "record", file = "ground_motion.csv" }
[[walls]]
name = "w_synthetic"
material = "sand"
x_min = 0
x_max = 4
y_min = 1.5
y_max = 2
motion = { type = "synthetic", pga_g = 0.3, duration = 5 }
[[monitors]]
name = "m"
x = 1
y = 0.5
[[stages]]
type = "geostatic"
[[stages]]
type = "dynamic"
duration = 3
[[stages]]
type = "settle"
duration = 2
[criteria]
monitors = [{ name = "m", total = 0.1 }]
)");
  Scene code;
  code.lattice.l0 = 0.2;
  code.domain = {0.0, 4.0, -1.0, 2.0, false};
  MaterialSpec clay;
  clay.name = "clay";
  clay.youngs_modulus = 3e6;
  clay.poisson_ratio = 0.45;
  clay.density = 1600.0;
  MaterialSpec sand;
  sand.name = "sand";
  sand.model = "drucker_prager";
  sand.youngs_modulus = 5e7;
  sand.poisson_ratio = 0.3;
  sand.density = 1900.0;
  code.materials = {clay, sand};
  BodySpec b;
  b.name = "b";
  b.material = "clay";
  b.x_max = 4.0;
  b.y_max = 1.0;
  code.bodies = {b};
  const auto wall = [&code](const std::string& name, double x0, double x1, double y0,
                            double y1) -> MotionSpec& {
    WallSpec& w = code.walls.emplace_back();
    w.name = name;
    w.material = "sand";
    w.x_min = x0;
    w.x_max = x1;
    w.y_min = y0;
    w.y_max = y1;
    return w.motion;
  };
  wall("w_fixed", 0, 1, -1, 0);
  MotionSpec& ricker = wall("w_ricker", 1, 2, -1, 0);
  ricker.type = MotionType::kRicker;
  ricker.frequency = 2.0;
  MotionSpec& sine = wall("w_sine", 2, 3, -1, 0);
  sine.type = MotionType::kSine;
  sine.frequency = 2.0;
  MotionSpec& sweep = wall("w_sweep", 3, 4, -1, -0.5);
  sweep.type = MotionType::kSweep;
  sweep.frequency = 1.0;
  sweep.f_end = 5.0;
  sweep.duration = 2.0;
  MotionSpec& record = wall("w_record", 3, 4, -0.5, 0);
  record.type = MotionType::kRecord;
  record.file = parsed.walls[4].motion.file;  // made absolute by the parser
  MotionSpec& synthetic = wall("w_synthetic", 0, 4, 1.5, 2);
  synthetic.type = MotionType::kSynthetic;
  synthetic.pga_g = 0.3;
  synthetic.duration = 5.0;
  MonitorSpec m;
  m.name = "m";
  m.position = {1.0, 0.5};
  code.monitors = {m};
  StageSpec geostatic;
  geostatic.type = StageType::kGeostatic;
  StageSpec dynamic;
  dynamic.duration = 3.0;
  StageSpec settle;
  settle.type = StageType::kSettle;
  settle.duration = 2.0;
  code.stages = {geostatic, dynamic, settle};
  code.criteria.monitors = {{"m", 0.1}};
  EXPECT_EQ(scene_to_json(parsed), scene_to_json(code));

  // The section and file sources, with their base, sides, berms, layers and zones.
  const Scene section = parse(R"(
format_version = 1
lattice = { l0 = 0.5 }
domain = { x_min = -20, x_max = 20, y_min = -5, y_max = 8 }
[[materials]]
name = "clay"
E = 3e6
nu = 0.45
density = 1600
[geometry]
source = "section"
[geometry.section]
crest_width = 4
height = 3
slope_left = 2
slope_right = 2
material = "clay"
berms = [{ height = 1.5, width = 1 }]
foundation = [{ name = "found", material = "clay", thickness = 2 }]
)");
  Scene code_section;
  code_section.lattice.l0 = 0.5;
  code_section.domain = {-20.0, 20.0, -5.0, 8.0, false};
  code_section.materials = {clay};
  GeometrySpec& g = code_section.geometry;
  g.source = GeometrySource::kSection;
  g.section.crest_width = 4.0;
  g.section.height = 3.0;
  g.section.slope_left = 2.0;
  g.section.slope_right = 2.0;
  g.section.material = "clay";
  BermSpec berm;
  berm.height = 1.5;
  berm.width = 1.0;
  g.section.berms = {berm};
  LayerSpec layer;
  layer.name = "found";
  layer.material = "clay";
  layer.thickness = 2.0;
  g.section.foundation = {layer};
  EXPECT_EQ(scene_to_json(section), scene_to_json(code_section));
}

// ---- [water] ---------------------------------------------------------------------------------

TEST(SceneWater, PhreaticWaterAndWetMaterialKeysAreRead) {
  const Scene s = parse(with_tail(R"([water]
model = "phreatic"
river_side = "right"
river_level = 1.5
slope_correction = true
[[water.phreatic_line]]
x = 0.0
y = 1.5
[[water.phreatic_line]]
x = 10.0
y = 0.5
)"));
  EXPECT_EQ(s.water.model, PorePressureModel::kPhreatic);
  EXPECT_EQ(s.water.river_side, RiverSide::kRight);
  ASSERT_TRUE(s.water.river_level.has_value());
  EXPECT_DOUBLE_EQ(*s.water.river_level, 1.5);
  EXPECT_FALSE(s.water.land_level.has_value());
  ASSERT_EQ(s.water.phreatic_line.size(), 2u);
  EXPECT_DOUBLE_EQ(s.water.phreatic_line[1].y, 0.5);
  EXPECT_TRUE(s.water.slope_correction);
  EXPECT_DOUBLE_EQ(s.water.density, 1000.0);
  // The river is on the right of divide_x = 0: x = 5 is the river side.
  EXPECT_EQ(s.water.level_at(5.0), s.water.river_level);
  EXPECT_FALSE(s.water.level_at(-5.0).has_value());
  // A dry material's wet density is its density.
  EXPECT_DOUBLE_EQ(s.materials[0].wet_density(), 1800.0);
  const Scene dry = parse(std::string(kBase));
  EXPECT_FALSE(dry.water.enabled());
}

TEST(SceneWater, BadWaterInputIsAnErrorNamingTheKey) {
  // One point is no line.
  EXPECT_TRUE(text_fails(with_tail("[water]\nmodel = \"phreatic\"\n[[water.phreatic_line]]\nx = 0.0\ny = 1.0\n"),
                         base_line_count() + 3, "water.phreatic_line", {"at least 2 points"}));
  // x must increase.
  EXPECT_TRUE(text_fails(with_tail("[water]\nmodel = \"phreatic\"\n[[water.phreatic_line]]\nx = 2.0\ny = 1.0\n"
                                   "[[water.phreatic_line]]\nx = 1.0\ny = 1.0\n"),
                         base_line_count() + 7, "water.phreatic_line[1].x", {"x increasing"}));
  // Seepage is solved on a section's mesh.
  EXPECT_TRUE(text_fails(with_tail("[water]\nmodel = \"seepage\"\nriver_level = 1.0\n"), base_line_count() + 2,
                         "water.model", {"needs [geometry]"}));
  // A key of another model.
  EXPECT_TRUE(text_fails(with_tail("[water]\nmodel = \"none\"\nriver_level = 1.0\n"), base_line_count() + 3,
                         "water.river_level", {"does not apply"}));
  // A stage's own water level needs the seepage model.
  const std::string staged = std::string(kBase) +
                             "[water]\nmodel = \"phreatic\"\n[[water.phreatic_line]]\nx = 0.0\ny = 1.0\n"
                             "[[water.phreatic_line]]\nx = 10.0\ny = 1.0\n[[stages]]\ntype = \"settle\"\n"
                             "duration = 1.0\nriver_level = 0.5\n";
  EXPECT_TRUE(throws_input_error([&] {
    std::string t = staged;
    t.replace(t.find("[geostatic]\nenabled = true"), 26, "[geostatic]\nenabled = false");
    t.replace(t.find("duration = 1.0\ndt"), 14, "duration = 0.0");
    parse(t);
  }, "test.toml", base_line_count() + 12, "stages[0].river_level", {"needs [water] model"}));
  // Dissipation without a liquefiable drucker_prager material: nothing would generate.
  EXPECT_TRUE(text_fails(with_tail("[water]\nmodel = \"phreatic\"\ndissipation = true\n[[water.phreatic_line]]\n"
                                   "x = 0.0\ny = 1.0\n[[water.phreatic_line]]\nx = 10.0\ny = 1.0\n"),
                         base_line_count() + 3, "water.dissipation", {"liquefiable"}));
  // A saturated density below the dry one.
  EXPECT_TRUE(edit_fails("density = 1800", "saturated_density = 1700\ndensity = 1800",
                         "materials[0].saturated_density", {"below the density"}));
  // Shear failure cuts bonds: not without cutting.
  EXPECT_TRUE(edit_fails("model = \"linear_elastic\"",
                         "failure_strain = 0.3\nmodel = \"drucker_prager\"\ncutting = false",
                         "materials[0].failure_strain", {"cutting = false"}));
}

}  // namespace
}  // namespace embank
