// Readers and the writer of ground-motion records (embank/seismic/io.h). The layouts are
// described in docs/seismic-records.md; the sources of each are cited at its reader:
//  - PEER NGA .AT2/.VT2/.DT2: four header lines, NPTS and DT in line 4 in several layouts
//    (../shared/docs/validation.md item 10), values in reading order, any count per line.
//  - K-NET / KiK-net ASCII (NIED, www.kyoshin.bosai.go.jp): 17 header lines, key in
//    columns 1-18 and value from column 19, integer counts, acc [gal] = counts x Scale Factor,
//    then the mean removed; the Record Time is JST and 15 s after the first sample.
//  - COSMOS Strong Motion Data Format v1.20 (COSMOS, 2001): text header whose first line
//    says how many text lines follow, integer and real headers each introduced by a line
//    stating their count and Fortran format, comment lines starting with "|", then data
//    blocks each introduced by a line with the count, quantity, units code and format.
//  - USGS SMC (Converse and Brady, USGS OFR 92-296A; as in the NSMP files): 11 text lines,
//    48 integers (8I10), 50 reals (5E15.7), comment lines starting with "|", then the data in
//    cm/s2, values packed in fixed-width fields that may touch.
//  - Plain text / CSV: anything else with numeric rows (time-value pairs, one value per
//    line, several per line under an NPTS/DT line), comments (#, %, //), a UTF-8 BOM.
// Every malformed input is an InputError naming the file and the line.

#include "embank/seismic/io.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <regex>
#include <sstream>
#include <system_error>
#include <utility>

#include "embank/core/error.h"

namespace embank::seismic {
namespace {

namespace fs = std::filesystem;

constexpr double kGalToMps2 = 0.01;
constexpr std::regex::flag_type kIcase = std::regex::ECMAScript | std::regex::icase;
// A decimal number as Fortran and C write it: "-.1259993E-02", "4096", "0.005", "1.7E+38".
constexpr const char* kNum = R"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eEdD][-+]?\d+)?)";

[[noreturn]] void fail(const std::string& file, int line, const std::string& what) {
  throw InputError(file, line, "", what);
}

std::string fmt_g(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// ------------------------------------------------------------------------------------------
// The file as lines.

struct TextFile {
  std::string name;  // the path as given, for messages
  fs::path path;
  std::unique_ptr<std::string> content;  // heap-held so that `lines` survive moves
  std::vector<std::string_view> lines;   // line k of the file is lines[k - 1], no end of line
  int count() const { return static_cast<int>(lines.size()); }
  std::string_view line(int number) const { return lines[static_cast<std::size_t>(number - 1)]; }
};

TextFile load(const fs::path& file) {
  TextFile f;
  f.name = file.string();
  f.path = file;
  std::error_code ec;
  if (!fs::exists(file, ec)) fail(f.name, 0, "no such file: expected a ground-motion record");
  if (fs::is_directory(file, ec)) fail(f.name, 0, "is a directory: expected a record file");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(f.name, 0, "cannot be opened for reading");
  f.content = std::make_unique<std::string>(std::istreambuf_iterator<char>(in),
                                            std::istreambuf_iterator<char>());
  std::string_view all(*f.content);
  if (all.starts_with("\xEF\xBB\xBF")) all.remove_prefix(3);  // UTF-8 byte-order mark
  // Lines end at "\n", "\r\n" or a lone "\r".
  std::size_t start = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i] == '\n' || all[i] == '\r') {
      f.lines.push_back(all.substr(start, i - start));
      if (all[i] == '\r' && i + 1 < all.size() && all[i + 1] == '\n') ++i;
      start = i + 1;
    }
  }
  if (start < all.size()) f.lines.push_back(all.substr(start));
  return f;
}

// ------------------------------------------------------------------------------------------
// Small text helpers.

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\0'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string collapse_spaces(std::string_view s) {
  std::string out;
  bool space = false;
  for (char c : trim(s)) {
    if (is_space(c)) {
      space = true;
      continue;
    }
    if (space && !out.empty()) out.push_back(' ');
    space = false;
    out.push_back(c);
  }
  return out;
}

bool is_blank(std::string_view s) { return trim(s).empty(); }

bool is_separator(char c) { return is_space(c) || c == ',' || c == ';'; }

std::vector<std::string_view> split_fields(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_separator(s[i])) ++i;
    std::size_t j = i;
    while (j < s.size() && !is_separator(s[j])) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// Parses a number at the start of `s`; returns the characters used (0: none). Accepts a
// leading '+' and a Fortran 'D' exponent, which std::from_chars does not.
std::size_t parse_prefix(std::string_view s, double& v) {
  std::size_t skip = 0;
  if (!s.empty() && s.front() == '+') {
    if (s.size() < 2 || s[1] == '+' || s[1] == '-') return 0;
    skip = 1;
  }
  std::string_view body = s.substr(skip);
  auto [p, ec] = std::from_chars(body.data(), body.data() + body.size(), v);
  if (ec != std::errc()) return 0;
  std::size_t used = static_cast<std::size_t>(p - body.data());
  if (used < body.size() && (body[used] == 'D' || body[used] == 'd')) {
    std::string copy(body);
    copy[used] = 'E';
    auto [q, ec2] = std::from_chars(copy.data(), copy.data() + copy.size(), v);
    if (ec2 != std::errc()) return 0;
    used = static_cast<std::size_t>(q - copy.data());
  }
  if (!std::isfinite(v)) return 0;
  return skip + used;
}

// The whole token as one number.
std::optional<double> parse_number(std::string_view tok) {
  tok = trim(tok);
  if (tok.empty()) return std::nullopt;
  double v = 0.0;
  if (parse_prefix(tok, v) != tok.size()) return std::nullopt;
  return v;
}

std::optional<long> parse_integer(std::string_view tok) {
  const auto v = parse_number(tok);
  if (!v || *v != std::floor(*v) || std::abs(*v) > 9.0e15) return std::nullopt;
  return static_cast<long>(*v);
}

// A count written in a header (number of values, lines, ...).
std::size_t to_count(const std::string& text, const std::string& file, int line) {
  const auto n = parse_integer(text);
  if (!n || *n < 0 || *n > 100000000) fail(file, line, "count '" + text + "': expected 0..1e8");
  return static_cast<std::size_t>(*n);
}

// Appends every number of the line to `out`. With `glued`, two Fortran fixed-width fields
// may touch where the second starts with its sign ("3.7428E-2-2.8797E-2"). Returns the
// first token that is not a number, or nullopt.
std::optional<std::string> scan_numbers(std::string_view s, std::vector<double>& out, bool glued) {
  for (std::string_view tok : split_fields(s)) {
    std::size_t pos = 0;
    while (pos < tok.size()) {
      double v = 0.0;
      const std::size_t used = parse_prefix(tok.substr(pos), v);
      if (used == 0) return std::string(tok);
      const std::size_t next = pos + used;
      if (next < tok.size()) {
        const char c = tok[next];
        const char prev = tok[next - 1];
        if (!(glued && (c == '-' || c == '+') &&
              (std::isdigit(static_cast<unsigned char>(prev)) || prev == '.'))) {
          return std::string(tok);
        }
      }
      out.push_back(v);
      pos = next;
    }
  }
  return std::nullopt;
}

// Fixed-width fields: field k covers columns [k w, (k+1) w). A blank or missing field is
// nullopt; anything else must be a number.
std::vector<std::optional<double>> fixed_fields(std::string_view line, int width, int count,
                                                const std::string& file, int number) {
  std::vector<std::optional<double>> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    const std::size_t a = static_cast<std::size_t>(k * width);
    if (a >= line.size()) {
      out.emplace_back();
      continue;
    }
    const std::string_view field = line.substr(a, static_cast<std::size_t>(width));
    if (is_blank(field)) {
      out.emplace_back();
      continue;
    }
    const auto v = parse_number(field);
    if (!v) {
      fail(file, number,
           "expected a number in columns " + std::to_string(a + 1) + "-" +
               std::to_string(a + static_cast<std::size_t>(width)) + ", found '" +
               std::string(trim(field)) + "'");
    }
    out.push_back(v);
  }
  return out;
}

bool search(std::string_view text, const std::regex& re, std::cmatch& m) {
  return std::regex_search(text.data(), text.data() + text.size(), m, re);
}

bool contains_icase(std::string_view text, std::string_view what) {
  return lower(text).find(lower(what)) != std::string::npos;
}

// ------------------------------------------------------------------------------------------
// Units and header patterns shared by the readers.

struct UnitMatch {
  AccelUnit unit;
  std::size_t position;
};

// The first acceleration unit stated in free text: "(g)", "[g]", "g's", "units of g", "in g",
// "gal", "cm/s2", "cm/sec/sec", "m/s2", "m/s^2"... nullopt when none is stated.
std::optional<AccelUnit> detect_unit(std::string_view text) {
  static const std::array<std::pair<std::regex, AccelUnit>, 5> kPatterns{{
      {std::regex(R"([(\[]\s*g(?:'?s)?\s*[)\]])", kIcase), AccelUnit::kG},
      {std::regex(R"(\b(?:units?(?:\s+(?:of|are|is|in))?\s*[=:]?\s*|in\s+)g(?:'?s)?\b(?![/\w]))",
                  kIcase),
       AccelUnit::kG},
      {std::regex(R"(\bgals?\b)", kIcase), AccelUnit::kGal},
      {std::regex(R"(\bcm\s*/\s*s(?:ec)?(?:\s*\^?\s*2|\*\*2|\s*/\s*s(?:ec)?\b|²))", kIcase),
       AccelUnit::kGal},
      {std::regex(R"(\bm\s*/\s*s(?:ec)?(?:\s*\^?\s*2|\*\*2|\s*/\s*s(?:ec)?\b|²)|\bmps2\b)", kIcase),
       AccelUnit::kMps2},
  }};
  std::optional<UnitMatch> best;
  for (const auto& [re, unit] : kPatterns) {
    std::cmatch m;
    if (search(text, re, m)) {
      const auto pos = static_cast<std::size_t>(m.position(0));
      if (!best || pos < best->position) best = UnitMatch{unit, pos};
    }
  }
  if (!best) return std::nullopt;
  return best->unit;
}

struct NptsDt {
  long npts = 0;
  double dt = 0.0;
};

// NPTS and DT of a PEER-style line, by pattern: "NPTS=  4000, DT= .01000 SEC",
// "NPTS=   4096, DT=   .0100 SEC,", "DT= .0100 SEC, NPTS= 4096", "4096    0.0100    NPTS, DT".
std::optional<NptsDt> parse_npts_dt(std::string_view line) {
  static const std::regex npts_kv(R"(\bNPTS\s*[=:]\s*([-+]?\d+(?:\.0*)?)(?![\d.]))", kIcase);
  static const std::regex dt_kv(std::string(R"(\bDT\s*[=:]\s*()") + kNum + ")", kIcase);
  static const std::regex values_then_names(std::string(R"(^\s*()") + kNum + R"()\s*,?\s+()" +
                                                kNum + R"()\s*,?\s+(NPTS|DT)\s*,?\s*(NPTS|DT)\b)",
                                            kIcase);
  std::cmatch a, b;
  if (search(line, npts_kv, a) && search(line, dt_kv, b)) {
    const auto n = parse_integer(a[1].str());
    const auto dt = parse_number(b[1].str());
    if (n && dt) return NptsDt{*n, *dt};
    return std::nullopt;
  }
  if (search(line, values_then_names, a)) {
    const std::string first = lower(a[3].str());
    if (first == lower(a[4].str())) return std::nullopt;
    const std::string n_text = first == "npts" ? a[1].str() : a[2].str();
    const std::string dt_text = first == "npts" ? a[2].str() : a[1].str();
    const auto n = parse_integer(n_text);
    const auto dt = parse_number(dt_text);
    if (n && dt) return NptsDt{*n, *dt};
  }
  return std::nullopt;
}

// A sample interval stated in free text: "dt = 0.01", "DT: 0.005 s", "time step 0.02",
// "sampling rate 200 Hz", "equal spacing of 0.02 sec".
std::optional<double> detect_dt(std::string_view text) {
  static const std::regex interval(
      std::string(R"(\b(?:dt|delta|time\s*step|sample\s+interval|sampling\s+interval|)"
                  R"(time\s+interval|spacing(?:\s+of)?)\b\s*(?:\(s\)|\[s\])?\s*[=:,]?\s*()") +
          kNum + ")",
      kIcase);
  static const std::regex rate(std::string(R"(\bsampling\s+(?:rate|frequency|freq)\b[^0-9]*()") +
                                   kNum + R"()\s*(?:hz|sps)\b)",
                               kIcase);
  std::cmatch m;
  if (search(text, interval, m)) return parse_number(m[1].str());
  if (search(text, rate, m)) {
    const auto f = parse_number(m[1].str());
    if (f && *f > 0.0) return 1.0 / *f;
  }
  return std::nullopt;
}

std::optional<long> detect_npts(std::string_view text) {
  static const std::regex npts(R"(\bnpts\b\s*[=:]?\s*(\d+)(?![\d.]))", kIcase);
  std::cmatch m;
  if (search(text, npts, m)) return parse_integer(m[1].str());
  return std::nullopt;
}

// Scale factor from a physical unit name to SI for velocity and displacement files; sets
// `name` to embank's name of the unit.
std::optional<double> kinematic_unit_factor(Quantity q, std::string_view unit_text,
                                            std::string& name) {
  struct Known {
    Quantity q;
    const char* spelling;
    const char* name;
    double factor;
  };
  static const std::array<Known, 11> kKnown{{
      {Quantity::kVelocity, "cm/s", "cm/s", 0.01},
      {Quantity::kVelocity, "cm/sec", "cm/s", 0.01},
      {Quantity::kVelocity, "m/s", "m/s", 1.0},
      {Quantity::kVelocity, "m/sec", "m/s", 1.0},
      {Quantity::kVelocity, "in/s", "in/s", 0.0254},
      {Quantity::kVelocity, "in/sec", "in/s", 0.0254},
      {Quantity::kDisplacement, "cm", "cm", 0.01},
      {Quantity::kDisplacement, "m", "m", 1.0},
      {Quantity::kDisplacement, "in", "in", 0.0254},
      {Quantity::kDisplacement, "mm", "mm", 0.001},
      {Quantity::kVelocity, "mm/s", "mm/s", 0.001},
  }};
  const std::string u = lower(collapse_spaces(unit_text));
  for (const auto& k : kKnown) {
    if (k.q == q && u == k.spelling) {
      name = k.name;
      return k.factor;
    }
  }
  return std::nullopt;
}

void set_accel_unit(RecordMetadata& meta, AccelUnit unit) {
  meta.file_unit = unit;
  meta.file_unit_name = unit_name(unit);
}

void convert(std::vector<double>& v, double factor) {
  for (double& x : v) x *= factor;
}

// Applies the user's unit override to an acceleration record read in `file_unit`.
double accel_factor(RecordMetadata& meta, std::optional<AccelUnit> stated, const ReadOptions& opt) {
  const AccelUnit u = opt.unit ? *opt.unit : *stated;
  set_accel_unit(meta, u);
  return unit_to_mps2(u);
}

// Keeps the values of `data` that are `npts` long, or says how the file disagrees.
void check_count(const std::string& file, std::size_t have, long npts, int npts_line, int last_line,
                 int extra_line) {
  const auto want = static_cast<std::size_t>(npts);
  if (have < want) {
    fail(file, last_line,
         "truncated file: NPTS = " + std::to_string(npts) + " (line " + std::to_string(npts_line) +
             ") but the data end after " + std::to_string(have) + " values");
  }
  if (have > want) {
    fail(file, extra_line,
         "NPTS = " + std::to_string(npts) + " (line " + std::to_string(npts_line) +
             ") does not match the data: value " + std::to_string(want + 1) +
             " is here; expected exactly " + std::to_string(npts) + " values");
  }
}

// Reads numbers from lines [first, last] in reading order, remembering the line on which
// value `mark` (0-based) appears.
struct Values {
  std::vector<double> v;
  int last_line = 0;
  int mark_line = 0;
};

Values read_values(const TextFile& f, int first, int last, bool glued, std::size_t mark) {
  Values out;
  out.last_line = std::max(first - 1, 0);
  for (int ln = first; ln <= last; ++ln) {
    const std::string_view s = f.line(ln);
    if (is_blank(s)) continue;
    const std::size_t before = out.v.size();
    if (auto bad = scan_numbers(s, out.v, glued)) {
      fail(f.name, ln, "expected a number, found '" + *bad + "'");
    }
    if (before <= mark && out.v.size() > mark) out.mark_line = ln;
    out.last_line = ln;
  }
  return out;
}

// ------------------------------------------------------------------------------------------
// Sniffing.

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

bool is_comment(std::string_view s) {
  return s.starts_with('#') || s.starts_with('%') || s.starts_with("//");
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

// ------------------------------------------------------------------------------------------
// PEER NGA .AT2 / .VT2 / .DT2.

// Line 2: "EVENT DATE, STATION, COMPONENT (AGENCY)" with commas inside the event allowed.
void peer_names(std::string_view line, RecordMetadata& meta) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      parts.push_back(collapse_spaces(line.substr(start, i - start)));
      start = i + 1;
    }
  }
  std::erase_if(parts, [](const std::string& p) { return p.empty(); });
  if (parts.size() >= 3) {
    std::string comp = parts.back();
    const auto paren = comp.find('(');
    if (paren != std::string::npos) comp = collapse_spaces(comp.substr(0, paren));
    meta.component = comp;
    meta.station = parts[parts.size() - 2];
    std::string event;
    for (std::size_t i = 0; i + 2 < parts.size(); ++i) event += (i ? ", " : "") + parts[i];
    meta.event = event;
  } else if (parts.size() == 2) {
    meta.event = parts[0];
    meta.station = parts[1];
  } else if (parts.size() == 1) {
    meta.event = parts[0];
  }
}

Record read_peer(const TextFile& f, const ReadOptions& opt) {
  if (f.count() < 4) {
    fail(f.name, f.count(),
         "truncated header: expected 4 PEER NGA header lines, found " + std::to_string(f.count()));
  }
  Record rec;
  rec.meta.format = "peer-at2";
  rec.meta.source = f.path;
  const auto nd = parse_npts_dt(f.line(4));
  if (!nd) {
    fail(f.name, 4,
         "expected NPTS and DT, e.g. 'NPTS=  4000, DT= .01000 SEC' or '4096 0.0100 NPTS, DT', "
         "found '" +
             std::string(trim(f.line(4))) + "'");
  }
  if (nd->npts <= 0) fail(f.name, 4, "NPTS = " + std::to_string(nd->npts) + ": expected > 0");
  if (!(nd->dt > 0.0))
    fail(f.name, 4, "DT = " + fmt_g(nd->dt) + ": expected a sample interval > 0 s");
  rec.dt = nd->dt;
  peer_names(f.line(2), rec.meta);

  // Line 3: "ACCELERATION TIME HISTORY IN UNITS OF G", "VELOCITY ... IN UNITS OF CM/SEC".
  static const std::regex what(R"(^\s*(acceleration|velocity|displacement)\b)", kIcase);
  static const std::regex units(R"(\bunits?\s+of\s+([A-Za-z0-9/^*.]+(?:\s*/\s*[A-Za-z0-9^]+)*))",
                                kIcase);
  std::cmatch m;
  Quantity q = Quantity::kAcceleration;
  const std::string ext = lower(f.path.extension().string());
  if (search(f.line(3), what, m)) {
    const std::string w = lower(m[1].str());
    q = w == "velocity"       ? Quantity::kVelocity
        : w == "displacement" ? Quantity::kDisplacement
                              : Quantity::kAcceleration;
  } else if (ext == ".vt2") {
    q = Quantity::kVelocity;
  } else if (ext == ".dt2") {
    q = Quantity::kDisplacement;
  }
  rec.meta.quantity = q;
  std::string unit_text = search(f.line(3), units, m) ? m[1].str() : std::string();
  while (!unit_text.empty() && (unit_text.back() == '.' || unit_text.back() == ','))
    unit_text.pop_back();

  Values data = read_values(f, 5, f.count(), true, static_cast<std::size_t>(nd->npts));
  check_count(f.name, data.v.size(), nd->npts, 4, data.last_line, data.mark_line);
  rec.accel = std::move(data.v);

  if (q == Quantity::kAcceleration) {
    std::optional<AccelUnit> stated;
    if (!unit_text.empty()) {
      const std::string u = lower(unit_text);
      if (u == "g" || u == "g's") {
        stated = AccelUnit::kG;
      } else {
        stated = detect_unit("(" + unit_text + ")");
        if (!stated) stated = detect_unit(unit_text);
      }
      if (!stated && !opt.unit) {
        fail(f.name, 3,
             "unknown acceleration unit '" + unit_text + "': expected G, CM/S/S or M/S/S");
      }
    }
    if (!stated && !opt.unit) {
      fail(f.name, 3, "no unit stated ('... IN UNITS OF G'): give the unit (g, gal or m/s2)");
    }
    convert(rec.accel, accel_factor(rec.meta, stated, opt));
  } else {
    std::string name;
    const auto factor = kinematic_unit_factor(q, unit_text, name);
    if (!factor) {
      fail(f.name, 3,
           "unknown " + quantity_name(q) + " unit '" + unit_text + "': expected " +
               (q == Quantity::kVelocity ? "CM/SEC or M/SEC" : "CM or M"));
    }
    rec.meta.file_unit_name = name;
    convert(rec.accel, *factor);
  }
  return rec;
}

// ------------------------------------------------------------------------------------------
// K-NET / KiK-net ASCII.

constexpr std::array<const char*, 9> kKnetComponents{"NS",  "EW",  "UD",  "NS1", "EW1",
                                                     "UD1", "NS2", "EW2", "UD2"};

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// ".NS1" -> "NS1".
std::string extension_upper(const fs::path& p) {
  const std::string e = p.extension().string();
  return upper(e.empty() ? e : e.substr(1));
}

bool is_knet_component(const std::string& ext_upper) {
  return std::any_of(kKnetComponents.begin(), kKnetComponents.end(),
                     [&](const char* c) { return ext_upper == c; });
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

// ------------------------------------------------------------------------------------------
// USGS SMC.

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

// ------------------------------------------------------------------------------------------
// COSMOS V1/V2 (format v01.20).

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

// ------------------------------------------------------------------------------------------
// Plain text and CSV.

struct Row {
  int line = 0;
  std::vector<double> v;
};

std::string_view strip_comment(std::string_view s) {
  s = trim(s);
  if (s.starts_with("//"))
    s.remove_prefix(2);
  else if (s.starts_with('#') || s.starts_with('%'))
    s.remove_prefix(1);
  return trim(s);
}

std::vector<std::string> split_names(std::string_view s) {
  const bool table = s.find_first_of(",;\t") != std::string_view::npos;
  std::vector<std::string> out;
  if (!table) {
    for (auto t : split_fields(s)) out.emplace_back(t);
    return out;
  }
  std::size_t start = 0;
  for (std::size_t i = 0; i <= s.size(); ++i) {
    if (i == s.size() || s[i] == ',' || s[i] == ';' || s[i] == '\t') {
      const std::string name(trim(s.substr(start, i - start)));
      if (!name.empty()) out.push_back(name);
      start = i + 1;
    }
  }
  return out;
}

bool strictly_increasing(const std::vector<Row>& rows, std::size_t col) {
  if (rows.size() < 3) return false;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (!(rows[k].v[col] > rows[k - 1].v[col])) return false;
  }
  return true;
}

Record read_text(const TextFile& f, const ReadOptions& opt, const std::string& format) {
  Record rec;
  rec.meta.format = format;
  rec.meta.source = f.path;
  std::vector<std::pair<int, std::string_view>> header;  // comments and free text, in order
  int last_text_line = 0;                                // last non-comment text line before data
  std::vector<Row> rows;
  int end_marker = 0;
  for (int ln = 1; ln <= f.count(); ++ln) {
    const std::string_view s = trim(f.line(ln));
    if (s.empty()) continue;
    if (is_comment(s)) {
      header.emplace_back(ln, strip_comment(s));
      continue;
    }
    if (end_marker) {
      fail(f.name, ln,
           "data after the end marker at line " + std::to_string(end_marker) +
               ": expected nothing more");
    }
    const auto fields = split_fields(s);
    Row row{ln, {}};
    std::string_view bad;
    for (auto tok : fields) {
      if (auto v = parse_number(tok))
        row.v.push_back(*v);
      else if (bad.empty())
        bad = tok;
    }
    if (bad.empty()) {
      rows.push_back(std::move(row));
      continue;
    }
    if (rows.empty()) {
      header.emplace_back(ln, s);
      last_text_line = ln;
      continue;
    }
    if (row.v.empty() && contains_icase(s, "end")) {  // "*** End Data ***"
      end_marker = ln;
      continue;
    }
    fail(f.name, ln, "expected a number, found '" + std::string(bad) + "'");
  }
  if (rows.empty()) {
    fail(f.name, std::max(f.count(), 1), "no data: expected rows of numbers after the header");
  }

  // What the header says.
  std::string all_text;
  std::optional<NptsDt> keyword;  // an NPTS/DT line: values follow in reading order
  int keyword_line = 0;
  std::optional<double> header_dt;
  std::optional<long> header_npts;
  int header_dt_line = 0, header_npts_line = 0;
  const bool embank = !header.empty() && header.front().first == 1 &&
                      header.front().second.starts_with("embank record");
  std::optional<AccelUnit> embank_unit;
  std::string embank_unit_name;
  for (const auto& [ln, text] : header) {
    all_text.append(text).push_back('\n');
    if (embank) {
      // embank's own header (write_record): "key: value" lines.
      const auto colon = text.find(':');
      if (colon == std::string_view::npos) continue;
      const std::string key(trim(text.substr(0, colon)));
      const std::string val(trim(text.substr(colon + 1)));
      if (key == "station") {
        rec.meta.station = val;
      } else if (key == "event") {
        rec.meta.event = val;
      } else if (key == "component") {
        rec.meta.component = val;
      } else if (key == "start_time") {
        rec.meta.start_time = val;
      } else if (key == "pretrigger_s") {
        rec.meta.pretrigger_s = parse_number(val).value_or(0.0);
      } else if (key == "header_pga") {
        rec.meta.header_pga = parse_number(val).value_or(0.0);
      } else if (key == "processing") {
        rec.meta.processing.push_back(val);
      } else if (key == "quantity") {
        rec.meta.quantity = val == "velocity"       ? Quantity::kVelocity
                            : val == "displacement" ? Quantity::kDisplacement
                                                    : Quantity::kAcceleration;
      } else if (key == "unit") {
        embank_unit_name = val;
        if (val == "g" || val == "gal" || val == "m/s2") embank_unit = parse_unit(val);
      } else if (key == "dt") {
        header_dt = parse_number(val);
        header_dt_line = ln;
      } else if (key == "npts") {
        header_npts = parse_integer(val);
        header_npts_line = ln;
      }
      continue;
    }
    if (!keyword) {
      if (auto nd = parse_npts_dt(text)) {
        keyword = nd;
        keyword_line = ln;
        continue;
      }
    }
    if (!header_dt) {
      if ((header_dt = detect_dt(text))) header_dt_line = ln;
    }
    if (!header_npts) {
      if ((header_npts = detect_npts(text))) header_npts_line = ln;
    }
  }
  if (keyword) {
    header_npts = keyword->npts;
    header_npts_line = keyword_line;
    header_dt = keyword->dt;
    header_dt_line = keyword_line;
  }

  // Column names: the text line just before the data, with as many names as the data has
  // columns and no number among them.
  std::vector<std::string> names;
  int names_line = 0;
  if (last_text_line && !keyword) {
    const std::string_view s = trim(f.line(last_text_line));
    bool between = false;  // only comments or blanks may separate names and data
    for (int ln = last_text_line + 1; ln < rows.front().line; ++ln) {
      const std::string_view t = trim(f.line(ln));
      if (!t.empty() && !is_comment(t)) between = true;
    }
    auto candidate = split_names(s);
    const bool numeric_free =
        std::none_of(candidate.begin(), candidate.end(),
                     [](const std::string& n) { return parse_number(n).has_value(); });
    if (!between && candidate.size() == rows.front().v.size() && candidate.size() >= 2) {
      if (numeric_free) {
        names = std::move(candidate);
        names_line = last_text_line;
        all_text.append(s).push_back('\n');
      } else {
        // Same shape as the data, mostly numbers: a corrupt first data row, not a header.
        std::size_t numeric = 0;
        std::string bad;
        for (const auto& n : candidate) {
          if (parse_number(n))
            ++numeric;
          else if (bad.empty())
            bad = n;
        }
        if (2 * numeric >= candidate.size()) {
          fail(f.name, last_text_line, "expected a number, found '" + bad + "'");
        }
      }
    }
  }

  // A bare "npts dt" first row (e.g. " 11800  0.005"), then the data.
  if (!keyword && names.empty() && rows.size() >= 2 && rows.front().v.size() == 2) {
    const double dt = rows.front().v[1];
    std::size_t after_values = 0;
    for (std::size_t k = 1; k < rows.size(); ++k) after_values += rows[k].v.size();
    if (rows.front().v[0] == std::floor(rows.front().v[0]) && rows.front().v[0] >= 1.0 &&
        dt > 0.0 &&
        (static_cast<double>(rows.size() - 1) == rows.front().v[0] ||
         static_cast<double>(after_values) == rows.front().v[0])) {
      header_npts = static_cast<long>(rows.front().v[0]);
      header_dt = dt;
      header_npts_line = header_dt_line = rows.front().line;
      rows.erase(rows.begin());
    }
  }

  // Layout of the rows.
  enum class Layout { kFlat, kTable };
  Layout layout = Layout::kFlat;
  std::optional<std::size_t> time_col;
  std::size_t value_col = 0;
  const std::size_t ncols = rows.front().v.size();
  const bool same_width =
      std::all_of(rows.begin(), rows.end(), [&](const Row& r) { return r.v.size() == ncols; });
  if (!names.empty()) {
    layout = Layout::kTable;
    static const std::regex time_name(R"(^\s*(?:t|time)(?:\b|_))", kIcase);
    for (std::size_t c = 0; c < names.size(); ++c) {
      std::cmatch m;
      if (!time_col && search(names[c], time_name, m)) time_col = c;
    }
    bool found = false;
    if (!opt.component.empty()) {
      for (std::size_t c = 0; c < names.size() && !found; ++c) {
        if (lower(names[c]) == lower(opt.component)) {
          value_col = c;
          found = true;
        }
      }
      if (!found) {
        throw InputError(f.name, names_line, "component",
                         "no column named '" + opt.component + "' in the header row");
      }
    } else {
      for (std::size_t c = 0; c < names.size() && !found; ++c) {
        if (!time_col || c != *time_col) {
          value_col = c;
          found = true;
        }
      }
    }
  } else if (!keyword && same_width && ncols >= 2 && strictly_increasing(rows, 0)) {
    layout = Layout::kTable;
    time_col = 0;
    value_col = 1;
    if (!opt.component.empty()) {
      const auto c = parse_integer(opt.component);
      if (!c || *c < 2 || static_cast<std::size_t>(*c) > ncols) {
        throw InputError(
            f.name, rows.front().line, "component",
            "'" + opt.component + "': expected a column number 2.." + std::to_string(ncols));
      }
      value_col = static_cast<std::size_t>(*c - 1);
    }
  }

  // Samples and their interval.
  int last_line = rows.back().line;
  if (layout == Layout::kTable) {
    for (const auto& r : rows) {
      if (r.v.size() != ncols) {
        fail(f.name, r.line,
             "expected " + std::to_string(ncols) + " columns as in line " +
                 std::to_string(rows.front().line) + ", found " + std::to_string(r.v.size()));
      }
      rec.accel.push_back(r.v[value_col]);
    }
  } else {
    for (const auto& r : rows) rec.accel.insert(rec.accel.end(), r.v.begin(), r.v.end());
  }
  if (header_npts) {
    // The line of the first value past NPTS, for the message.
    int extra_line = last_line;
    std::size_t seen = 0;
    for (const auto& r : rows) {
      seen += layout == Layout::kTable ? 1 : r.v.size();
      if (seen > static_cast<std::size_t>(*header_npts)) {
        extra_line = r.line;
        break;
      }
    }
    if (*header_npts <= 0)
      fail(f.name, header_npts_line, "NPTS = " + std::to_string(*header_npts) + ": expected > 0");
    check_count(f.name, rec.accel.size(), *header_npts, header_npts_line, last_line, extra_line);
  }
  if (time_col) {
    // Uniform sampling: every step within 1 % of the median step (robust to a gap, which is
    // then reported on its own line); dt from the whole span for its digits.
    const std::size_t n = rows.size();
    if (n < 2) fail(f.name, rows.front().line, "one row: the time column gives no sample interval");
    std::vector<double> steps(n - 1);
    for (std::size_t k = 1; k < n; ++k) {
      steps[k - 1] = rows[k].v[*time_col] - rows[k - 1].v[*time_col];
      if (!(steps[k - 1] > 0.0)) {
        fail(f.name, rows[k].line,
             "time " + fmt_g(rows[k].v[*time_col]) +
                 " s does not increase: expected uniform sampling");
      }
    }
    std::vector<double> sorted = steps;
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    for (std::size_t k = 1; k < n; ++k) {
      if (std::abs(steps[k - 1] - median) > 0.01 * median) {
        fail(f.name, rows[k].line,
             "time " + fmt_g(rows[k].v[*time_col]) + " s: expected " +
                 fmt_g(rows[k - 1].v[*time_col] + median) +
                 " s (uniform sampling at dt = " + fmt_g(median) + " s)");
      }
    }
    const double dt =
        (rows.back().v[*time_col] - rows.front().v[*time_col]) / static_cast<double>(n - 1);
    rec.dt = dt;
    if (header_dt && std::abs(*header_dt - dt) <= 1.0e-3 * dt) rec.dt = *header_dt;  // more digits
    if (opt.dt && std::abs(*opt.dt - dt) > 1.0e-3 * dt) {
      throw InputError(
          f.name, rows.front().line, "dt",
          "dt = " + fmt_g(*opt.dt) + " s was given but the time column gives " + fmt_g(dt) + " s");
    }
  } else if (opt.dt) {
    if (!(*opt.dt > 0.0))
      throw InputError(f.name, 0, "dt", "dt = " + fmt_g(*opt.dt) + ": expected > 0 s");
    rec.dt = *opt.dt;
  } else if (header_dt) {
    if (!(*header_dt > 0.0)) {
      fail(f.name, header_dt_line,
           "dt = " + fmt_g(*header_dt) + ": expected a sample interval > 0 s");
    }
    rec.dt = *header_dt;
  } else {
    fail(f.name, rows.front().line,
         "no sample interval: the values have no time column and the file states no dt; give dt "
         "(ReadOptions::dt, --dt)");
  }

  // Units.
  if (embank && rec.meta.quantity != Quantity::kAcceleration) {
    std::string name;
    const auto factor = kinematic_unit_factor(rec.meta.quantity, embank_unit_name, name);
    if (!factor)
      fail(f.name, 1,
           "unknown unit '" + embank_unit_name + "' for " + quantity_name(rec.meta.quantity));
    rec.meta.file_unit_name = name;
    convert(rec.accel, *factor);
    return rec;
  }
  std::optional<AccelUnit> stated = embank_unit ? embank_unit : detect_unit(all_text);
  if (!stated && !opt.unit) {
    fail(f.name, 1,
         "no unit: the file states neither g, gal nor m/s2 (e.g. '# time [s], acceleration [g]'); "
         "give the unit (ReadOptions::unit, --unit)");
  }
  convert(rec.accel, accel_factor(rec.meta, stated, opt));
  return rec;
}

// ------------------------------------------------------------------------------------------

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

std::optional<fs::path> knet_sibling(const fs::path& file, const std::string& component) {
  for (const std::string& ext : {"." + upper(component), "." + lower(component)}) {
    fs::path p = file;
    p.replace_extension(ext);
    std::error_code ec;
    if (fs::exists(p, ec)) return p;
  }
  return std::nullopt;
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
  if (format == "cosmos-v2") {
    for (const auto& ch : parse_cosmos(f)) out.push_back(cosmos_record(f, ch, o));
    return out;
  }
  out.push_back(read_loaded(f, o));
  return out;
}

std::string sniff_format(const std::filesystem::path& file) { return sniff(load(file)); }

void write_record(const std::filesystem::path& file, const Record& rec) {
  if (!(rec.dt > 0.0))
    throw InputError(file.string(), 0, "dt", "record dt must be > 0 to be written");
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(file.string(), 0, "", "cannot be opened for writing");
  const Quantity q = rec.meta.quantity;
  const char* column = q == Quantity::kAcceleration ? "acceleration [g]"
                       : q == Quantity::kVelocity   ? "velocity [m/s]"
                                                    : "displacement [m]";
  const double factor = q == Quantity::kAcceleration ? 1.0 / kStandardGravity : 1.0;
  auto line = [&](const std::string& key, const std::string& value) {
    if (!value.empty()) out << "# " << key << ": " << value << '\n';
  };
  char buf[64];
  out << "# embank record 1: time [s], " << column << '\n';
  line("source", rec.meta.source.string());
  line("source_format", rec.meta.format);
  line("source_unit", rec.meta.file_unit_name);
  line("station", rec.meta.station);
  line("event", rec.meta.event);
  line("component", rec.meta.component);
  line("start_time", rec.meta.start_time);
  if (rec.meta.pretrigger_s != 0.0) line("pretrigger_s", fmt_g(rec.meta.pretrigger_s));
  if (rec.meta.header_pga != 0.0) line("header_pga", fmt_g(rec.meta.header_pga));
  line("quantity", quantity_name(q));
  line("unit", q == Quantity::kAcceleration ? "g" : q == Quantity::kVelocity ? "m/s" : "m");
  std::snprintf(buf, sizeof buf, "%.17g", rec.dt);
  line("dt", buf);
  line("npts", std::to_string(rec.size()));
  for (const auto& p : rec.meta.processing) line("processing", p);
  out << (q == Quantity::kAcceleration ? "time_s,accel_g\n"
          : q == Quantity::kVelocity   ? "time_s,vel_mps\n"
                                       : "time_s,disp_m\n");
  for (std::size_t k = 0; k < rec.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.10g,%.10g\n", static_cast<double>(k) * rec.dt,
                  rec.accel[k] * factor);
    out << buf;
  }
  if (!out) throw InputError(file.string(), 0, "", "write failed");
}

AccelUnit parse_unit(std::string_view text, const std::string& key) {
  const std::string u = lower(trim(text));
  if (u == "g") return AccelUnit::kG;
  if (u == "gal" || u == "cm/s2" || u == "cm/s^2" || u == "cm/s/s") return AccelUnit::kGal;
  if (u == "m/s2" || u == "m/s^2" || u == "mps2" || u == "m/s/s") return AccelUnit::kMps2;
  throw InputError("", 0, key, "'" + std::string(text) + "': expected g, gal or m/s2");
}

std::string unit_name(AccelUnit unit) {
  switch (unit) {
    case AccelUnit::kG:
      return "g";
    case AccelUnit::kGal:
      return "gal";
    case AccelUnit::kMps2:
      return "m/s2";
  }
  return "g";
}

double unit_to_mps2(AccelUnit unit) {
  switch (unit) {
    case AccelUnit::kG:
      return kStandardGravity;
    case AccelUnit::kGal:
      return kGalToMps2;
    case AccelUnit::kMps2:
      return 1.0;
  }
  return 1.0;
}

std::string quantity_name(Quantity q) {
  switch (q) {
    case Quantity::kAcceleration:
      return "acceleration";
    case Quantity::kVelocity:
      return "velocity";
    case Quantity::kDisplacement:
      return "displacement";
  }
  return "acceleration";
}

}  // namespace embank::seismic
