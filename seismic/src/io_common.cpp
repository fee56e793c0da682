// What the record readers share (io_common.h): the file as lines, text and number parsing,
// units and the header patterns several formats use; and the unit and quantity names of io.h.

#include "io_common.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <system_error>
#include <utility>

#include "embank/core/error.h"

namespace embank::seismic::detail {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\0'; }

bool is_separator(char c) { return is_space(c) || c == ',' || c == ';'; }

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

struct UnitMatch {
  AccelUnit unit;
  std::size_t position;
};

}  // namespace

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

bool is_comment(std::string_view s) {
  return s.starts_with('#') || s.starts_with('%') || s.starts_with("//");
}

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

std::size_t to_count(const std::string& text, const std::string& file, int line) {
  const auto n = parse_integer(text);
  if (!n || *n < 0 || *n > 100000000) fail(file, line, "count '" + text + "': expected 0..1e8");
  return static_cast<std::size_t>(*n);
}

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

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// ------------------------------------------------------------------------------------------
// Units and header patterns shared by the readers.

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

double accel_factor(RecordMetadata& meta, std::optional<AccelUnit> stated, const ReadOptions& opt) {
  const AccelUnit u = opt.unit ? *opt.unit : *stated;
  set_accel_unit(meta, u);
  return unit_to_mps2(u);
}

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

}  // namespace embank::seismic::detail

namespace embank::seismic {

AccelUnit parse_unit(std::string_view text, const std::string& key) {
  const std::string u = detail::lower(detail::trim(text));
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
      return detail::kGalToMps2;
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
