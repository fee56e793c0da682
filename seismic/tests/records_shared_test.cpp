// The real records of $EMBANK_SHARED/data/records (default ../shared; see its SOURCES.md),
// read in place, never copied. Each test skips with a message when the folder is absent.
// NPTS is checked against an independent count of the values in the file.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/io.h"

namespace embank::seismic {
namespace {

namespace fs = std::filesystem;

fs::path records_dir() {
  const char* env = std::getenv("EMBANK_SHARED");
  const fs::path shared =
      env && *env ? fs::path(env) : fs::path(EMBANK_SOURCE_DIR) / ".." / "shared";
  return shared / "data" / "records";
}

#define REQUIRE_SHARED(path)                                                        \
  do {                                                                              \
    if (!fs::exists(path)) {                                                        \
      GTEST_SKIP() << "shared records not found at " << (path)                      \
                   << " (set EMBANK_SHARED to the shared folder to run this test)"; \
    }                                                                               \
  } while (0)

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<std::string> out;
  std::string s;
  while (std::getline(in, s)) {
    if (!s.empty() && s.back() == '\r') s.pop_back();
    out.push_back(s);
  }
  return out;
}

// Whitespace-separated tokens of lines [first, end).
std::size_t count_tokens(const std::vector<std::string>& lines, std::size_t first) {
  std::size_t n = 0;
  for (std::size_t i = first; i < lines.size(); ++i) {
    std::istringstream ss(lines[i]);
    std::string tok;
    while (ss >> tok) ++n;
  }
  return n;
}

void print(const fs::path& p, const Record& r) {
  std::printf("  %-40s %-9s npts %6zu dt %.4f s PGA %.4f g\n", p.filename().string().c_str(),
              r.meta.format.c_str(), r.size(), r.dt, pga(r) / kStandardGravity);
}

TEST(SharedRecords, PeerFiles) {
  const fs::path dir = records_dir() / "peer";
  REQUIRE_SHARED(dir);
  struct Want {
    const char* file;
    std::size_t npts;
    double dt;
    const char* component;
  };
  const Want want[] = {
      {"TAK000.AT2", 4096, 0.01, "000"},
      {"NIS090.AT2", 4096, 0.01, "090"},
      {"RSN8883_14383980_13849090.AT2", 16396, 0.005, "90"},
      {"RSN8883_14383980_13849360.AT2", 16396, 0.005, "360"},
  };
  for (const auto& w : want) {
    const fs::path p = dir / w.file;
    SCOPED_TRACE(w.file);
    ASSERT_TRUE(fs::exists(p));
    EXPECT_EQ(sniff_format(p), "peer-at2");
    const Record r = read_record(p);
    print(p, r);
    EXPECT_EQ(r.size(), w.npts);
    EXPECT_EQ(count_tokens(lines_of(p), 4), r.size());
    EXPECT_DOUBLE_EQ(r.dt, w.dt);
    EXPECT_EQ(r.meta.file_unit, AccelUnit::kG);
    EXPECT_EQ(r.meta.component, w.component);
    EXPECT_FALSE(r.meta.station.empty());
    const double p_g = pga(r) / kStandardGravity;
    EXPECT_GT(p_g, 0.05);
    EXPECT_LT(p_g, 2.0);
  }
}

TEST(SharedRecords, MiscFiles) {
  const fs::path dir = records_dir() / "misc";
  REQUIRE_SHARED(dir);
  // Two layouts of the same El Centro record: free text, an NPTS/DT line, 8 values a line.
  const Record a = read_record(dir / "elCentro_8F10.txt");
  const Record b = read_record(dir / "elCentro_5line.txt");
  print(dir / "elCentro_8F10.txt", a);
  print(dir / "elCentro_5line.txt", b);
  EXPECT_EQ(a.meta.format, "text");
  ASSERT_EQ(a.size(), 1559u);
  EXPECT_DOUBLE_EQ(a.dt, 0.02);
  EXPECT_EQ(a.meta.file_unit, AccelUnit::kG);
  EXPECT_EQ(count_tokens(lines_of(dir / "elCentro_8F10.txt"), 4), a.size());
  EXPECT_EQ(a.accel, b.accel);
  EXPECT_DOUBLE_EQ(b.dt, a.dt);

  // "npts dt" then time-value pairs; the file states no unit (g per SOURCES.md).
  const fs::path chichi = dir / "ChiChi_npts_dt.txt";
  EXPECT_THROW(read_record(chichi), InputError);
  ReadOptions g;
  g.unit = AccelUnit::kG;
  const Record c = read_record(chichi, g);
  print(chichi, c);
  EXPECT_EQ(c.size(), 11800u);
  EXPECT_EQ(lines_of(chichi).size() - 1, c.size());
  EXPECT_NEAR(c.dt, 0.005, 1e-12);

  // USGS SMC: the peak of the data equals the header's "pk acc" / "pk mtn" [cm/s2].
  struct Smc {
    const char* file;
    std::size_t npts;
    double dt;
    double header_peak_cms2;
  };
  for (const Smc& s :
       {Smc{"2516b_a.smc", 41200, 0.005, 39.1}, Smc{"A-CAT090.AT2.smc", 1646, 0.02, 41.36}}) {
    SCOPED_TRACE(s.file);
    const fs::path p = dir / s.file;
    EXPECT_EQ(sniff_format(p), "usgs-smc");
    const Record r = read_record(p);
    print(p, r);
    EXPECT_EQ(r.size(), s.npts);
    EXPECT_DOUBLE_EQ(r.dt, s.dt);
    EXPECT_EQ(r.meta.file_unit, AccelUnit::kGal);
    EXPECT_DOUBLE_EQ(r.meta.header_pga, s.header_peak_cms2);
    EXPECT_NEAR(pga(r) * 100.0, s.header_peak_cms2, 0.005 * s.header_peak_cms2);
  }
  const Record smc = read_record(dir / "2516b_a.smc");
  EXPECT_EQ(smc.meta.component, "360");
  EXPECT_NE(smc.meta.station.find("Reston"), std::string::npos) << smc.meta.station;
  EXPECT_EQ(smc.meta.start_time, "2011/08/23 17:50:56.000 UTC");
}

TEST(SharedRecords, Slammer18) {
  const fs::path dir = records_dir() / "slammer18";
  REQUIRE_SHARED(dir);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    ++files;
    const fs::path p = entry.path();
    SCOPED_TRACE(p.filename().string());
    EXPECT_EQ(sniff_format(p), "csv");
    const Record r = read_record(p);
    print(p, r);
    // Independent count: lines that are neither blank nor comments; dt from the first two.
    const auto lines = lines_of(p);
    std::vector<double> t;
    for (const auto& l : lines) {
      const auto s = l.find_first_not_of(" \t\xEF\xBB\xBF");
      if (s == std::string::npos || l[s] == '#') continue;
      t.push_back(std::stod(l.substr(s, l.find(',') - s)));
    }
    EXPECT_EQ(r.size(), t.size());
    EXPECT_NEAR(r.dt, t[1] - t[0], 1e-9);
    EXPECT_NEAR(r.dt * static_cast<double>(r.size() - 1), t.back() - t.front(), 1e-6);
    EXPECT_EQ(r.meta.file_unit, AccelUnit::kG);
    const double p_g = pga(r) / kStandardGravity;
    EXPECT_GT(p_g, 0.05);
    EXPECT_LT(p_g, 2.0);
  }
  EXPECT_EQ(files, 18u);
}

}  // namespace
}  // namespace embank::seismic
