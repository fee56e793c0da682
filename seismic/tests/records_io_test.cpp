// Readers and writer of ground-motion records (io.h) on files the tests write themselves:
// every PEER NGA header layout, K-NET/KiK-net and COSMOS V2 files generated from their
// published layouts, USGS SMC, plain text/CSV variants, and one test per class of malformed
// file (each asserting the file name and line in the message).

#include "embank/seismic/io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "embank/core/error.h"

namespace embank::seismic {
namespace {

namespace fs = std::filesystem;

constexpr double kG = 9.80665;

// A fresh folder per test, removed afterwards.
class RecordsIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("embank_records_io_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& content) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  fs::path dir_;
};

std::string sprintf_string(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// Old PEER style: "-.1259993E-02" (mantissa below 1, no leading zero).
std::string old_fortran(double x) {
  if (x == 0.0) return "  .0000000E+00";
  int e = static_cast<int>(std::floor(std::log10(std::abs(x)))) + 1;
  long digits = std::lround(std::abs(x) / std::pow(10.0, e) * 1e7);
  if (digits >= 10000000) {
    digits /= 10;
    ++e;
  }
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s.%07ldE%c%02d", x < 0 ? "-" : " ", digits, e < 0 ? '-' : '+',
                std::abs(e));
  return std::string("  ") + buf;
}

std::vector<double> test_signal(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t k = 0; k < n; ++k) {
    v[k] = 0.0123 * std::sin(0.7 * static_cast<double>(k) + 0.2) *
           (1.0 + 0.1 * static_cast<double>(k % 3));
  }
  return v;
}

// A PEER NGA file: 4 header lines, then the values 5 per line.
std::string peer_file(const std::string& line3, const std::string& line4,
                      const std::vector<double>& v, bool old_style) {
  std::string s = "PEER NGA STRONG MOTION DATABASE RECORD\n";
  s += "TEST EVENT 01/02/03 0405, SOME STATION, 090 (XYZ)\n";
  s += line3 + "\n" + line4 + "\n";
  for (std::size_t k = 0; k < v.size(); ++k) {
    s += old_style ? old_fortran(v[k]) : sprintf_string("%15.7E", v[k]);
    if (k % 5 == 4 || k + 1 == v.size()) s += "\n";
  }
  return s;
}

// Runs `f`, expects an InputError whose message names `file`, `line` and contains `part`.
void expect_input_error(const std::function<void()>& f, const fs::path& file, int line,
                        const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "expected an InputError for " << file;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.filename().string()), std::string::npos) << msg;
    EXPECT_EQ(e.line(), line) << msg;
    if (line > 0) {
      std::string tag(1, ':');
      tag.append(std::to_string(line)).push_back(':');
      EXPECT_NE(msg.find(tag), std::string::npos) << msg;
    }
    EXPECT_NE(msg.find(part), std::string::npos) << msg;
  }
}

// ------------------------------------------------------------------------------------------
// PEER NGA.

TEST_F(RecordsIo, PeerHeaderLayouts) {
  const auto v = test_signal(23);
  struct Layout {
    const char* line4;
    double dt;
    bool old_style;
  };
  const std::vector<Layout> layouts{
      {"NPTS=  23, DT= .01000 SEC", 0.01, true},
      {"NPTS=     23, DT=   .0050 SEC,", 0.005, false},
      {"23    0.0200    NPTS, DT", 0.02, false},
      {"DT= .0100 SEC, NPTS= 23", 0.01, true},
  };
  for (std::size_t i = 0; i < layouts.size(); ++i) {
    const auto file = write("layout" + std::to_string(i) + ".AT2",
                            peer_file("ACCELERATION TIME HISTORY IN UNITS OF G", layouts[i].line4,
                                      v, layouts[i].old_style));
    EXPECT_EQ(sniff_format(file), "peer-at2") << layouts[i].line4;
    const Record r = read_record(file);
    SCOPED_TRACE(layouts[i].line4);
    EXPECT_EQ(r.meta.format, "peer-at2");
    ASSERT_EQ(r.size(), v.size());
    EXPECT_DOUBLE_EQ(r.dt, layouts[i].dt);
    for (std::size_t k = 0; k < v.size(); ++k) EXPECT_NEAR(r.accel[k], v[k] * kG, 1e-7 * kG);
    EXPECT_EQ(r.meta.file_unit, AccelUnit::kG);
    EXPECT_EQ(r.meta.file_unit_name, "g");
    EXPECT_EQ(r.meta.quantity, Quantity::kAcceleration);
    EXPECT_EQ(r.meta.event, "TEST EVENT 01/02/03 0405");
    EXPECT_EQ(r.meta.station, "SOME STATION");
    EXPECT_EQ(r.meta.component, "090");
  }
}

TEST_F(RecordsIo, PeerOldStyleValuesAndGluedFields) {
  // ".1181069E-02" values, and two E fields that touch at a sign.
  const auto file = write("glued.AT2",
                          "PEER NGA STRONG MOTION DATABASE RECORD\n"
                          "KOBE, 01/16/1995, Takatori, 000\n"
                          "ACCELERATION TIME HISTORY IN UNITS OF G\n"
                          "NPTS=      6, DT=   .0100 SEC,\r\n"
                          "  .1181069E-02  -.1259481E-02-.1251921E-02\r\n"
                          "   .1E+00 -1.5e-1 +2.5E-02\r\n");
  const Record r = read_record(file);
  ASSERT_EQ(r.size(), 6u);
  const double want[] = {0.1181069e-2, -0.1259481e-2, -0.1251921e-2, 0.1, -0.15, 0.025};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(r.accel[k], want[k] * kG, 1e-15) << k;
  EXPECT_EQ(r.meta.station, "Takatori");
  EXPECT_EQ(r.meta.component, "000");
  EXPECT_EQ(r.meta.event, "KOBE, 01/16/1995");
}

TEST_F(RecordsIo, PeerVelocityAndDisplacementFiles) {
  const auto v = test_signal(7);
  const auto vt2 = write("x.VT2", peer_file("VELOCITY TIME HISTORY IN UNITS OF CM/SEC",
                                            "NPTS=     7, DT=   .0100 SEC", v, false));
  const Record rv = read_record(vt2);
  EXPECT_EQ(rv.meta.quantity, Quantity::kVelocity);
  EXPECT_EQ(rv.meta.file_unit_name, "cm/s");
  EXPECT_NEAR(rv.accel[3], v[3] * 0.01, 1e-7 * std::abs(v[3] * 0.01));
  const auto dt2 = write("x.DT2", peer_file("DISPLACEMENT TIME HISTORY IN UNITS OF CM",
                                            "NPTS=     7, DT=   .0100 SEC", v, false));
  const Record rd = read_record(dt2);
  EXPECT_EQ(rd.meta.quantity, Quantity::kDisplacement);
  EXPECT_EQ(rd.meta.file_unit_name, "cm");
  EXPECT_NEAR(rd.accel[5], v[5] * 0.01, 1e-7 * std::abs(v[5] * 0.01));
  // Accelerations in cm/s/s and the unit override.
  const auto gal = write("gal.AT2", peer_file("ACCELERATION TIME HISTORY IN UNITS OF CM/SEC/SEC",
                                              "NPTS=     7, DT=   .0100 SEC", v, false));
  // (%15.7E keeps 8 significant digits.)
  EXPECT_NEAR(read_record(gal).accel[2], v[2] * 0.01, 1e-7 * std::abs(v[2] * 0.01));
  EXPECT_EQ(read_record(gal).meta.file_unit, AccelUnit::kGal);
  ReadOptions o;
  o.unit = AccelUnit::kMps2;
  EXPECT_NEAR(read_record(gal, o).accel[2], v[2], 1e-7 * std::abs(v[2]));
  // A trailing full stop after the unit, as some files write it.
  const auto dot = write("dot.AT2", peer_file("ACCELERATION TIME SERIES IN UNITS OF G.",
                                              "NPTS=     7, DT=   .0100 SEC", v, false));
  EXPECT_EQ(read_record(dot).meta.file_unit, AccelUnit::kG);
}

// ------------------------------------------------------------------------------------------
// K-NET / KiK-net, generated from the published layout: 17 header lines, key in columns
// 1-18, value from column 19, integer counts 8 per line.

struct KnetSpec {
  std::string dir = "N-S";
  std::string station = "MYG004";
  long num = 7845;
  long den = 8223790;
  int hz = 100;
  std::size_t n = 1001;
  double phase = 0.0;
  double max_acc_error = 0.0;  // added to the header's Max. Acc. to corrupt it
};

struct Knet {
  std::string text;
  std::vector<long> counts;
  double mean_gal = 0.0;
  double max_gal = 0.0;  // after mean removal
  std::string max_header;
};

Knet knet_file(const KnetSpec& s) {
  Knet k;
  const double sf = static_cast<double>(s.num) / static_cast<double>(s.den);
  for (std::size_t i = 0; i < s.n; ++i) {
    const double t = static_cast<double>(i) / s.hz;
    const double gal =
        150.0 * std::sin(2.0 * std::numbers::pi * 1.3 * t + s.phase) * std::exp(-0.2 * t) + 31.0;
    k.counts.push_back(std::lround(gal / sf));
  }
  for (long c : k.counts) k.mean_gal += static_cast<double>(c) * sf;
  k.mean_gal /= static_cast<double>(s.n);
  for (long c : k.counts)
    k.max_gal = std::max(k.max_gal, std::abs(static_cast<double>(c) * sf - k.mean_gal));
  k.max_header = sprintf_string("%.3f", k.max_gal + s.max_acc_error);
  auto line = [&](const char* key, const std::string& value) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "%-18s%s\n", key, value.c_str());
    k.text += buf;
  };
  const double duration = std::round(static_cast<double>(s.n - 1) / s.hz);
  line("Origin Time", "2011/03/11 14:46:00");
  line("Lat.", "38.103");
  line("Long.", "142.860");
  line("Depth. (km)", "24");
  line("Mag.", "9.0");
  line("Station Code", s.station);
  line("Station Lat.", "38.7294");
  line("Station Long.", "141.0218");
  line("Station Height(m)", "230");
  line("Record Time", "2011/03/11 14:46:35");
  line("Sampling Freq(Hz)", std::to_string(s.hz) + "Hz");
  line("Duration Time(s)", sprintf_string("%.0f", duration));
  line("Dir.", s.dir);
  line("Scale Factor", std::to_string(s.num) + "(gal)/" + std::to_string(s.den));
  line("Max. Acc. (gal)", k.max_header);
  line("Last Correction", "2011/03/11 14:46:20");
  line("Memo.", "");
  for (std::size_t i = 0; i < k.counts.size(); ++i) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "%8ld", k.counts[i]);
    k.text += buf;
    if (i % 8 == 7 || i + 1 == k.counts.size()) k.text += "\n";
  }
  return k;
}

TEST_F(RecordsIo, KnetScaleFactorMeanRemovalAndHeaderPeak) {
  const Knet k = knet_file({});
  const auto file = write("MYG0041103111446.NS", k.text);
  EXPECT_EQ(sniff_format(file), "knet");
  const Record r = read_record(file);
  ASSERT_EQ(r.size(), k.counts.size());
  EXPECT_DOUBLE_EQ(r.dt, 0.01);
  EXPECT_EQ(r.meta.format, "knet");
  EXPECT_EQ(r.meta.station, "MYG004");
  EXPECT_EQ(r.meta.component, "NS");
  EXPECT_EQ(r.meta.start_time, "2011/03/11 14:46:35 JST");
  EXPECT_DOUBLE_EQ(r.meta.pretrigger_s, 15.0);
  EXPECT_EQ(r.meta.file_unit, AccelUnit::kGal);
  EXPECT_NE(r.meta.event.find("2011/03/11 14:46:00 JST"), std::string::npos) << r.meta.event;
  ASSERT_FALSE(r.meta.processing.empty());
  EXPECT_NE(r.meta.processing.front().find("mean"), std::string::npos);
  // acc [gal] = counts x scale factor - mean.
  const double sf = 7845.0 / 8223790.0;
  for (std::size_t i : {std::size_t{0}, std::size_t{17}, k.counts.size() - 1}) {
    EXPECT_NEAR(r.accel[i] * 100.0, static_cast<double>(k.counts[i]) * sf - k.mean_gal, 1e-9);
  }
  double mean = 0.0, peak = 0.0;
  for (double a : r.accel) {
    mean += a;
    peak = std::max(peak, std::abs(a) * 100.0);
  }
  EXPECT_NEAR(mean / static_cast<double>(r.size()), 0.0, 1e-12);
  // The header's Max. Acc. equals max |acc| after mean removal to 3 decimals.
  EXPECT_EQ(sprintf_string("%.3f", peak), k.max_header);
  EXPECT_DOUBLE_EQ(r.meta.header_pga, std::stod(k.max_header));
}

TEST_F(RecordsIo, KnetWrongHeaderPeakIsAnError) {
  KnetSpec s;
  s.max_acc_error = 0.01;
  const auto file = write("bad.EW", knet_file(s).text);
  expect_input_error([&] { read_record(file); }, file, 15, "Max. Acc.");
  ReadOptions o;
  o.check_header_peak = false;
  EXPECT_EQ(read_record(file, o).size(), s.n);
}

TEST_F(RecordsIo, KiknetSetAllComponents) {
  // A KiK-net station: borehole (1-3) and surface (4-6) channels, one file each.
  const char* dirs[] = {"1", "2", "3", "4", "5", "6"};
  const char* exts[] = {"NS1", "EW1", "UD1", "NS2", "EW2", "UD2"};
  std::vector<Knet> files;
  for (int c = 0; c < 6; ++c) {
    KnetSpec s;
    s.dir = dirs[c];
    s.station = "IWTH25";
    s.phase = 0.4 * c;
    files.push_back(knet_file(s));
    write(std::string("IWTH250806140843.") + exts[c], files.back().text);
  }
  const auto all = read_components(dir_ / "IWTH250806140843.NS1");
  ASSERT_EQ(all.size(), 6u);
  for (int c = 0; c < 6; ++c) {
    EXPECT_EQ(all[c].meta.component, exts[c]);
    EXPECT_NEAR(all[c].accel[5] * 100.0,
                static_cast<double>(files[c].counts[5]) * 7845.0 / 8223790.0 - files[c].mean_gal,
                1e-9);
  }
  // One component by name, read from the sibling file.
  ReadOptions o;
  o.component = "UD2";
  const Record ud2 = read_record(dir_ / "IWTH250806140843.NS1", o);
  EXPECT_EQ(ud2.meta.component, "UD2");
  EXPECT_EQ(ud2.meta.source.filename().string(), "IWTH250806140843.UD2");
  o.component = "XX9";
  expect_input_error([&] { read_record(dir_ / "IWTH250806140843.NS1", o); },
                     dir_ / "IWTH250806140843.NS1", 0, "XX9");
}

TEST_F(RecordsIo, KnetMalformed) {
  Knet k = knet_file({});
  // Scale factor without "(gal)/".
  std::string bad_sf = k.text;
  bad_sf.replace(bad_sf.find("7845(gal)/8223790"), 17, "7845/8223790     ");
  const auto f1 = write("sf.UD", bad_sf);
  expect_input_error([&] { read_record(f1); }, f1, 14, "Scale Factor");
  // Counts cut short of the Duration Time(s).
  std::string cut = k.text;
  cut.resize(cut.size() / 2);
  cut = cut.substr(0, cut.rfind('\n') + 1);
  const auto f2 = write("cut.UD", cut);
  int last = static_cast<int>(std::count(cut.begin(), cut.end(), '\n'));
  expect_input_error([&] { read_record(f2); }, f2, last, "truncated");
  // A non-integer count.
  std::string frac = k.text;
  const auto at = frac.find('\n', frac.find("Memo.")) + 1;
  frac.insert(at, "   12.5\n");
  const auto f3 = write("frac.UD", frac);
  expect_input_error([&] { read_record(f3); }, f3, 18, "integer counts");
  // A key out of place.
  std::string key = k.text;
  key.replace(key.find("Record Time"), 11, "Recording  ");
  const auto f4 = write("key.UD", key);
  expect_input_error([&] { read_record(f4); }, f4, 10, "Record Time");
}

// ------------------------------------------------------------------------------------------
// COSMOS V2 (Strong Motion Data Format v1.20, 2001), generated: a 13-line text header, 100
// integers (10I8), 100 reals (6F13.6), comments, then acceleration, velocity and
// displacement blocks (8F10.5) each closed by an End-of-data line; two channels.

struct CosmosChannelSpec {
  int orientation = 360;
  int channel = 1;
  std::vector<double> acc_gal;
  double dt = 0.005;
  int acc_units = 4;  // 04 = cm/sec2
};

std::string cosmos_block(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += sprintf_string("%10.5f", v[i]);
    if (i % 8 == 7 || i + 1 == v.size()) s += "\n";
  }
  return s;
}

std::string cosmos_channel(const CosmosChannelSpec& c) {
  const std::size_t n = c.acc_gal.size();
  double peak = 0.0;
  for (double a : c.acc_gal) peak = std::abs(a) > std::abs(peak) ? a : peak;
  std::string s;
  char buf[200];
  s += "Corrected acceleration    (Format v01.20 with 13 text lines) Src: embank test\n";
  s += "Record of Test Earthquake of Mon Jan  1, 2024 00:00 UTC\n";
  s += "Hypocenter: 35.000 -120.000 H= 10km Mw=6.0\n";
  s += "Origin: 2024/01/01 00:00:00.0 UTC\n";
  s += "Statn No: 01-00001 Code:XX-TST  Test Net  Test Station, CA, USA\n";
  s += "Coords: 35.1000 -120.1000  Site geology: rock\n";
  s += "Recorder: test   s/n 1 (  3 Chns of   3 at Sta) Sensor: test\n";
  s += "Rcrd start time: 2024/01/01 00:00:05.000 UTC (Q=5) RcrdId: test\n";
  std::snprintf(buf, sizeof buf, "Sta Chan%4d: %3d deg (Rcrdr Chan%3d) Location: free field\n",
                c.channel, c.orientation, c.channel);
  s += buf;
  s += "Raw record length = 10.000 sec, Uncor max = 1000, at 2.000 sec.\n";
  std::snprintf(buf, sizeof buf, "Processed: 2024/01/02, Max = %9.3f cm/sec2 at 2.000 sec\n", peak);
  s += buf;
  s += "Record filtered below  0.10 Hz (periods over 10.0 secs), and above 25.0 Hz\n";
  s += "Values used when parameter or data value is unknown/unspecified:   -999, -999.0\n";
  std::vector<int> ints(100, -999);
  ints[0] = 2;  // Int(1): processing stage V2
  ints[1] = 1;  // Int(2): acceleration
  ints[2] = c.acc_units;
  ints[49] = c.channel;      // Int(50): station channel number
  ints[53] = c.orientation;  // Int(54): orientation
  s += " 100 Integer-header values follow on  10 lines, Format= (10I8)\n";
  for (int i = 0; i < 100; ++i) {
    std::snprintf(buf, sizeof buf, "%8d", ints[i]);
    s += buf;
    if (i % 10 == 9) s += "\n";
  }
  std::vector<double> reals(100, -999.0);
  reals[61] = c.dt * 1000.0;                  // Real(62): sample interval, ms
  reals[62] = static_cast<double>(n) * c.dt;  // Real(63): record length, s
  reals[63] = peak;                           // Real(64): maximum
  s += " 100 Real-header values follow on  17 lines, Format= (6F13.6)\n";
  for (int i = 0; i < 100; ++i) {
    s += sprintf_string("%13.6f", reals[i]);
    if (i % 6 == 5 || i == 99) s += "\n";
  }
  s += "   1 Comment line(s) follow, each starting with a \"|\":\n";
  s += "| written by embank's records_io_test\n";
  std::snprintf(buf, sizeof buf,
                "%8zu acceleration pts, approx %4.0f secs, units=cm/sec2(%02d), Format=(8F10.5)\n",
                n, static_cast<double>(n) * c.dt, c.acc_units);
  s += buf;
  s += cosmos_block(c.acc_gal);
  std::snprintf(buf, sizeof buf, "End-of-data for Chan%3d acceleration\n", c.channel);
  s += buf;
  // Velocity and displacement (values only need to be well formed here).
  std::vector<double> vel(n), dis(n);
  for (std::size_t i = 1; i < n; ++i) {
    vel[i] = vel[i - 1] + 0.5 * c.dt * (c.acc_gal[i - 1] + c.acc_gal[i]);
    dis[i] = dis[i - 1] + 0.5 * c.dt * (vel[i - 1] + vel[i]);
  }
  std::snprintf(buf, sizeof buf,
                "%8zu velocity     pts, approx %4.0f secs, units=cm/sec (05), Format=(8F10.5)\n", n,
                static_cast<double>(n) * c.dt);
  s += buf + cosmos_block(vel);
  std::snprintf(buf, sizeof buf, "End-of-data for Chan%3d velocity\n", c.channel);
  s += buf;
  std::snprintf(buf, sizeof buf,
                "%8zu displacement pts, approx %4.0f secs, units=cm (06), Format=(8F10.5)\n", n,
                static_cast<double>(n) * c.dt);
  s += buf + cosmos_block(dis);
  std::snprintf(buf, sizeof buf, "End-of-data for Chan%3d displacement\n", c.channel);
  s += buf;
  return s;
}

std::vector<double> gal_signal(std::size_t n, double amp, double f, double dt) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = dt * static_cast<double>(i);
    v[i] = std::round(amp * std::sin(2.0 * std::numbers::pi * f * t) * 1e5) / 1e5;
  }
  return v;
}

TEST_F(RecordsIo, CosmosV2TwoChannels) {
  CosmosChannelSpec a{360, 1, gal_signal(203, 123.456, 2.0, 0.005)};
  CosmosChannelSpec b{90, 2, gal_signal(203, 77.7, 3.0, 0.005)};
  const auto file = write("test.V2", cosmos_channel(a) + cosmos_channel(b));
  EXPECT_EQ(sniff_format(file), "cosmos-v2");
  const Record r = read_record(file);
  EXPECT_EQ(r.meta.format, "cosmos-v2");
  ASSERT_EQ(r.size(), 203u);
  EXPECT_DOUBLE_EQ(r.dt, 0.005);
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_NEAR(r.accel[i], a.acc_gal[i] * 0.01, 1e-12);
  EXPECT_EQ(r.meta.component, "360");
  EXPECT_EQ(r.meta.station, "XX-TST");
  EXPECT_EQ(r.meta.event, "Test Earthquake of Mon Jan 1, 2024 00:00 UTC");
  EXPECT_EQ(r.meta.start_time, "2024/01/01 00:00:05.000 UTC");
  EXPECT_EQ(r.meta.file_unit, AccelUnit::kGal);
  EXPECT_NEAR(r.meta.header_pga, 123.456, 1e-3);

  ReadOptions o;
  o.component = "090";
  const Record r2 = read_record(file, o);
  for (std::size_t i = 0; i < r2.size(); ++i) EXPECT_NEAR(r2.accel[i], b.acc_gal[i] * 0.01, 1e-12);
  o.component = "2";
  EXPECT_EQ(read_record(file, o).meta.component, "090");
  EXPECT_EQ(read_components(file).size(), 2u);
  o.component = "180";
  expect_input_error([&] { read_record(file, o); }, file, 0, "180");
}

TEST_F(RecordsIo, CosmosMalformed) {
  CosmosChannelSpec a{360, 1, gal_signal(40, 50.0, 2.0, 0.01), 0.01};
  const std::string good = cosmos_channel(a);
  // The acceleration block cut short: the velocity header arrives where data should be.
  std::string cut = good;
  const auto data_at = cut.find('\n', cut.find("acceleration pts")) + 1;
  const auto line_end = cut.find('\n', data_at) + 1;
  cut.erase(data_at, line_end - data_at);  // one data line fewer
  const auto f1 = write("cut.V2", cut);
  const int data_line =
      static_cast<int>(std::count(cut.begin(), cut.begin() + static_cast<long>(data_at), '\n')) + 1;
  try {
    read_record(f1);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.V2"), std::string::npos);
    EXPECT_GE(e.line(), data_line) << e.what();
  }
  // An extra data line: more values than the block states.
  std::string extra = good;
  const auto end_at = extra.find("End-of-data for Chan  1 acceleration");
  extra.insert(end_at, "   1.00000   2.00000\n");
  const auto f2 = write("extra.V2", extra);
  const int extra_line =
      static_cast<int>(std::count(extra.begin(), extra.begin() + static_cast<long>(end_at), '\n')) +
      1;
  expect_input_error([&] { read_record(f2); }, f2, extra_line, "count");
  // A unit code that is not an acceleration.
  CosmosChannelSpec u = a;
  u.acc_units = 7;
  const auto f3 = write("units.V2", cosmos_channel(u));
  try {
    read_record(f3);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("units code"), std::string::npos) << e.what();
  }
  // A non-numeric value in a fixed-width field.
  std::string nonnum = good;
  const auto v_at = nonnum.find('\n', nonnum.find("acceleration pts")) + 1;
  nonnum.replace(v_at, 10, "   abc    ");
  const auto f4 = write("nonnum.V2", nonnum);
  const int v_line =
      static_cast<int>(std::count(nonnum.begin(), nonnum.begin() + static_cast<long>(v_at), '\n')) +
      1;
  expect_input_error([&] { read_record(f4); }, f4, v_line, "abc");
}

// ------------------------------------------------------------------------------------------
// USGS SMC, generated: 11 text lines, 48 integers (8I10), 50 reals (5E15.7), comment lines,
// data 8 per line in 10-column E fields (which touch where a value is negative).

std::string smc_file(int type, const char* label, const std::vector<double>& v, double rate,
                     int ncomments) {
  std::string s;
  s += std::to_string(type) + " " + label + "\n";
  s += "*\n";
  s += "TST1\n";
  s += "     2024  02  01    1234 TEST EVENT, CA\n";
  s += "Moment Mag= 5.00     Ms=          Ml=\n";
  s += "station = CA: Test Station #1   component= 090\n";
  s += "epicentral dist =     10.0       pk acc =  " + sprintf_string("%.3E", 0.0) + "\n";
  s += "inst type=K2         data source = TEST\n";
  s += "*\n*\n*\n";
  std::vector<long> ints(48, -32768);
  ints[1] = 2024;
  ints[2] = 32;  // Julian day: 1 February
  ints[3] = 12;
  ints[4] = 34;
  ints[5] = 56;
  ints[6] = 789;
  ints[13] = 90;
  ints[15] = ncomments;
  ints[16] = static_cast<long>(v.size());
  for (int i = 0; i < 48; ++i) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%10ld", ints[i]);
    s += buf;
    if (i % 8 == 7) s += "\n";
  }
  std::vector<double> reals(50, 1.7e38);
  reals[1] = rate;
  for (int i = 0; i < 50; ++i) {
    s += sprintf_string("%15.7E", reals[i]);
    if (i % 5 == 4) s += "\n";
  }
  for (int i = 0; i < ncomments; ++i) s += "| comment " + std::to_string(i + 1) + "\n";
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += sprintf_string("%10.3E", v[i]);
    if (i % 8 == 7 || i + 1 == v.size()) s += "\n";
  }
  return s;
}

TEST_F(RecordsIo, SmcGenerated) {
  std::vector<double> v(29);
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = std::stod(sprintf_string("%.3E", 40.0 * std::sin(0.9 * i) - 3.0));
  const auto file = write("TST1.smc", smc_file(2, "CORRECTED ACCELEROGRAM", v, 200.0, 3));
  EXPECT_EQ(sniff_format(file), "usgs-smc");
  const Record r = read_record(file);
  ASSERT_EQ(r.size(), v.size());
  EXPECT_DOUBLE_EQ(r.dt, 0.005);
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(r.accel[i], v[i] * 0.01, 1e-12) << i;
  EXPECT_EQ(r.meta.component, "090");
  EXPECT_NE(r.meta.station.find("CA: Test Station #1"), std::string::npos) << r.meta.station;
  EXPECT_EQ(r.meta.start_time, "2024/02/01 12:34:56.789 UTC");
  EXPECT_EQ(r.meta.file_unit, AccelUnit::kGal);

  const auto vel = write("TST1v.smc", smc_file(3, "VELOCITY", v, 100.0, 0));
  const Record rv = read_record(vel);
  EXPECT_EQ(rv.meta.quantity, Quantity::kVelocity);
  EXPECT_DOUBLE_EQ(rv.dt, 0.01);
  // NPTS that does not match: one value more than the header's 29.
  const auto more =
      write("more.smc", smc_file(2, "CORRECTED ACCELEROGRAM", v, 200.0, 1) + " 1.000E+00\n");
  expect_input_error([&] { read_record(more); }, more, 33, "NPTS");
  // A comment line without '|'.
  std::string nobar = smc_file(2, "CORRECTED ACCELEROGRAM", v, 200.0, 2);
  nobar.replace(nobar.find("| comment 2"), 1, " ");
  const auto f = write("nobar.smc", nobar);
  expect_input_error([&] { read_record(f); }, f, 29, "'|'");
}

// ------------------------------------------------------------------------------------------
// Plain text and CSV.

TEST_F(RecordsIo, TextAndCsvVariants) {
  struct Case {
    const char* name;
    std::string content;
    double dt;
    double first;  // [m/s2]
    double last;
    std::size_t n;
  };
  const std::vector<Case> cases{
      {"bom_header_row.csv",
       "\xEF\xBB\xBF# ground motion, acceleration in g\n# written by "
       "hand\ntime,accel\n0,0.1\n0.01,0.2\n0.02,-0.3\n",
       0.01, 0.1 * kG, -0.3 * kG, 3},
      {"pairs_percent.txt",
       "% time [s] acceleration [m/s2]\n0.0  1.5\n0.005\t-2.5\n0.010  3.5\n0.015 4.5\n", 0.005, 1.5,
       4.5, 4},
      {"semicolon.csv", "// units: gal\n0;10\n0.02;20\n0.04;30\n", 0.02, 0.1, 0.3, 3},
      {"crlf.csv", "# t (s), a (g's)\r\n0.0,0.01\r\n0.01,0.02\r\n0.02,0.03\r\n", 0.01, 0.01 * kG,
       0.03 * kG, 3},
      {"one_per_line_dt_header.txt", "# dt: 0.02 s, values in (g)\n0.1\n0.2\n0.3\n0.4\n", 0.02,
       0.1 * kG, 0.4 * kG, 4},
      {"npts_dt_keyword_flat.txt",
       "Some record\nThe units are (g)\nNPTS=  10, DT= .01000 SEC\n 1 2 3 4 5 6 7 8\n 9 10\n*** "
       "End Data ***\n",
       0.01, 1.0 * kG, 10.0 * kG, 10},
      {"bare_npts_dt.txt",
       "# acceleration in gal\n  3  0.005\n 0.005 1.0\n 0.010 2.0\n 0.015 3.0\n", 0.005, 0.01, 0.03,
       3},
      {"sampling_rate.txt", "# sampling rate: 50 Hz; units m/s2\n1\n2\n3\n", 0.02, 1.0, 3.0, 3},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const auto file = write(c.name, c.content);
    const std::string fmt = sniff_format(file);
    EXPECT_TRUE(fmt == "text" || fmt == "csv") << fmt;
    const Record r = read_record(file);
    ASSERT_EQ(r.size(), c.n);
    EXPECT_NEAR(r.dt, c.dt, 1e-12);
    EXPECT_NEAR(r.accel.front(), c.first, 1e-12);
    EXPECT_NEAR(r.accel.back(), c.last, 1e-12);
  }
}

TEST_F(RecordsIo, TextOptionsAndColumns) {
  // One value per line: the dt and the unit come from the options.
  const auto single = write("single.txt", "0.5\n-0.25\n0.125\n");
  ReadOptions o;
  o.dt = 0.004;
  o.unit = AccelUnit::kG;
  const Record r = read_record(single, o);
  EXPECT_DOUBLE_EQ(r.dt, 0.004);
  EXPECT_DOUBLE_EQ(r.accel[1], -0.25 * kG);
  // Without them, the messages say what is missing.
  ReadOptions no_unit;
  no_unit.dt = 0.01;
  expect_input_error([&] { read_record(single, no_unit); }, single, 1, "no unit");
  ReadOptions no_dt;
  no_dt.unit = AccelUnit::kG;
  expect_input_error([&] { read_record(single, no_dt); }, single, 1, "no sample interval");
  // Several columns with names: the component picks one.
  const auto table = write("table.csv", "# units: m/s2\ntime,ax,ay\n0,1,10\n0.1,2,20\n0.2,3,30\n");
  EXPECT_DOUBLE_EQ(read_record(table).accel[2], 3.0);
  ReadOptions ay;
  ay.component = "ay";
  EXPECT_DOUBLE_EQ(read_record(table, ay).accel[2], 30.0);
  EXPECT_DOUBLE_EQ(read_record(table, ay).dt, 0.1);
}

TEST_F(RecordsIo, WriteThenReadBack) {
  Record rec;
  rec.dt = 0.005;
  for (int k = 0; k < 500; ++k)
    rec.accel.push_back(3.21 * std::sin(0.05 * k) * std::exp(-0.003 * k));
  rec.meta.format = "peer-at2";
  rec.meta.station = "Takatori";
  rec.meta.event = "KOBE, 01/16/1995";
  rec.meta.component = "000";
  rec.meta.start_time = "2011/03/11 14:46:35 JST";
  rec.meta.pretrigger_s = 15.0;
  rec.meta.processing = {"baseline: order-2 polynomial", "bandpass: 0.1-25 Hz"};
  const auto file = dir_ / "out.csv";
  write_record(file, rec);
  const Record back = read_record(file);
  ASSERT_EQ(back.size(), rec.size());
  EXPECT_DOUBLE_EQ(back.dt, rec.dt);
  for (std::size_t k = 0; k < rec.size(); ++k)
    EXPECT_NEAR(back.accel[k], rec.accel[k], 1e-9 * 3.21) << k;
  EXPECT_EQ(back.meta.station, rec.meta.station);
  EXPECT_EQ(back.meta.event, rec.meta.event);
  EXPECT_EQ(back.meta.component, rec.meta.component);
  EXPECT_EQ(back.meta.start_time, rec.meta.start_time);
  EXPECT_DOUBLE_EQ(back.meta.pretrigger_s, 15.0);
  EXPECT_EQ(back.meta.processing, rec.meta.processing);
  EXPECT_EQ(back.meta.file_unit, AccelUnit::kG);
  // A velocity record keeps its quantity.
  rec.meta.quantity = Quantity::kVelocity;
  write_record(dir_ / "vel.csv", rec);
  const Record vb = read_record(dir_ / "vel.csv");
  EXPECT_EQ(vb.meta.quantity, Quantity::kVelocity);
  EXPECT_NEAR(vb.accel[100], rec.accel[100], 1e-9 * 3.21);
}

// ------------------------------------------------------------------------------------------
// Malformed files: each class names the file and the line.

TEST_F(RecordsIo, MalformedFiles) {
  const std::string head =
      "PEER NGA STRONG MOTION DATABASE RECORD\nEV, ST, 090\nACCELERATION TIME HISTORY IN UNITS OF "
      "G\n";
  // NPTS that does not match the data: value 11 is on line 7.
  const auto more =
      write("more.AT2", head + "NPTS= 10, DT= .01 SEC\n 1 2 3 4 5\n 6 7 8 9 10\n 11\n");
  expect_input_error([&] { read_record(more); }, more, 7, "NPTS = 10");
  // Truncated: the data end after 8 of 10 values, at line 6.
  const auto cut = write("cut.AT2", head + "NPTS= 10, DT= .01 SEC\n 1 2 3 4 5\n 6 7 8\n");
  expect_input_error([&] { read_record(cut); }, cut, 6, "truncated");
  // Non-numeric value.
  const auto nonnum = write("nonnum.AT2", head + "NPTS= 4, DT= .01 SEC\n 1 2\n 3 x4\n");
  expect_input_error([&] { read_record(nonnum); }, nonnum, 6, "x4");
  // dt <= 0.
  const auto dt0 = write("dt0.AT2", head + "NPTS= 2, DT= 0.0 SEC\n 1 2\n");
  expect_input_error([&] { read_record(dt0); }, dt0, 4, "DT");
  const auto dtneg = write("dtneg.AT2", head + "NPTS= 2, DT= -0.01 SEC\n 1 2\n");
  expect_input_error([&] { read_record(dtneg); }, dtneg, 4, "> 0");
  const auto dt_text = write("dt0.txt", "# dt = 0, units g\n1\n2\n");
  expect_input_error([&] { read_record(dt_text); }, dt_text, 1, "> 0");
  // Truncated header.
  const auto short_peer =
      write("short.AT2", "PEER NGA STRONG MOTION DATABASE RECORD\nEV, ST, 090\n");
  ReadOptions peer;
  peer.format = "peer-at2";
  expect_input_error([&] { read_record(short_peer, peer); }, short_peer, 2, "truncated header");
  // Unknown layout: no header of a known format and no numbers.
  const auto prose = write("prose.txt", "This is not a record.\nIt has no numbers at all.\n");
  expect_input_error([&] { sniff_format(prose); }, prose, 1, "unknown layout");
  expect_input_error([&] { read_record(prose); }, prose, 1, "unknown layout");
  // Empty files.
  const auto empty = write("empty.csv", "");
  expect_input_error([&] { read_record(empty); }, empty, 1, "empty file");
  const auto blank = write("blank.csv", "  \n\n \t\n");
  expect_input_error([&] { read_record(blank); }, blank, 1, "empty file");
  // A missing file.
  expect_input_error([&] { read_record(dir_ / "missing.AT2"); }, dir_ / "missing.AT2", 0,
                     "no such file");
  // Text: a non-numeric value among the data, a gap in the time column.
  const auto text_bad = write("bad.csv", "# g\n0,1\n0.01,2\n0.02,two\n0.03,4\n");
  expect_input_error([&] { read_record(text_bad); }, text_bad, 4, "two");
  const auto gap = write("gap.csv", "# units g\n0,1\n0.01,2\n0.02,3\n0.04,4\n0.05,5\n");
  expect_input_error([&] { read_record(gap); }, gap, 5, "uniform sampling");
  // Text NPTS that does not match.
  const auto npts = write("npts.txt", "units are (g)\nNPTS= 5, DT= 0.01 SEC\n1 2 3\n4\n");
  expect_input_error([&] { read_record(npts); }, npts, 4, "truncated");
  // An unknown format name.
  ReadOptions bad_format;
  bad_format.format = "seg-y";
  try {
    read_record(text_bad, bad_format);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "format");
    EXPECT_NE(std::string(e.what()).find("seg-y"), std::string::npos);
  }
}

TEST(RecordsUnits, ParseAndName) {
  EXPECT_EQ(parse_unit("g"), AccelUnit::kG);
  EXPECT_EQ(parse_unit("GAL"), AccelUnit::kGal);
  EXPECT_EQ(parse_unit("cm/s2"), AccelUnit::kGal);
  EXPECT_EQ(parse_unit("m/s^2"), AccelUnit::kMps2);
  EXPECT_THROW(parse_unit("furlong"), InputError);
  EXPECT_EQ(unit_name(AccelUnit::kGal), "gal");
  EXPECT_DOUBLE_EQ(unit_to_mps2(AccelUnit::kG), 9.80665);
  EXPECT_DOUBLE_EQ(unit_to_mps2(AccelUnit::kGal), 0.01);
}

}  // namespace
}  // namespace embank::seismic
