// CSV input and the calibration file: errors name file, line and column or key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "embank/calibration/calib_file.h"
#include "embank/calibration/csv.h"
#include "embank/core/error.h"

namespace embank::calibration {
namespace {

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "embank_calibration_test";
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

TEST(Csv, ReadsNamedColumnsInAnyOrder) {
  const auto p = write("ok.csv", "# direct shear\nspecimen,tau_pa,sigma_n_pa\n1, 25000, 50000\n\n2,40000,100000\n");
  const auto c = read_csv_columns(p, {"sigma_n_pa", "tau_pa"});
  ASSERT_EQ(c.rows(), 2u);
  EXPECT_EQ(c.column("sigma_n_pa")[1], 100000.0);
  EXPECT_EQ(c.column("tau_pa")[0], 25000.0);
  EXPECT_EQ(c.lines[1], 5);
}

TEST(Csv, MissingColumnNamesFileLineAndColumn) {
  const auto p = write("nocol.csv", "sigma_n_kpa,tau_kpa\n50,25\n");
  try {
    read_csv_columns(p, {"sigma_n_pa", "tau_pa"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_EQ(e.line(), 1);
    EXPECT_EQ(e.key(), "sigma_n_pa");
    EXPECT_NE(std::string(e.what()).find("sigma_n_kpa"), std::string::npos);
  }
}

TEST(Csv, BadNumberNamesLineAndColumn) {
  const auto p = write("bad.csv", "sigma_n_pa,tau_pa\n50000,25000\n100000,4e4x\n");
  try {
    read_csv_columns(p, {"sigma_n_pa", "tau_pa"});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "tau_pa");
    EXPECT_NE(std::string(e.what()).find("4e4x"), std::string::npos);
  }
}

TEST(Csv, ShortRowAndTooFewRows) {
  EXPECT_THROW(read_csv_columns(write("short.csv", "a_m,b_m\n1\n"), {"a_m"}), InputError);
  EXPECT_THROW(read_csv_columns(write("few.csv", "a_m,b_m\n1,2\n"), {"a_m"}, 3), InputError);
  EXPECT_THROW(read_csv_columns("/nonexistent/x.csv", {"a_m"}), InputError);
}

TEST(CalibFile, StrengthEndToEnd) {
  write("shear.csv", "sigma_n_pa,tau_pa\n50000,38867.5\n100000,67735\n200000,125470\n400000,240940\n");
  const auto f = write("strength.toml",
                       "format_version = 1\nkind = \"strength\"\n[strength]\ndata = \"shear.csv\"\nloss = \"none\"\n");
  const auto j = run_calibration_file(f);
  EXPECT_NEAR(j["parameters"]["c_pa"].get<double>(), 10e3, 1.0);
  EXPECT_NEAR(j["parameters"]["phi_deg"].get<double>(), 30.0, 1e-3);
  EXPECT_TRUE(j.contains("std_error"));
  EXPECT_TRUE(j["drucker_prager"].contains("alpha"));
  EXPECT_EQ(j["simulations"], 0);
}

TEST(CalibFile, UnknownKeyIsRejectedWithItsLine) {
  const auto f = write("unknown.toml",
                       "format_version = 1\nkind = \"strength\"\n[strength]\ndata = \"shear.csv\"\nlos = \"none\"\n");
  try {
    run_calibration_file(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 5);
    EXPECT_NE(e.key().find("los"), std::string::npos);
  }
}

TEST(CalibFile, DataErrorsNameTheDataFile) {
  write("bad_shear.csv", "sigma_n_pa,tau_pa\n50000,1\n");
  const auto f = write("bad.toml", "format_version = 1\nkind = \"strength\"\n[strength]\ndata = \"bad_shear.csv\"\n");
  try {
    run_calibration_file(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.file().find("bad_shear.csv"), std::string::npos);
  }
}

TEST(CalibFile, SystemKeysDoNotApplyToStrength) {
  const auto f = write("mixed.toml",
                       "format_version = 1\nkind = \"strength\"\n[strength]\ndata = \"shear.csv\"\n[system]\nthreads = 2\n");
  EXPECT_THROW(run_calibration_file(f), InputError);
}

TEST(CalibFile, SystemParameterOfAnElasticMaterialNamesTheKey) {
  const std::string scene = std::string(EMBANK_SOURCE_DIR) + "/tests/data/scenes/tiny.toml";
  const auto f = write("system_bad.toml", "format_version = 1\nkind = \"system\"\n[[parameters]]\nparameter = \"c\"\n"
                                          "material = \"soil\"\nstart = 1000.0\nlower = 0.0\nupper = 1e5\n"
                                          "[[runs]]\nname = \"a\"\nscene = \"" + scene + "\"\n"
                                          "[[observations]]\ntype = \"residual\"\nrun = \"a\"\nmonitor = \"top\"\n"
                                          "value = 0.0\n");
  try {
    run_calibration_file(f);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "parameters[0].material");
    EXPECT_EQ(e.file(), f.string());
    EXPECT_EQ(e.line(), 5);  // the material key
    EXPECT_NE(std::string(e.what()).find("drucker_prager"), std::string::npos);
  }
}

TEST(CalibFile, DocIsCurrent) {
  // docs/calibration.md ends with the generated format; regenerate the part from
  // "# Calibration file format" on with `build/bin/embank calibrate --schema-markdown`.
  std::ifstream in(std::filesystem::path(EMBANK_SOURCE_DIR) / "docs" / "calibration.md");
  ASSERT_TRUE(in) << "docs/calibration.md not found";
  std::stringstream buf;
  buf << in.rdbuf();
  EXPECT_NE(buf.str().find(calibration_schema_markdown()), std::string::npos)
      << "docs/calibration.md is stale: replace its '# Calibration file format' part by the output of "
         "`build/bin/embank calibrate --schema-markdown`";
}

}  // namespace
}  // namespace embank::calibration
