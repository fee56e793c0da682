// The K-NET / KiK-net ASCII reader (NIED, www.kyoshin.bosai.go.jp): 17 header lines, key in
// columns 1-18 and value from column 19, integer counts, acc [gal] = counts x Scale Factor,
// then the mean removed; the Record Time is JST and 15 s after the first sample. One
// component per file; the other components of the set are sibling files. Layout in
// docs/seismic-records.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <system_error>
#include <vector>

#include "io_common.h"

namespace embank::seismic::detail {

std::string extension_upper(const fs::path& p) {
  const std::string e = p.extension().string();
  return upper(e.empty() ? e : e.substr(1));
}

bool is_knet_component(const std::string& ext_upper) {
  return std::any_of(kKnetComponents.begin(), kKnetComponents.end(),
                     [&](const char* c) { return ext_upper == c; });
}

std::optional<fs::path> knet_sibling(const fs::path& file, const std::string& component) {
  for (const std::string& ext : {"." + upper(component), "." + lower(component)}) {
    fs::path p = file;
    p.replace_extension(ext);
    std::error_code ec;
    if (fs::exists(p, ec)) return p;
  }
  return std::nullopt;
}

Record read_knet(const TextFile& f, const ReadOptions& opt) {
  // The 17 keys, in order, as written in columns 1-18.
  static const std::array<const char*, 17> kKeys{"Origin Time",
                                                 "Lat.",
                                                 "Long.",
                                                 "Depth. (km)",
                                                 "Mag.",
                                                 "Station Code",
                                                 "Station Lat.",
                                                 "Station Long.",
                                                 "Station Height(m)",
                                                 "Record Time",
                                                 "Sampling Freq(Hz)",
                                                 "Duration Time(s)",
                                                 "Dir.",
                                                 "Scale Factor",
                                                 "Max. Acc. (gal)",
                                                 "Last Correction",
                                                 "Memo."};
  std::array<std::string, 17> value;
  for (int i = 0; i < 17; ++i) {
    const int ln = i + 1;
    if (ln > f.count()) {
      fail(f.name, f.count(),
           std::string("truncated header: expected '") + kKeys[i] + "' in line " +
               std::to_string(ln) + " of the 17 K-NET header lines");
    }
    const std::string_view s = f.line(ln);
    const std::string_view key = trim(s.substr(0, std::min<std::size_t>(18, s.size())));
    if (!key.starts_with(kKeys[static_cast<std::size_t>(i)])) {
      fail(f.name, ln,
           std::string("expected the K-NET key '") + kKeys[i] + "' in columns 1-18, found '" +
               std::string(key) + "'");
    }
    value[static_cast<std::size_t>(i)] = s.size() > 18 ? std::string(trim(s.substr(18))) : "";
  }
  Record rec;
  rec.meta.format = "knet";
  rec.meta.source = f.path;
  rec.meta.station = value[5];
  rec.meta.event = "origin " + value[0] + " JST, M" + value[4] + ", " + value[1] + "N " + value[2] +
                   "E, depth " + value[3] + " km";
  rec.meta.start_time = value[9] + " JST";
  rec.meta.pretrigger_s = 15.0;

  static const std::regex freq(std::string("^(") + kNum + R"()\s*(?:hz)?$)", kIcase);
  std::cmatch m;
  const auto hz = search(value[10], freq, m) ? parse_number(m[1].str()) : std::nullopt;
  if (!hz || !(*hz > 0.0)) {
    fail(f.name, 11,
         "Sampling Freq(Hz) = '" + value[10] + "': expected a frequency > 0, e.g. 100Hz");
  }
  rec.dt = 1.0 / *hz;
  const auto duration = parse_number(value[11]);
  if (!duration || *duration < 0.0) {
    fail(f.name, 12, "Duration Time(s) = '" + value[11] + "': expected a duration >= 0 s");
  }
  static const std::regex scale(
      std::string("^(") + kNum + R"()\s*\(\s*gal\s*\)\s*/\s*()" + kNum + ")$", kIcase);
  if (!search(value[13], scale, m)) {
    fail(f.name, 14, "Scale Factor = '" + value[13] + "': expected e.g. 7845(gal)/8223790");
  }
  const double num = *parse_number(m[1].str());
  const double den = *parse_number(m[2].str());
  if (den == 0.0) fail(f.name, 14, "Scale Factor '" + value[13] + "' divides by zero");
  const double gal_per_count = num / den;
  const auto max_acc = parse_number(value[14]);
  if (!max_acc) fail(f.name, 15, "Max. Acc. (gal) = '" + value[14] + "': expected a number");
  rec.meta.header_pga = *max_acc;

  // Component: "N-S", "E-W", "U-D" (K-NET) or 1..6 (KiK-net: 1-3 borehole, 4-6 surface);
  // a KiK-net extension (.NS1, .EW2) is more specific than "N-S".
  static const std::array<const char*, 6> kKiknet{"NS1", "EW1", "UD1", "NS2", "EW2", "UD2"};
  std::string dir = upper(value[12]);
  std::erase(dir, '-');
  if (dir.size() == 1 && dir[0] >= '1' && dir[0] <= '6')
    dir = kKiknet[static_cast<std::size_t>(dir[0] - '1')];
  const std::string ext = extension_upper(f.path);
  if (is_knet_component(ext) && ext.starts_with(dir) && ext.size() > dir.size()) dir = ext;
  rec.meta.component = dir;

  // Counts, 8 per line.
  std::vector<double> counts;
  int last_line = 17;
  for (int ln = 18; ln <= f.count(); ++ln) {
    const std::string_view s = f.line(ln);
    if (is_blank(s)) continue;
    const std::size_t before = counts.size();
    if (auto bad = scan_numbers(s, counts, false)) {
      fail(f.name, ln, "expected integer counts, found '" + *bad + "'");
    }
    for (std::size_t k = before; k < counts.size(); ++k) {
      if (counts[k] != std::floor(counts[k])) {
        fail(f.name, ln, "expected integer counts, found " + fmt_g(counts[k]));
      }
    }
    if (counts.size() - before > 8) {
      fail(f.name, ln,
           "expected at most 8 counts per line, found " + std::to_string(counts.size() - before));
    }
    last_line = ln;
  }
  if (counts.empty())
    fail(f.name, f.count(), "truncated file: no counts after the 17 header lines");
  // The header gives no NPTS; the duration does, to about a second.
  const double span = rec.dt * static_cast<double>(counts.size() - 1);
  if (span < *duration - 1.0 - rec.dt) {
    fail(f.name, last_line,
         "truncated file: Duration Time(s) = " + value[11] +
             " (line 12) but the counts end after " + fmt_g(span) + " s (" +
             std::to_string(counts.size()) + " samples)");
  }
  if (span > *duration + 1.0 + rec.dt) {
    fail(f.name, last_line,
         "Duration Time(s) = " + value[11] + " (line 12) does not match the data: " +
             std::to_string(counts.size()) + " samples span " + fmt_g(span) + " s");
  }
  double mean = 0.0;
  for (double c : counts) mean += c * gal_per_count;
  mean /= static_cast<double>(counts.size());
  double peak = 0.0;
  rec.accel.resize(counts.size());
  for (std::size_t k = 0; k < counts.size(); ++k) {
    const double gal = counts[k] * gal_per_count - mean;
    peak = std::max(peak, std::abs(gal));
    rec.accel[k] = gal;
  }
  // The header's peak is given to 3 decimals after the same mean removal.
  if (opt.check_header_peak && std::abs(peak - *max_acc) > 5.0e-4 + 1.0e-9 * peak) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "Max. Acc. (gal) = %s but the data give max |acc| = %.4f gal after mean "
                  "removal: expected them equal to 3 decimals (wrong Scale Factor or corrupt data)",
                  value[14].c_str(), peak);
    fail(f.name, 15, buf);
  }
  char log[200];
  std::snprintf(log, sizeof log,
                "knet: acc [gal] = counts x %s, mean %.6g gal removed; max |acc| %.3f gal",
                value[13].c_str(), mean, peak);
  rec.meta.processing.emplace_back(log);
  set_accel_unit(rec.meta, AccelUnit::kGal);
  double factor = kGalToMps2;
  if (opt.unit) factor = accel_factor(rec.meta, opt.unit, opt);  // the user's word wins
  convert(rec.accel, factor);
  return rec;
}

}  // namespace embank::seismic::detail
