// Reading and writing ground-motion records (embank/seismic/io.h): format detection and the
// dispatch to the reader of each format, one file each:
//  - io_peer.cpp: PEER NGA .AT2/.VT2/.DT2,
//  - io_knet.cpp: K-NET / KiK-net ASCII,
//  - io_cosmos.cpp: COSMOS Strong Motion Data Format v1.20 (V1/V2),
//  - io_smc.cpp: USGS SMC,
//  - io_text.cpp: plain text / CSV, and write_record (embank's own text).
// What they share is in io_common.h. The layouts are described in docs/seismic-records.md;
// the sources of each are cited in its file. Every malformed input is an InputError naming
// the file and the line.

#include "embank/seismic/io.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <regex>
#include <string>
#include <string_view>
#include <vector>

#include "embank/core/error.h"
#include "io_common.h"

namespace embank::seismic {

using namespace detail;

namespace {

// Format detection.

bool all_integers(std::string_view s, std::size_t want) {
  std::vector<double> v;
  if (scan_numbers(s, v, false) || v.size() != want) return false;
  return std::all_of(v.begin(), v.end(), [](double x) { return x == std::floor(x); });
}

bool looks_smc(const TextFile& f) {
  static const std::regex first(R"(^\s*\d{1,2}\s+\S)");
  if (f.count() < 27) return false;
  std::cmatch m;
  if (!search(f.line(1), first, m)) return false;
  for (int ln = 12; ln <= 17; ++ln) {
    if (!all_integers(f.line(ln), 8)) return false;
  }
  for (int ln = 18; ln <= 27; ++ln) {
    std::vector<double> v;
    if (scan_numbers(f.line(ln), v, true) || v.size() != 5) return false;
  }
  return true;
}

bool looks_peer(const TextFile& f) {
  static const std::regex quantity(R"((acceleration|velocity|displacement)\b.*\bunits?\s+of\b)",
                                   kIcase);
  if (f.count() < 4 || !parse_npts_dt(f.line(4))) return false;
  std::cmatch m;
  return contains_icase(f.line(1), "PEER") || search(f.line(3), quantity, m);
}

std::string sniff(const TextFile& f) {
  const bool empty = std::all_of(f.lines.begin(), f.lines.end(), is_blank);
  if (empty) fail(f.name, 1, "empty file: expected a ground-motion record");
  const std::string_view first = trim(f.line(1));
  if (first.starts_with("Origin Time")) return "knet";
  static const std::regex cosmos(R"(\(\s*format\s+v\s*\d)", kIcase);
  std::cmatch m;
  if (search(first, cosmos, m)) return "cosmos-v2";
  if (looks_smc(f)) return "usgs-smc";
  if (looks_peer(f)) return "peer-at2";
  // Plain text: at least one row of numbers, else the layout is unknown.
  for (int ln = 1; ln <= f.count(); ++ln) {
    const std::string_view s = trim(f.line(ln));
    if (s.empty() || is_comment(s)) continue;
    std::vector<double> v;
    if (!scan_numbers(s, v, false) && !v.empty()) {
      const std::string ext = lower(f.path.extension().string());
      return (ext == ".csv" || s.find(',') != std::string_view::npos) ? "csv" : "text";
    }
  }
  fail(f.name, 1,
       "unknown layout: no PEER NGA, K-NET/KiK-net, COSMOS V2 or USGS SMC header and no rows "
       "of numbers; expected one of the formats in docs/seismic-records.md");
}

Record read_loaded(const TextFile& f, const ReadOptions& opt) {
  const std::string format = opt.format.empty() ? sniff(f) : opt.format;
  if (std::all_of(f.lines.begin(), f.lines.end(), is_blank)) {
    fail(f.name, 1, "empty file: expected a ground-motion record");
  }
  Record rec;
  if (format == "peer-at2")
    rec = read_peer(f, opt);
  else if (format == "knet")
    rec = read_knet(f, opt);
  else if (format == "cosmos-v2")
    rec = read_cosmos(f, opt);
  else if (format == "usgs-smc")
    rec = read_smc(f, opt);
  else if (format == "text" || format == "csv")
    rec = read_text(f, opt, format);
  else {
    throw InputError(f.name, 0, "format",
                     "unknown format '" + format +
                         "': expected peer-at2, knet, cosmos-v2, usgs-smc, text or csv");
  }
  const bool chooses = format == "cosmos-v2" || format == "text" || format == "csv";
  if (!chooses && !opt.component.empty() && lower(rec.meta.component) != lower(opt.component)) {
    throw InputError(
        f.name, 0, "component",
        "the file holds component '" + rec.meta.component + "', not '" + opt.component + "'");
  }
  return rec;
}

}  // namespace

Record read_record(const std::filesystem::path& file, const ReadOptions& opt) {
  TextFile f = load(file);
  const std::string format = opt.format.empty() ? sniff(f) : opt.format;
  if (format == "knet" && !opt.component.empty()) {
    // A K-NET file holds one component; another of the same set is a sibling file.
    if (extension_upper(file) != upper(opt.component)) {
      Record own_rec = read_knet(f, opt);
      if (upper(own_rec.meta.component) != upper(opt.component)) {
        const auto sib = knet_sibling(file, opt.component);
        if (!sib) {
          throw InputError(
              f.name, 0, "component",
              "no component '" + opt.component + "': this file holds " + own_rec.meta.component +
                  " and " + fs::path(file).replace_extension("." + upper(opt.component)).string() +
                  " does not exist");
        }
        ReadOptions o = opt;
        o.format = "knet";
        o.component.clear();
        return read_record(*sib, o);
      }
      return own_rec;
    }
  }
  ReadOptions o = opt;
  o.format = format;
  return read_loaded(f, o);
}

std::vector<Record> read_components(const std::filesystem::path& file, const ReadOptions& opt) {
  TextFile f = load(file);
  const std::string format = opt.format.empty() ? sniff(f) : opt.format;
  ReadOptions o = opt;
  o.format = format;
  o.component.clear();
  std::vector<Record> out;
  if (format == "knet" && is_knet_component(extension_upper(file))) {
    for (const char* c : kKnetComponents) {
      if (const auto sib = knet_sibling(file, c)) out.push_back(read_record(*sib, o));
    }
    return out;
  }
  if (format == "cosmos-v2") return read_cosmos_channels(f, o);
  out.push_back(read_loaded(f, o));
  return out;
}

std::string sniff_format(const std::filesystem::path& file) { return sniff(load(file)); }

}  // namespace embank::seismic
