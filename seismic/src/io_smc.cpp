// The USGS SMC reader (Converse and Brady, USGS OFR 92-296A; as in the NSMP files): 11 text
// lines, 48 integers (8I10), 50 reals (5E15.7), comment lines starting with "|", then the
// data in cm/s2, values packed in fixed-width fields that may touch. Layout in
// docs/seismic-records.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "io_common.h"

namespace embank::seismic::detail {
namespace {

std::string julian_to_date(int year, int day) {
  static const std::array<int, 12> kDays{31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  int month = 0;
  while (month < 12) {
    const int len = kDays[static_cast<std::size_t>(month)] + (month == 1 && leap ? 1 : 0);
    if (day <= len) break;
    day -= len;
    ++month;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d/%02d/%02d", year, std::min(month, 11) + 1, day);
  return buf;
}

}  // namespace

Record read_smc(const TextFile& f, const ReadOptions& opt) {
  if (f.count() < 27) {
    fail(f.name, f.count(),
         "truncated header: expected 11 text, 6 integer and 10 real header "
         "lines (USGS SMC), found " +
             std::to_string(f.count()) + " lines");
  }
  Record rec;
  rec.meta.format = "usgs-smc";
  rec.meta.source = f.path;
  static const std::regex type_re(R"(^\s*(\d+)\s*(.*)$)");
  std::cmatch m;
  if (!search(f.line(1), type_re, m)) {
    fail(f.name, 1, "expected the SMC data type code, e.g. '2 CORRECTED ACCELEROGRAM'");
  }
  const int type = static_cast<int>(to_count(m[1].str(), f.name, 1));
  const std::string label = collapse_spaces(m[2].str());
  // Type codes: 0 unknown, 1 uncorrected and 2 corrected acceleration, 3 velocity,
  // 4 displacement; the rest (spectra) are not time series.
  if (type > 4)
    fail(f.name, 1,
         "SMC data type " + std::to_string(type) + " (" + label +
             "): expected an accelerogram, velocity or displacement (0-4)");
  rec.meta.quantity = type == 3   ? Quantity::kVelocity
                      : type == 4 ? Quantity::kDisplacement
                                  : Quantity::kAcceleration;

  std::vector<std::optional<double>> ints, reals;
  for (int ln = 12; ln <= 17; ++ln) {
    auto v = fixed_fields(f.line(ln), 10, 8, f.name, ln);
    ints.insert(ints.end(), v.begin(), v.end());
  }
  for (int ln = 18; ln <= 27; ++ln) {
    auto v = fixed_fields(f.line(ln), 15, 5, f.name, ln);
    reals.insert(reals.end(), v.begin(), v.end());
  }
  const double null_int = ints[0].value_or(-32768.0);
  const double null_real = reals[0].value_or(1.7e38);
  auto int_at = [&](std::size_t k) -> std::optional<long> {
    if (!ints[k] || *ints[k] == null_int) return std::nullopt;
    return static_cast<long>(*ints[k]);
  };
  auto real_at = [&](std::size_t k) -> std::optional<double> {
    if (!reals[k] || *reals[k] == null_real || std::abs(*reals[k]) >= 1.0e38) return std::nullopt;
    return *reals[k];
  };
  const auto ncomments = int_at(15);
  const auto npts = int_at(16);
  const auto rate = real_at(1);
  if (!npts || *npts <= 0)
    fail(f.name, 14, "integer header value 17 (number of samples) must be > 0");
  if (!rate || !(*rate > 0.0)) {
    fail(f.name, 18, "real header value 2 (sampling rate, samples/s) must be > 0, so that dt > 0");
  }
  rec.dt = 1.0 / *rate;
  const int nc = static_cast<int>(ncomments.value_or(0));
  if (nc < 0) fail(f.name, 13, "integer header value 16 (comment lines) must be >= 0");
  for (int ln = 28; ln < 28 + nc; ++ln) {
    if (ln > f.count())
      fail(f.name, f.count(),
           "truncated file: expected " + std::to_string(nc) +
               " comment lines after the real header");
    if (!trim(f.line(ln)).starts_with('|')) {
      fail(f.name, ln,
           "expected comment line " + std::to_string(ln - 27) + " of " + std::to_string(nc) +
               " to start with '|'");
    }
  }
  Values data = read_values(f, 28 + nc, f.count(), true, static_cast<std::size_t>(*npts));
  check_count(f.name, data.v.size(), *npts, 14, std::max(data.last_line, 27 + nc), data.mark_line);
  rec.accel = std::move(data.v);

  // Names: line 3 station code, line 4 event, line 6 "station = NAME component= 360".
  const std::string code = collapse_spaces(f.line(3));
  static const std::regex station_re(R"(station\s*=\s*(.*?)\s*component\s*=\s*(\S+))", kIcase);
  if (search(f.line(6), station_re, m)) {
    rec.meta.station = collapse_spaces(m[1].str());
    rec.meta.component = m[2].str();
    if (!code.empty() && code != "*") rec.meta.station += " (" + code + ")";
  } else if (code != "*") {
    rec.meta.station = code;
  }
  const std::string event = collapse_spaces(f.line(4));
  if (event != "*") rec.meta.event = event;
  if (rec.meta.component.empty()) {
    if (const auto h = int_at(13)) rec.meta.component = std::to_string(*h);
  }
  static const std::regex peak(std::string(R"(\bpk\s+(?:acc|mtn)\s*=\s*()") + kNum + ")", kIcase);
  for (int ln = 1; ln <= 11; ++ln) {
    if (search(f.line(ln), peak, m)) rec.meta.header_pga = std::abs(*parse_number(m[1].str()));
  }
  const auto year = int_at(1), jday = int_at(2), hour = int_at(3), minute = int_at(4);
  if (year && jday && hour && minute) {
    const double sec = static_cast<double>(int_at(5).value_or(0)) +
                       1.0e-3 * static_cast<double>(int_at(6).value_or(0));
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s %02ld:%02ld:%06.3f UTC",
                  julian_to_date(static_cast<int>(*year), static_cast<int>(*jday)).c_str(), *hour,
                  *minute, sec);
    rec.meta.start_time = buf;
  }
  if (rec.meta.quantity == Quantity::kAcceleration) {
    set_accel_unit(rec.meta, AccelUnit::kGal);
    convert(rec.accel, opt.unit ? accel_factor(rec.meta, opt.unit, opt) : kGalToMps2);
  } else {
    rec.meta.file_unit_name = rec.meta.quantity == Quantity::kVelocity ? "cm/s" : "cm";
    convert(rec.accel, 0.01);
  }
  return rec;
}

}  // namespace embank::seismic::detail
