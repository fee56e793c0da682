// The plain text / CSV reader: anything else with numeric rows (time-value pairs, one value per
// line, several per line under an NPTS/DT line), comments (#, %, //), a UTF-8 BOM; and
// embank's own text, which write_record writes and this reader reads back. Layout in
// docs/seismic-records.md.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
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

}  // namespace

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

}  // namespace embank::seismic::detail

namespace embank::seismic {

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
  if (rec.meta.pretrigger_s != 0.0) line("pretrigger_s", detail::fmt_g(rec.meta.pretrigger_s));
  if (rec.meta.header_pga != 0.0) line("header_pga", detail::fmt_g(rec.meta.header_pga));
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

}  // namespace embank::seismic
