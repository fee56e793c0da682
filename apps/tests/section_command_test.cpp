// `embank section` (section_command.h): the files it writes and the report it returns,
// on the example scenes.

#include "section_command.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "embank/core/scene.h"

namespace embank::app {
namespace {

namespace fs = std::filesystem;

fs::path scenes() { return fs::path(EMBANK_SOURCE_DIR) / "scenes"; }

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/embank_section_test_XXXXXX";
    dir_ = mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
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

/// scenes/levee/levee.toml at the analysis resolution l0 = 0.25 m (as in its README).
std::string levee_text() {
  std::string text = read(scenes() / "levee" / "levee.toml");
  const auto at = text.find("\nl0 = ");
  EXPECT_NE(at, std::string::npos);
  const auto end = text.find('\n', at + 1);
  return text.replace(at, end - at, "\nl0 = 0.25");
}

TEST(SectionCommand, WritesTheLatticeAndReports) {
  const TempDir tmp;
  SectionOptions opt;
  opt.out_dir = tmp.path() / "out";
  const nlohmann::json j =
      section_command(load_scene(scenes() / "gl1999_slope" / "gl1999_slope.toml"), opt);
  EXPECT_EQ(j["source"], "section");
  EXPECT_EQ(j["l0"], 0.5);
  EXPECT_EQ(j["zones"]["slope"]["particles"], 1019);
  EXPECT_DOUBLE_EQ(j["zones"]["slope"]["area_m2"].get<double>(), 220.0);
  EXPECT_LT(std::abs(j["zones"]["slope"]["area_error"].get<double>()), 0.01);
  EXPECT_EQ(j["walls"]["base"]["particles"], 199);  // 3 rows under 32 m, and the corner
  EXPECT_EQ(j["walls"]["left"]["particles"], 58);
  EXPECT_EQ(j["monitors"].size(), 5u);
  EXPECT_LT(j["monitors"]["crest_center"]["snap_distance_m"].get<double>(), 0.5);
  EXPECT_EQ(j["particles"], 1019 + 199 + 58);
  for (const char* f : {"section.h5", "section.xdmf", "section.geo_unrolled", "section.msh"}) {
    EXPECT_GT(fs::file_size(opt.out_dir / f), 0u) << f;
  }
  EXPECT_NE(read(opt.out_dir / "section.xdmf").find("section.h5"), std::string::npos);
  EXPECT_TRUE(j["warnings"].empty());
  const std::string text = section_text(j);
  EXPECT_NE(text.find("slope"), std::string::npos) << text;
  EXPECT_NE(text.find("1019 particles"), std::string::npos) << text;
  EXPECT_NE(text.find("crest_center"), std::string::npos) << text;
}

TEST(SectionCommand, WarnsAboutZonesOffByMoreThanOnePercent) {
  // A 4 m foundation at l0 = 0.25 holds 18 rows (18.48 in exact arithmetic): -2.6 %; the
  // embankment above gains what the foundation loses at their interface.
  const TempDir tmp;
  const std::string text =
      replaced(levee_text(), "thickness = 5.0", "thickness = 4.0");
  SectionOptions opt;
  opt.out_dir = tmp.path() / "out";
  opt.write_model = false;
  const nlohmann::json j = section_command(parse_scene(text, "t.toml", scenes() / "levee"), opt);
  ASSERT_EQ(j["warnings"].size(), 2u);
  EXPECT_NE(j["warnings"][1].get<std::string>().find("zone \"foundation\": area error -2.57 %"),
            std::string::npos)
      << j["warnings"][1];
  EXPECT_NE(j["warnings"][0].get<std::string>().find("zone \"embankment\": area error +"),
            std::string::npos)
      << j["warnings"][0];
  EXPECT_NE(section_text(j).find("warning: zone \"foundation\""), std::string::npos);
  EXPECT_TRUE(j["model_files"].empty());
  EXPECT_FALSE(fs::exists(opt.out_dir / "section.msh"));
}

}  // namespace
}  // namespace embank::app
