// The `embank record ...` command functions (record_commands.h): the JSON they return and
// the errors they raise, on files the tests write.

#include "record_commands.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "embank/core/error.h"

namespace embank::app {
namespace {

using namespace seismic;

namespace fs = std::filesystem;

class RecordCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("embank_record_commands_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // 4 s of a 2 Hz sine of 0.2 g amplitude at 0.01 s, as time-value CSV in g.
    std::ofstream out(dir_ / "sine.csv");
    out.precision(12);
    out << "# time [s], acceleration [g]\n";
    for (int k = 0; k <= 400; ++k) {
      const double t = 0.01 * k;
      out << t << "," << 0.2 * std::sin(2 * std::numbers::pi * 2.0 * t) << "\n";
    }
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string sine() const { return (dir_ / "sine.csv").string(); }
  fs::path dir_;
};

TEST_F(RecordCommands, Info) {
  RecordInfoOptions o;
  o.input.file = sine();
  const auto j = record_info(o);
  for (const char* key : {"format", "npts", "dt_s", "units", "pga_g", "pgv_cms", "pgd_cm",
                          "arias_mps", "d5_95_s", "cav_mps", "tm_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["format"], "csv");
  EXPECT_EQ(j["npts"], 401);
  EXPECT_DOUBLE_EQ(j["dt_s"].get<double>(), 0.01);
  EXPECT_EQ(j["units"], "g");
  // The peak sample: 2 Hz at 0.01 s peaks between samples, at 0.2 sin(0.48 pi).
  EXPECT_NEAR(j["pga_g"].get<double>(), 0.2 * std::sin(0.48 * std::numbers::pi), 1e-9);
  // PGV of A sin(wt) from rest: 2A/w [cm/s].
  EXPECT_NEAR(j["pgv_cms"].get<double>(), 2 * 0.2 * 980.665 / (4 * std::numbers::pi), 0.1);
  EXPECT_NEAR(j["arias_mps"].get<double>(),
              std::numbers::pi / (2 * 9.80665) * std::pow(0.2 * 9.80665, 2) * 2.0, 1e-6);
  EXPECT_FALSE(j.contains("station"));
  // Bad input: a unit that is not one.
  o.input.unit = "furlongs";
  EXPECT_THROW(record_info(o), InputError);
}

TEST_F(RecordCommands, Spectrum) {
  RecordSpectrumOptions o;
  o.input.file = sine();
  o.periods = {0.1, 0.5, 1.0};
  const auto j = record_spectrum(o);
  EXPECT_DOUBLE_EQ(j["damping"].get<double>(), 0.05);
  ASSERT_EQ(j["periods_s"].size(), 3u);
  for (const char* key : {"sd_cm", "psv_cms", "psa_g", "sa_g"}) ASSERT_EQ(j[key].size(), 3u) << key;
  // PSA = w^2 SD, with SD in cm and PSA in g.
  const double w = 2 * std::numbers::pi / 0.5;
  EXPECT_NEAR(j["psa_g"][1].get<double>(), w * w * j["sd_cm"][1].get<double>() / 980.665, 1e-12);
  // Resonance at 0.5 s amplifies the 2 Hz input.
  EXPECT_GT(j["sa_g"][1].get<double>(), 3 * j["sa_g"][2].get<double>());
  RecordSpectrumOptions f;
  f.input.file = sine();
  f.freqs = {2.0, 10.0};
  const auto jf = record_spectrum(f);
  EXPECT_DOUBLE_EQ(jf["periods_s"][0].get<double>(), 0.5);
  EXPECT_EQ(jf["freqs_hz"].size(), 2u);
  RecordSpectrumOptions d;
  d.input.file = sine();
  EXPECT_EQ(record_spectrum(d)["periods_s"].size(), 100u);
  f.periods = {1.0};
  EXPECT_THROW(record_spectrum(f), InputError);  // both
  d.damping = -1.0;
  EXPECT_THROW(record_spectrum(d), InputError);
}

TEST_F(RecordCommands, Process) {
  RecordProcessOptions o;
  o.input.file = sine();
  o.steps = {"baseline:1", "taper:0.05", "bandpass:0.2:20", "scale-pga:0.3"};
  o.output = (dir_ / "processed.csv").string();
  const auto j = record_process(o);
  EXPECT_TRUE(fs::exists(o.output));
  ASSERT_EQ(j["steps"].size(), 4u);
  EXPECT_EQ(j["steps"][2]["spec"], "bandpass:0.2:20");
  EXPECT_NE(j["steps"][2]["log"].get<std::string>().find("Butterworth"), std::string::npos);
  EXPECT_TRUE(j.contains("final_velocity_cms"));
  EXPECT_TRUE(j.contains("final_displacement_cm"));
  EXPECT_NEAR(j["info"]["pga_g"].get<double>(), 0.3, 1e-9);
  EXPECT_EQ(j["info"]["npts"], 401);
  // A bad step is reported before the file is read (this one does not exist).
  RecordProcessOptions bad;
  bad.input.file = (dir_ / "nothing.csv").string();
  bad.steps = {"bandpass:0.1"};
  bad.output = (dir_ / "x.csv").string();
  try {
    record_process(bad);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bandpass:0.1"), std::string::npos) << e.what();
  }
  bad.steps.clear();
  bad.output.clear();
  EXPECT_THROW(record_process(bad), InputError);  // no -o
}

TEST_F(RecordCommands, Synth) {
  RecordSynthOptions o;
  o.duration = 8.0;
  o.pga = 0.25;
  o.seed = 7;
  o.output = (dir_ / "synth.csv").string();
  const auto j = record_synth(o);
  EXPECT_NEAR(j["pga_g"].get<double>(), 0.25, 1e-9);
  EXPECT_EQ(j["npts"], 801);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["output"], o.output);
  const auto again = record_synth(o);
  EXPECT_EQ(again["arias_mps"], j["arias_mps"]);
  o.pga = 0.0;
  EXPECT_THROW(record_synth(o), InputError);
}

TEST(RecordCommandsLists, ParseNumberList) {
  EXPECT_EQ(parse_number_list("0.1,0.2, 0.5", "--periods"), (std::vector<double>{0.1, 0.2, 0.5}));
  EXPECT_EQ(parse_number_list("1 2", "--freqs"), (std::vector<double>{1.0, 2.0}));
  EXPECT_THROW(parse_number_list("0.1,abc", "--periods"), InputError);
  EXPECT_THROW(parse_number_list(" , ", "--periods"), InputError);
}

}  // namespace
}  // namespace embank::app
