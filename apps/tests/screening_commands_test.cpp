// The `embank newmark` command functions (screening_commands.h): JSON shape, option errors,
// the empirical mode, and the batch CSV (parsing, relative paths, errors with line and
// column, one read per record).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "embank/core/error.h"
#include "embank/seismic/empirical.h"
#include "embank/seismic/newmark.h"
#include "embank/seismic/spectrum.h"
#include "screening_commands.h"

namespace embank::app {
namespace {

using namespace seismic;

namespace fs = std::filesystem;

Record sine_record(double amplitude_g, double f_hz, double seconds, double dt = 0.005) {
  Record r;
  r.dt = dt;
  const auto n = static_cast<std::size_t>(std::lround(seconds / dt));
  for (std::size_t k = 0; k < n; ++k) {
    r.accel.push_back(amplitude_g * kStandardGravity *
                      std::sin(2.0 * std::numbers::pi * f_hz * static_cast<double>(k) * dt));
  }
  r.meta.format = "synthetic";
  return r;
}

/// A loader that serves records built in code and counts the reads per path.
struct FakeLoader {
  std::map<std::string, Record> records;
  std::map<std::string, int> reads;
  Record operator()(const fs::path& p) {
    ++reads[p.string()];
    auto it = records.find(p.string());
    if (it == records.end()) throw InputError(p.string(), 0, "", "cannot open the file");
    Record r = it->second;
    r.meta.source = p;
    return r;
  }
};

std::string error_of(const std::function<void()>& f, std::string* key = nullptr,
                     int* line = nullptr, std::string* file = nullptr) {
  try {
    f();
  } catch (const InputError& e) {
    if (key) *key = e.key();
    if (line) *line = e.line();
    if (file) *file = e.file();
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return {};
}

TEST(NewmarkCommand, RigidJson) {
  const Record rec = sine_record(0.5, 1.0, 4.0);
  NewmarkCommandOptions o;
  o.ky_g = 0.2;
  const nlohmann::json j = newmark_analysis(rec, o);
  std::set<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.insert(k);
  EXPECT_EQ(keys, (std::set<std::string>{"method", "ky_g", "normal_cm", "inverse_cm", "kmax_g",
                                         "vs_final_mps", "damping_final"}));
  EXPECT_EQ(j["method"], "rigid");
  EXPECT_DOUBLE_EQ(j["ky_g"].get<double>(), 0.2);
  EXPECT_TRUE(j["kmax_g"].is_null());
  EXPECT_TRUE(j["vs_final_mps"].is_null());
  EXPECT_TRUE(j["damping_final"].is_null());
  const auto d = rigid_block(rec.accel, rec.dt, YieldAcceleration(0.2));
  EXPECT_DOUBLE_EQ(j["normal_cm"].get<double>(), d.normal_m * 100.0);
  EXPECT_DOUBLE_EQ(j["inverse_cm"].get<double>(), d.inverse_m * 100.0);
}

TEST(NewmarkCommand, ScalePgaAndFlexibleJson) {
  const Record rec = sine_record(0.5, 2.0, 4.0);
  NewmarkCommandOptions o;
  o.ky_g = 0.1;
  o.scale_pga_g = 0.3;
  o.method = "coupled";
  o.height_m = 20.0;
  o.vs_slope_mps = 250.0;
  o.vs_base_mps = 750.0;
  o.damping = 0.05;
  const nlohmann::json j = newmark_analysis(rec, o);
  FlexibleSlope s;
  s.height_m = 20.0;
  s.vs_slope_mps = 250.0;
  s.vs_base_mps = 750.0;
  s.damping = 0.05;
  FlexibleOptions fo;
  fo.scale = scale_to_pga(rec.accel, 0.3);
  const FlexibleResult r = coupled_block(rec.accel, rec.dt, YieldAcceleration(0.1), s, fo);
  EXPECT_EQ(j["method"], "coupled");
  EXPECT_DOUBLE_EQ(j["normal_cm"].get<double>(), r.displacement.normal_m * 100.0);
  EXPECT_DOUBLE_EQ(j["inverse_cm"].get<double>(), r.displacement.inverse_m * 100.0);
  EXPECT_DOUBLE_EQ(j["kmax_g"].get<double>(), r.kmax_g);
  EXPECT_DOUBLE_EQ(j["vs_final_mps"].get<double>(), 250.0);
  EXPECT_DOUBLE_EQ(j["damping_final"].get<double>(), 0.05 + radiation_damping(750.0, 250.0));
  o.eql = true;
  o.ref_strain = 1e-3;
  const nlohmann::json e = newmark_analysis(rec, o);
  EXPECT_LT(e["vs_final_mps"].get<double>(), 250.0);
}

TEST(NewmarkCommand, OptionErrorsNameTheOption) {
  const Record rec = sine_record(0.5, 1.0, 2.0);
  auto key_of = [&](NewmarkCommandOptions o) {
    std::string key;
    error_of([&] { newmark_analysis(rec, o); }, &key);
    return key;
  };
  NewmarkCommandOptions base;
  base.ky_g = 0.1;
  NewmarkCommandOptions o = base;
  o.ky_g = 0.0;
  EXPECT_EQ(key_of(o), "--ky");
  o = base;
  o.method = "sliding";
  EXPECT_EQ(key_of(o), "--method");
  o = base;
  o.height_m = 10.0;  // does not apply to rigid
  EXPECT_EQ(key_of(o), "--height");
  o = base;
  o.scale_pga_g = -1.0;
  EXPECT_EQ(key_of(o), "--scale-pga");
  o = base;
  o.method = "decoupled";
  o.height_m = 10.0;
  o.vs_slope_mps = 200.0;
  o.damping = 0.05;
  EXPECT_EQ(key_of(o), "--vs-base");
  o.vs_base_mps = 600.0;
  o.eql = true;
  EXPECT_EQ(key_of(o), "--ref-strain");
  o.ref_strain = 0.0;
  EXPECT_EQ(key_of(o), "--ref-strain");
  o.eql = false;
  o.ref_strain.reset();
  o.height_m = -1.0;
  EXPECT_EQ(key_of(o), "--height");
  Record vel = rec;
  vel.meta.quantity = Quantity::kVelocity;
  EXPECT_THROW(newmark_analysis(vel, base), InputError);
}

TEST(NewmarkCommand, EmpiricalJson) {
  // 1 Hz sine of 0.4 g: PGV = 2 A / w (velocity from rest oscillates between 0 and 2A/w).
  const Record rec = sine_record(0.4, 1.0, 10.0);
  NewmarkEmpiricalOptions o;
  o.ky_g = 0.1;
  nlohmann::json j = newmark_empirical_analysis(rec, o);
  EXPECT_NEAR(j["pga_g"].get<double>(), 0.4, 1e-6);
  const double pgv = 2.0 * 0.4 * kStandardGravity / (2.0 * std::numbers::pi) * 100.0;
  EXPECT_NEAR(j["pgv_cms"].get<double>(), pgv, 1e-3 * pgv);
  EXPECT_TRUE(j["models"].contains("AM88"));
  EXPECT_TRUE(j["models"].contains("J07"));
  EXPECT_TRUE(j["models"].contains("SR08"));
  EXPECT_FALSE(j["models"].contains("RS08"));
  EXPECT_FALSE(j["models"].contains("BT07"));
  EXPECT_FALSE(j.contains("sa_1p5ts_g"));
  EXPECT_NEAR(j["models"]["J07"]["d_cm"].get<double>(),
              jibson_2007(0.1, j["pga_g"].get<double>()).d_cm, 1e-12);
  EXPECT_TRUE(j["models"]["J07"].contains("sigma_log10"));

  o.magnitude = 7.0;
  o.ts_s = 0.2;
  j = newmark_empirical_analysis(rec, o);
  EXPECT_TRUE(j["models"].contains("RS08"));
  ASSERT_TRUE(j["models"].contains("BT07"));
  EXPECT_TRUE(j["models"]["BT07"].contains("p_zero"));
  SpectrumOptions so;
  so.periods = {0.3};
  const double sa = response_spectrum(rec, so).psa_mps2.front() / kStandardGravity;
  EXPECT_DOUBLE_EQ(j["sa_1p5ts_g"].get<double>(), sa);
  EXPECT_NEAR(j["models"]["BT07"]["d_cm"].get<double>(),
              bray_travasarou_2007(0.1, 0.2, sa, 7.0).d_cm, 1e-9);

  o.ts_s = 0.01;  // rigid: Sa(1.5 Ts) -> PGA
  j = newmark_empirical_analysis(rec, o);
  EXPECT_DOUBLE_EQ(j["sa_1p5ts_g"].get<double>(), j["pga_g"].get<double>());
  o.ts_s = -1.0;
  std::string key;
  error_of([&] { newmark_empirical_analysis(rec, o); }, &key);
  EXPECT_EQ(key, "--ts");
}

// ---- batch ------------------------------------------------------------------------------

class NewmarkBatch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("embank_screening_batch_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "records");
    loader_.records[(dir_ / "records" / "a.csv").string()] = sine_record(0.5, 1.0, 4.0);
    loader_.records[(dir_ / "records" / "b.csv").string()] = sine_record(0.3, 2.0, 4.0);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& text) {
    const fs::path p = dir_ / "cases.csv";
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  nlohmann::json run(const std::string& text) {
    return newmark_batch_command(write(text), std::ref(loader_));
  }

  /// The InputError of a batch: its line and key, and that it names the CSV.
  std::pair<int, std::string> error(const std::string& text) {
    std::string key, file;
    int line = -1;
    const fs::path p = write(text);
    error_of([&] { newmark_batch_command(p, std::ref(loader_)); }, &key, &line, &file);
    EXPECT_EQ(file, p.string());
    return {line, key};
  }

  static constexpr const char* kHeader =
      "file,method,ky,scale_pga,height,vs_slope,vs_base,damping,eql,ref_strain\n";
  fs::path dir_;
  FakeLoader loader_;
};

TEST_F(NewmarkBatch, RowsInOrderEachRecordReadOnce) {
  const std::string abs_b = (dir_ / "records" / "b.csv").string();
  const nlohmann::json j = run(std::string(kHeader) +
                               "# comment line\n"
                               "records/a.csv,rigid,0.1,,,,,,,\n"
                               "\n"
                               "records/a.csv,,0.2,0.4,,,,,0,\n"
                               "\"" +
                               abs_b +
                               "\",decoupled,0.1,,30,300,900,0.05,0,\n"
                               "records/../records/a.csv,coupled,0.1,0.3,30,300,900,-0.05,1,0.001\n"
                               " records/b.csv , rigid , 0.05 ,,,,,,,\n");
  const auto& r = j["results"];
  ASSERT_EQ(r.size(), 5u);
  EXPECT_EQ(r[0]["line"], 3);
  EXPECT_EQ(r[1]["line"], 5);
  EXPECT_EQ(r[2]["line"], 6);
  EXPECT_EQ(r[3]["line"], 7);
  EXPECT_EQ(r[4]["line"], 8);
  EXPECT_EQ(r[0]["file"], "records/a.csv");
  EXPECT_EQ(r[1]["method"], "rigid");
  EXPECT_EQ(r[2]["method"], "decoupled");
  EXPECT_EQ(r[3]["method"], "coupled");
  EXPECT_EQ(r[4]["file"], "records/b.csv");
  // Each distinct file read once, relative paths resolved against the CSV's folder.
  ASSERT_EQ(loader_.reads.size(), 2u);
  EXPECT_EQ(loader_.reads[(dir_ / "records" / "a.csv").string()], 1);
  EXPECT_EQ(loader_.reads[abs_b], 1);
  // Row results equal the single command's.
  NewmarkCommandOptions o;
  o.ky_g = 0.2;
  o.scale_pga_g = 0.4;
  const nlohmann::json single =
      newmark_analysis(loader_.records[(dir_ / "records" / "a.csv").string()], o);
  EXPECT_DOUBLE_EQ(r[1]["normal_cm"].get<double>(), single["normal_cm"].get<double>());
  EXPECT_DOUBLE_EQ(r[1]["inverse_cm"].get<double>(), single["inverse_cm"].get<double>());
  EXPECT_TRUE(r[1]["kmax_g"].is_null());
  EXPECT_FALSE(r[3]["kmax_g"].is_null());
  EXPECT_LT(r[3]["vs_final_mps"].get<double>(), 300.0);  // equivalent linear
}

TEST_F(NewmarkBatch, ByteOrderMarkAndCrlf) {
  const nlohmann::json j =
      run("\xEF\xBB\xBF"
          "file,method,ky,scale_pga,height,vs_slope,vs_base,damping,eql,ref_strain\r\n"
          "records/a.csv,rigid,0.1,,,,,,,\r\n");
  ASSERT_EQ(j["results"].size(), 1u);
  EXPECT_GT(j["results"][0]["normal_cm"].get<double>(), 0.0);
}

TEST_F(NewmarkBatch, EmptyBatchHasNoResults) { EXPECT_TRUE(run(kHeader)["results"].empty()); }

TEST_F(NewmarkBatch, ErrorsNameLineAndColumn) {
  const std::string h = kHeader;
  EXPECT_EQ(error("file,method,ky\nrecords/a.csv,rigid,0.1\n"),
            (std::pair<int, std::string>{1, ""}));
  EXPECT_EQ(error(""), (std::pair<int, std::string>{0, ""}));
  EXPECT_EQ(error(h + "records/a.csv,rigid,0.1,,,,,,,\nrecords/a.csv,rigid,abc,,,,,,,\n"),
            (std::pair<int, std::string>{3, "ky"}));
  EXPECT_EQ(error(h + "records/a.csv,rigid,,,,,,,,\n"), (std::pair<int, std::string>{2, "ky"}));
  EXPECT_EQ(error(h + "records/a.csv,rigid,0.1,,,,,,\n"), (std::pair<int, std::string>{2, ""}));
  EXPECT_EQ(error(h + "records/a.csv,rigid,0.1,,10,,,,,\n"),
            (std::pair<int, std::string>{2, "height"}));
  EXPECT_EQ(error(h + "records/a.csv,decoupled,0.1,,10,200,600,0.05,2,\n"),
            (std::pair<int, std::string>{2, "eql"}));
  EXPECT_EQ(error(h + "records/a.csv,decoupled,0.1,,10,200,,0.05,0,\n"),
            (std::pair<int, std::string>{2, "vs_base"}));
  EXPECT_EQ(error(h + "records/a.csv,decoupled,0.1,,10,200,600,0.05,1,\n"),
            (std::pair<int, std::string>{2, "ref_strain"}));
  EXPECT_EQ(error(h + "records/a.csv,decoupled,0.1,,-10,200,600,0.05,0,\n"),
            (std::pair<int, std::string>{2, "height"}));
  EXPECT_EQ(error(h + "records/a.csv,slide,0.1,,,,,,,\n"),
            (std::pair<int, std::string>{2, "method"}));
  EXPECT_EQ(error(h + "records/a.csv,rigid,0.1,-2,,,,,,\n"),
            (std::pair<int, std::string>{2, "scale_pga"}));
  EXPECT_EQ(error(h + "records/missing.csv,rigid,0.1,,,,,,,\n"),
            (std::pair<int, std::string>{2, "file"}));
  EXPECT_EQ(error(h + ",rigid,0.1,,,,,,,\n"), (std::pair<int, std::string>{2, "file"}));
  EXPECT_EQ(error(h + "\"records/a.csv,rigid,0.1,,,,,,,\n"), (std::pair<int, std::string>{2, ""}));
  // The message says where.
  const std::string msg = error_of([&] {
    newmark_batch_command(write(h + "records/a.csv,rigid,x,,,,,,,\n"), std::ref(loader_));
  });
  EXPECT_NE(msg.find("cases.csv:2: ky:"), std::string::npos) << msg;
}

TEST_F(NewmarkBatch, MissingBatchFile) {
  std::string file;
  error_of([&] { newmark_batch_command(dir_ / "nope.csv", std::ref(loader_)); }, nullptr, nullptr,
           &file);
  EXPECT_EQ(file, (dir_ / "nope.csv").string());
}

TEST(NewmarkBatchRealRecords, ReadsWithReadRecord) {
  const char* env = std::getenv("EMBANK_SHARED");
  const fs::path shared =
      env && *env ? fs::path(env) : fs::path(EMBANK_SOURCE_DIR) / ".." / "shared";
  const fs::path rec = shared / "data" / "records" / "slammer18" / "Kobe_1995_TAK-090.csv";
  if (!fs::exists(rec)) GTEST_SKIP() << "SLAMMER records not found at " << rec.parent_path();
  const fs::path dir = fs::path(::testing::TempDir()) / "embank_screening_batch_real";
  fs::create_directories(dir);
  const fs::path csv = dir / "cases.csv";
  std::ofstream(csv) << "file,method,ky,scale_pga,height,vs_slope,vs_base,damping,eql,ref_strain\n"
                     << rec.string() << ",rigid,0.15,0.2,,,,,,\n"
                     << rec.string() << ",decoupled,0.15,0.2,50,600,600,-0.05,0,\n";
  const nlohmann::json j = newmark_batch_command(csv);
  fs::remove_all(dir);
  ASSERT_EQ(j["results"].size(), 2u);
  // SLAMMER v1.1 gives 0.26598 / 0.24629 cm (rigid) and 7.14259 / 4.57498 cm (decoupled)
  // with its PGA rounded to 0.616 g; scaling by the exact PGA (0.6155 g) gives slightly more.
  EXPECT_NEAR(j["results"][0]["normal_cm"].get<double>(), 0.26598, 0.02);
  EXPECT_NEAR(j["results"][1]["normal_cm"].get<double>(), 7.14259, 0.2);
  EXPECT_NEAR(j["results"][1]["kmax_g"].get<double>(), 0.33869, 0.002);
}

}  // namespace
}  // namespace embank::app
