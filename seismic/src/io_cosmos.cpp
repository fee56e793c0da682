// The COSMOS V1/V2 reader (COSMOS Strong Motion Data Format v1.20, COSMOS, 2001): text header
// whose first line says how many text lines follow, integer and real headers each introduced
// by a line stating their count and Fortran format, comment lines starting with "|", then
// data blocks each introduced by a line with the count, quantity, units code and format. A
// file may hold several channels, one after the other. Layout in docs/seismic-records.md.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <regex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "embank/core/error.h"
#include "io_common.h"

namespace embank::seismic::detail {
namespace {

struct CosmosBlock {
  Quantity quantity = Quantity::kAcceleration;
  int unit_code = 0;
  std::vector<double> values;
  int header_line = 0;
};

struct CosmosChannel {
  int first_line = 0;
  std::string kind;  // text before "(Format", e.g. "Corrected acceleration"
  std::vector<std::string_view> text;
  std::vector<std::optional<double>> ints, reals;
  double null_int = -999.0, null_real = -999.0;
  std::vector<CosmosBlock> blocks;
  int real_header_line = 0;

  std::optional<double> int_at(std::size_t k) const {  // 1-based, as the specification numbers
    if (k == 0 || k > ints.size() || !ints[k - 1] || *ints[k - 1] == null_int) return std::nullopt;
    return ints[k - 1];
  }
  std::optional<double> real_at(std::size_t k) const {
    if (k == 0 || k > reals.size() || !reals[k - 1] || *reals[k - 1] == null_real)
      return std::nullopt;
    return reals[k - 1];
  }
};

struct FortranFormat {
  int per_line = 0;
  int width = 0;
};

std::optional<FortranFormat> parse_format(std::string_view s) {
  static const std::regex re(R"(format\s*=\s*\(\s*(\d{1,4})\s*[IFEG]\s*(\d{1,3})(?:\.\d+)?\s*\))",
                             kIcase);
  std::cmatch m;
  if (!search(s, re, m)) return std::nullopt;
  return FortranFormat{std::stoi(m[1].str()), std::stoi(m[2].str())};
}

// Reads `count` values laid out `fmt.per_line` per line in fields of `fmt.width` starting at
// line `ln`; returns the line after them.
int read_fixed_block(const TextFile& f, int ln, std::size_t count, const FortranFormat& fmt,
                     std::vector<std::optional<double>>& out, const std::string& what,
                     int header_line) {
  std::size_t left = count;
  while (left > 0) {
    if (ln > f.count()) {
      fail(f.name, f.count(),
           "truncated file: " + what + " (line " + std::to_string(header_line) + ") ends after " +
               std::to_string(count - left) + " of " + std::to_string(count) + " values");
    }
    const int n =
        static_cast<int>(std::min<std::size_t>(left, static_cast<std::size_t>(fmt.per_line)));
    auto v = fixed_fields(f.line(ln), fmt.width, n, f.name, ln);
    out.insert(out.end(), v.begin(), v.end());
    left -= static_cast<std::size_t>(n);
    ++ln;
  }
  return ln;
}

std::vector<CosmosChannel> parse_cosmos(const TextFile& f) {
  static const std::regex first_re(
      R"(^(.*?)\(\s*format\s+v\s*[\d.]+\s+with\s+(\d+)\s+text\s+lines)", kIcase);
  static const std::regex unknown_re(
      std::string(R"(unknown.*:\s*()") + kNum + R"()\s*,\s*()" + kNum + ")", kIcase);
  static const std::regex int_re(R"(^\s*(\d+)\s+integer-header\s+values\s+follow)", kIcase);
  static const std::regex real_re(R"(^\s*(\d+)\s+real-header\s+values\s+follow)", kIcase);
  static const std::regex comment_re(R"(^\s*(\d+)\s+comment\s+line)", kIcase);
  static const std::regex data_re(R"(^\s*(\d+)\s+(?:(acc|vel|dis)\w*\s+(?:pts|points|values))"
                                  R"(|(?:pts|points|values)\s+of\s+(acc|vel|dis)\w*))",
                                  kIcase);
  static const std::regex units_re(R"(\((\d+)\))");
  static const std::regex end_re(R"(^\s*end-of-data)", kIcase);

  std::vector<CosmosChannel> channels;
  int ln = 1;
  while (ln <= f.count()) {
    if (is_blank(f.line(ln))) {
      ++ln;
      continue;
    }
    CosmosChannel ch;
    ch.first_line = ln;
    std::cmatch m;
    if (!search(f.line(ln), first_re, m)) {
      fail(f.name, ln,
           "expected a COSMOS text header line like 'Corrected acceleration "
           "(Format v01.20 with 13 text lines)'");
    }
    ch.kind = collapse_spaces(m[1].str());
    const int ntext = static_cast<int>(to_count(m[2].str(), f.name, ln));
    if (ntext < 1 || ln + ntext > f.count()) {
      fail(f.name, ln, "truncated file: expected " + std::to_string(ntext) + " text header lines");
    }
    for (int k = 0; k < ntext; ++k) {
      const std::string_view t = f.line(ln + k);
      ch.text.push_back(t);
      if (search(t, unknown_re, m)) {
        ch.null_int = *parse_number(m[1].str());
        ch.null_real = *parse_number(m[2].str());
      }
    }
    ln += ntext;
    // Integer header.
    if (!search(f.line(ln), int_re, m)) {
      fail(f.name, ln, "expected 'N Integer-header values follow on M lines, Format= (10I8)'");
    }
    const std::size_t nint = to_count(m[1].str(), f.name, ln);
    const auto ifmt = parse_format(f.line(ln));
    if (!ifmt || ifmt->per_line < 1 || ifmt->width < 1)
      fail(f.name, ln, "expected 'Format= (nIw)'");
    ln = read_fixed_block(f, ln + 1, nint, *ifmt, ch.ints, "integer header", ln);
    // Real header.
    if (ln > f.count() || !search(f.line(ln), real_re, m)) {
      fail(f.name, std::min(ln, f.count()),
           "expected 'N Real-header values follow on M lines, Format= (5F15.6)'");
    }
    ch.real_header_line = ln;
    const std::size_t nreal = to_count(m[1].str(), f.name, ln);
    const auto rfmt = parse_format(f.line(ln));
    if (!rfmt || rfmt->per_line < 1 || rfmt->width < 1)
      fail(f.name, ln, "expected 'Format= (nFw.d)'");
    ln = read_fixed_block(f, ln + 1, nreal, *rfmt, ch.reals, "real header", ln);
    // Comments.
    if (ln > f.count() || !search(f.line(ln), comment_re, m)) {
      fail(f.name, std::min(ln, f.count()),
           "expected 'N Comment line(s) follow, each starting with a \"|\"'");
    }
    const int ncom = static_cast<int>(to_count(m[1].str(), f.name, ln));
    for (int k = 1; k <= ncom; ++k) {
      if (ln + k > f.count())
        fail(f.name, f.count(),
             "truncated file: expected " + std::to_string(ncom) + " comment lines");
      if (!trim(f.line(ln + k)).starts_with('|')) {
        fail(f.name, ln + k,
             "expected comment line " + std::to_string(k) + " of " + std::to_string(ncom) +
                 " to start with '|'");
      }
    }
    ln += ncom + 1;
    // Data blocks, until the next channel or the end.
    while (ln <= f.count()) {
      const std::string_view s = f.line(ln);
      if (is_blank(s) || search(s, end_re, m)) {
        ++ln;
        continue;
      }
      if (search(s, first_re, m)) break;  // next channel
      if (!search(s, data_re, m)) {
        if (ch.blocks.empty()) {
          fail(f.name, ln,
               "expected a data line like '8000 acceleration pts, approx 40 secs, "
               "units=cm/sec2(04), Format=(8F10.5)'");
        }
        fail(f.name, ln,
             "the data do not match the count stated at line " +
                 std::to_string(ch.blocks.back().header_line) + ": expected " +
                 std::to_string(ch.blocks.back().values.size()) +
                 " values, then 'End-of-data' or the next block");
      }
      CosmosBlock b;
      b.header_line = ln;
      const std::size_t npts = to_count(m[1].str(), f.name, ln);
      const std::string q = lower(m[2].matched ? m[2].str() : m[3].str());
      b.quantity = q == "vel"   ? Quantity::kVelocity
                   : q == "dis" ? Quantity::kDisplacement
                                : Quantity::kAcceleration;
      std::cmatch u;
      const std::string tail(s.substr(static_cast<std::size_t>(m.length(0))));
      const auto units_at = tail.find("units");
      if (units_at != std::string::npos &&
          std::regex_search(tail.c_str() + units_at, u, units_re)) {
        b.unit_code = static_cast<int>(to_count(u[1].str(), f.name, ln));
      }
      const auto dfmt = parse_format(s);
      std::vector<std::optional<double>> vals;
      if (dfmt && dfmt->per_line > 0 && dfmt->width > 0) {
        ln = read_fixed_block(f, ln + 1, npts, *dfmt, vals, "the data block", b.header_line);
      } else {
        ++ln;
        std::vector<double> v;
        while (v.size() < npts && ln <= f.count()) {
          if (auto bad = scan_numbers(f.line(ln), v, true)) {
            fail(f.name, ln, "expected a number, found '" + *bad + "'");
          }
          ++ln;
        }
        if (v.size() != npts) {
          fail(f.name, ln - 1,
               "the data block at line " + std::to_string(b.header_line) + " states " +
                   std::to_string(npts) + " values, found " + std::to_string(v.size()));
        }
        for (double x : v) vals.emplace_back(x);
      }
      b.values.reserve(vals.size());
      for (std::size_t k = 0; k < vals.size(); ++k) {
        if (!vals[k]) {
          fail(f.name, b.header_line,
               "value " + std::to_string(k + 1) + " of the data block is blank");
        }
        b.values.push_back(*vals[k]);
      }
      ch.blocks.push_back(std::move(b));
    }
    if (ch.blocks.empty())
      fail(f.name, f.count(), "truncated file: no data block after the headers");
    channels.push_back(std::move(ch));
  }
  if (channels.empty()) fail(f.name, 1, "empty file: expected a COSMOS record");
  return channels;
}

std::string cosmos_orientation(const CosmosChannel& ch) {
  // Int(54): orientation in degrees from north (0-360) or a code of COSMOS Table 11.
  if (const auto o = ch.int_at(54)) {
    const int v = static_cast<int>(*o);
    if (v >= 0 && v <= 360) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "%03d", v);
      return buf;
    }
    switch (v) {
      case 400:
        return "Up";
      case 401:
        return "Down";
      case 402:
        return "Vert";
      case 500:
        return "Radl";
      case 501:
        return "Tran";
      case 600:
        return "Long";
      case 601:
        return "Tang";
      case 700:
        return "H1";
      case 701:
        return "H2";
      default:
        break;
    }
  }
  static const std::regex chan(R"(sta\s+chan\s+\S+\s*:\s*([^(]*?)\s*(?:\(|$))", kIcase);
  std::cmatch m;
  if (ch.text.size() >= 9 && search(ch.text[8], chan, m)) return collapse_spaces(m[1].str());
  return "";
}

std::string cosmos_channel_number(const CosmosChannel& ch) {
  static const std::regex chan(R"(sta\s+chan\s+(\d+))", kIcase);
  std::cmatch m;
  if (ch.text.size() >= 9 && search(ch.text[8], chan, m)) return m[1].str();
  if (const auto c = ch.int_at(50)) return std::to_string(static_cast<long>(*c));
  return "";
}

Record cosmos_record(const TextFile& f, const CosmosChannel& ch, const ReadOptions& opt) {
  if (contains_icase(ch.kind, "raw") || contains_icase(ch.kind, "counts")) {
    fail(f.name, ch.first_line,
         "COSMOS V0 raw counts ('" + ch.kind + "'): expected a V1 or V2 file in physical units");
  }
  // The acceleration block when there is one (V2 files carry velocity and displacement too).
  const CosmosBlock* block = &ch.blocks.front();
  for (const auto& b : ch.blocks) {
    if (b.quantity == Quantity::kAcceleration) {
      block = &b;
      break;
    }
  }
  Record rec;
  rec.meta.format = "cosmos-v2";
  rec.meta.source = f.path;
  rec.meta.quantity = block->quantity;
  // Sample interval: Real(62), in ms; else "at 0.005 sec" on the data line.
  if (const auto ms = ch.real_at(62)) {
    rec.dt = *ms * 1.0e-3;
  } else {
    static const std::regex at(std::string(R"(\bat\s+()") + kNum + R"()\s*sec)", kIcase);
    std::cmatch m;
    if (search(f.line(block->header_line), at, m)) rec.dt = *parse_number(m[1].str());
  }
  if (!(rec.dt > 0.0)) {
    fail(f.name, ch.real_header_line,
         "Real-header value 62 (sample interval, ms) is unknown or <= 0 and the data line states "
         "no interval: expected dt > 0");
  }
  rec.accel = block->values;
  // Units, COSMOS Table 2.
  const int code = block->unit_code;
  if (rec.meta.quantity == Quantity::kAcceleration) {
    std::optional<AccelUnit> unit;
    if (code == 2) unit = AccelUnit::kG;
    if (code == 4 || code == 10) unit = AccelUnit::kGal;
    if (!unit && !opt.unit) {
      fail(f.name, block->header_line,
           "units code (" + std::to_string(code) + "): expected 02 (g), 04 (cm/sec2) or 10 (gal)");
    }
    convert(rec.accel, accel_factor(rec.meta, unit, opt));
  } else {
    std::string name;
    const bool vel = rec.meta.quantity == Quantity::kVelocity;
    const char* spelling = code == 5 && vel    ? "cm/s"
                           : code == 6 && !vel ? "cm"
                           : code == 8 && vel  ? "in/s"
                           : code == 9 && !vel ? "in"
                                               : "";
    const auto factor = kinematic_unit_factor(rec.meta.quantity, spelling, name);
    if (!factor) {
      fail(f.name, block->header_line,
           "units code (" + std::to_string(code) + ") for " + quantity_name(rec.meta.quantity) +
               ": expected 05 (cm/sec), 06 (cm), 08 (in/sec) or 09 (in)");
    }
    rec.meta.file_unit_name = name;
    convert(rec.accel, *factor);
  }
  // Names: line 2 event, line 5 station code, line 8 start time, Int(54) orientation.
  std::cmatch m;
  if (ch.text.size() >= 2) {
    std::string ev = collapse_spaces(ch.text[1]);
    if (ev.starts_with("Record of ")) ev = ev.substr(10);
    rec.meta.event = ev;
  }
  static const std::regex code_re(R"(code\s*:\s*(\S+))", kIcase);
  if (ch.text.size() >= 5 && search(ch.text[4], code_re, m)) rec.meta.station = m[1].str();
  static const std::regex start_re(R"(rcrd\s+start\s+time\s*:\s*(.*?)\s*(?:\(q=|$))", kIcase);
  if (ch.text.size() >= 8 && search(ch.text[7], start_re, m)) rec.meta.start_time = m[1].str();
  rec.meta.component = cosmos_orientation(ch);
  if (const auto peak = ch.real_at(64)) rec.meta.header_pga = std::abs(*peak);
  return rec;
}

}  // namespace

Record read_cosmos(const TextFile& f, const ReadOptions& opt) {
  const auto channels = parse_cosmos(f);
  if (opt.component.empty()) return cosmos_record(f, channels.front(), opt);
  for (const auto& ch : channels) {
    if (lower(cosmos_orientation(ch)) == lower(opt.component) ||
        cosmos_channel_number(ch) == opt.component) {
      return cosmos_record(f, ch, opt);
    }
  }
  std::string have;
  for (const auto& ch : channels) have += (have.empty() ? "" : ", ") + cosmos_orientation(ch);
  throw InputError(f.name, 0, "component",
                   "no channel '" + opt.component + "' in the file: it has " + have);
}

std::vector<Record> read_cosmos_channels(const TextFile& f, const ReadOptions& opt) {
  std::vector<Record> out;
  for (const auto& ch : parse_cosmos(f)) out.push_back(cosmos_record(f, ch, opt));
  return out;
}

}  // namespace embank::seismic::detail
