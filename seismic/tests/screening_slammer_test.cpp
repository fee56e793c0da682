// The sliding blocks against published USGS SLAMMER v1.1 results on SLAMMER's own record
// suite (seismic/tests/data/screening/slammer_v1_1_reference.csv, with its provenance and
// the conventions that reproduce it). Needs $EMBANK_SHARED/data/records/slammer18/ (default
// ../shared); skips with a message where it is absent.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "embank/seismic/io.h"
#include "embank/seismic/newmark.h"

namespace embank::seismic {
namespace {

namespace fs = std::filesystem;

fs::path shared_dir() {
  if (const char* env = std::getenv("EMBANK_SHARED"); env && *env) return env;
  return fs::path(EMBANK_SOURCE_DIR) / ".." / "shared";
}

fs::path records_dir() { return shared_dir() / "data" / "records" / "slammer18"; }

struct Case {
  int line = 0;
  std::map<std::string, std::string> v;
  double num(const std::string& k) const { return std::stod(v.at(k)); }
};

std::vector<Case> reference_cases() {
  const fs::path file = fs::path(EMBANK_SOURCE_DIR) / "seismic" / "tests" / "data" / "screening" /
                        "slammer_v1_1_reference.csv";
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::vector<std::string> header;
  std::vector<Case> cases;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (line.back() == ',') cells.emplace_back();
    if (header.empty()) {
      header = cells;
      continue;
    }
    Case c;
    c.line = n;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) c.v[header[i]] = cells[i];
    cases.push_back(c);
  }
  return cases;
}

const Record& record(const std::string& name) {
  static std::map<std::string, Record> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    ReadOptions opt;
    opt.unit = AccelUnit::kG;  // SLAMMER's CSVs: time [s], acceleration [g]
    it = cache.emplace(name, read_record(records_dir() / (name + ".csv"), opt)).first;
  }
  return it->second;
}

/// SLAMMER scales with the PGA of its record database, stored in g to 3 decimals.
double slammer_scale(const Record& rec, double target_pga_g) {
  double peak = 0.0;
  for (double a : rec.accel) peak = std::max(peak, std::abs(a));
  const double pga_3dp = std::round(peak / kStandardGravity * 1000.0) / 1000.0;
  return target_pga_g / pga_3dp;
}

// The published values have 5 decimals: agreement to half a unit of the last one (cm)
// plus 1e-4 relative for the largest displacements.
void expect_published(double got, double published, const std::string& what, const Case& c) {
  EXPECT_NEAR(got, published, 0.6e-5 + 1e-4 * std::abs(published))
      << what << " (reference line " << c.line << ", " << c.v.at("record") << " "
      << c.v.at("method") << ")";
}

class SlammerReference : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(records_dir())) {
      GTEST_SKIP() << "SLAMMER records not found at " << records_dir()
                   << " (set EMBANK_SHARED to the shared data folder)";
    }
  }
};

TEST_F(SlammerReference, RigidBlockMatchesSlammer) {
  int n = 0;
  for (const Case& c : reference_cases()) {
    if (c.v.at("method") != "rigid") continue;
    const Record& rec = record(c.v.at("record"));
    RigidBlockOptions o;
    o.scale = slammer_scale(rec, c.num("pga_g"));
    const auto d = rigid_block(rec.accel, rec.dt, YieldAcceleration(c.num("ky_g")), o);
    expect_published(d.normal_m * 100.0, c.num("normal_cm"), "normal", c);
    expect_published(d.inverse_m * 100.0, c.num("inverse_cm"), "inverse", c);
    ++n;
  }
  EXPECT_EQ(n, 17);
}

TEST_F(SlammerReference, FlexibleBlocksMatchSlammer) {
  int n = 0;
  for (const Case& c : reference_cases()) {
    const std::string method = c.v.at("method");
    if (method == "rigid") continue;
    const Record& rec = record(c.v.at("record"));
    FlexibleSlope s;
    s.height_m = c.num("height_m");
    s.vs_slope_mps = c.num("vs_slope_mps");
    s.vs_base_mps = c.num("vs_base_mps");
    s.damping = c.num("damping");
    if (c.v.at("eql") == "1") {
      s.model = SoilModel::kEquivalentLinear;
      s.ref_strain = c.num("ref_strain");
    }
    FlexibleOptions o;
    o.scale = slammer_scale(rec, c.num("pga_g"));
    const YieldAcceleration ky(c.num("ky_g"));
    const FlexibleResult r = method == "decoupled" ? decoupled_block(rec.accel, rec.dt, ky, s, o)
                                                   : coupled_block(rec.accel, rec.dt, ky, s, o);
    expect_published(r.displacement.normal_m * 100.0, c.num("normal_cm"), "normal", c);
    expect_published(r.displacement.inverse_m * 100.0, c.num("inverse_cm"), "inverse", c);
    expect_published(r.kmax_g, c.num("kmax_g"), "kmax", c);
    expect_published(r.beam.vs_mps, c.num("vs_final_mps"), "vs_final", c);
    expect_published(r.beam.damping, c.num("damping_final"), "damping_final", c);
    ++n;
  }
  EXPECT_EQ(n, 102);
}

}  // namespace
}  // namespace embank::seismic
