// The `embank newmark` command functions (screening_commands.h): option checks, the JSON
// each prints, and the batch CSV. The overloads that read with read_record are in
// screening_read.cpp, so that code given its own RecordLoader does not need the readers.

#include "screening_commands.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/empirical.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/newmark.h"
#include "embank/seismic/spectrum.h"

namespace embank::app {

using namespace seismic;

namespace {

namespace fs = std::filesystem;

constexpr double kCmPerM = 100.0;
constexpr double kBt07Damping = 0.05;  // Bray and Travasarou (2007) use 5 %-damped Sa

/// One analysis, with the parameter names of the batch CSV columns. Errors are InputError
/// with these names as key; the callers turn them into option names or CSV columns.
struct Params {
  std::string method = "rigid";
  double ky_g = 0.0;
  std::optional<double> scale_pga_g;
  std::optional<double> height_m, vs_slope_mps, vs_base_mps, damping;
  bool eql = false;
  std::optional<double> ref_strain;
};

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw InputError("", 0, key, what);
}

void check_record(const Record& rec) {
  const std::string src = rec.meta.source.string();
  if (rec.meta.quantity != Quantity::kAcceleration) {
    throw InputError(
        src, 0, "",
        "expected an acceleration record, this one holds " +
            std::string(rec.meta.quantity == Quantity::kVelocity ? "velocity" : "displacement"));
  }
  if (rec.accel.empty()) throw InputError(src, 0, "", "the record has no samples");
  if (!(rec.dt > 0.0) || !std::isfinite(rec.dt)) {
    throw InputError(src, 0, "", "expected a time step > 0 s, got " + std::to_string(rec.dt));
  }
  for (double a : rec.accel) {
    if (!std::isfinite(a)) throw InputError(src, 0, "", "the record has a non-finite sample");
  }
}

void check_params(const Params& p) {
  if (p.method != "rigid" && p.method != "decoupled" && p.method != "coupled") {
    fail("method", "expected rigid, decoupled or coupled, got '" + p.method + "'");
  }
  if (!(p.ky_g > 0.0) || !std::isfinite(p.ky_g)) {
    fail("ky", "expected a yield acceleration > 0 g, got " + std::to_string(p.ky_g));
  }
  if (p.method == "rigid") {
    const std::pair<const char*, bool> flexible_only[] = {{"height", p.height_m.has_value()},
                                                          {"vs_slope", p.vs_slope_mps.has_value()},
                                                          {"vs_base", p.vs_base_mps.has_value()},
                                                          {"damping", p.damping.has_value()},
                                                          {"eql", p.eql},
                                                          {"ref_strain", p.ref_strain.has_value()}};
    for (const auto& [key, given] : flexible_only) {
      if (given) fail(key, "does not apply to the rigid method (give decoupled or coupled)");
    }
    return;
  }
  if (!p.height_m)
    fail("height", "the " + p.method + " method needs the height of the sliding mass [m]");
  if (!p.vs_slope_mps)
    fail("vs_slope", "the " + p.method + " method needs the Vs of the slope [m/s]");
  if (!p.vs_base_mps) fail("vs_base", "the " + p.method + " method needs the Vs of the base [m/s]");
  if (!p.damping)
    fail("damping",
         "the " + p.method + " method needs a damping ratio (added to the radiation damping)");
  if (p.eql && !p.ref_strain)
    fail("ref_strain", "the equivalent-linear model needs a reference strain (ratio)");
  if (!p.eql && p.ref_strain)
    fail("ref_strain", "applies only to the equivalent-linear model (eql)");
}

nlohmann::json analyse(const Record& rec, const Params& p) {
  check_params(p);
  double scale = 1.0;
  if (p.scale_pga_g) scale = scale_to_pga(rec.accel, *p.scale_pga_g);
  const YieldAcceleration ky(p.ky_g);
  nlohmann::json out;
  out["method"] = p.method;
  out["ky_g"] = p.ky_g;
  if (p.method == "rigid") {
    RigidBlockOptions o;
    o.scale = scale;
    const auto d = rigid_block(rec.accel, rec.dt, ky, o);
    out["normal_cm"] = d.normal_m * kCmPerM;
    out["inverse_cm"] = d.inverse_m * kCmPerM;
    out["kmax_g"] = nullptr;
    out["vs_final_mps"] = nullptr;
    out["damping_final"] = nullptr;
    return out;
  }
  FlexibleSlope slope;
  slope.height_m = *p.height_m;
  slope.vs_slope_mps = *p.vs_slope_mps;
  slope.vs_base_mps = *p.vs_base_mps;
  slope.damping = *p.damping;
  slope.model = p.eql ? SoilModel::kEquivalentLinear : SoilModel::kLinearElastic;
  if (p.ref_strain) slope.ref_strain = *p.ref_strain;
  FlexibleOptions o;
  o.scale = scale;
  const FlexibleResult r = p.method == "decoupled"
                               ? decoupled_block(rec.accel, rec.dt, ky, slope, o)
                               : coupled_block(rec.accel, rec.dt, ky, slope, o);
  out["normal_cm"] = r.displacement.normal_m * kCmPerM;
  out["inverse_cm"] = r.displacement.inverse_m * kCmPerM;
  out["kmax_g"] = r.kmax_g;
  out["vs_final_mps"] = r.beam.vs_mps;
  out["damping_final"] = r.beam.damping;
  return out;
}

/// "vs_slope" -> "--vs-slope".
std::string option_name(const std::string& key) {
  if (key.empty()) return key;
  std::string s = "--" + key;
  std::replace(s.begin(), s.end(), '_', '-');
  return s;
}

Params params_of(const NewmarkCommandOptions& o) {
  Params p;
  p.method = o.method.empty() ? "rigid" : o.method;
  p.ky_g = o.ky_g;
  p.scale_pga_g = o.scale_pga_g;
  p.height_m = o.height_m;
  p.vs_slope_mps = o.vs_slope_mps;
  p.vs_base_mps = o.vs_base_mps;
  p.damping = o.damping;
  p.eql = o.eql;
  p.ref_strain = o.ref_strain;
  return p;
}

// ---- batch CSV ------------------------------------------------------------------------

constexpr const char* kColumns[] = {"file",     "method",  "ky",      "scale_pga", "height",
                                    "vs_slope", "vs_base", "damping", "eql",       "ref_strain"};
constexpr std::size_t kNumColumns = std::size(kColumns);

std::string_view trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return s;
}

/// Splits one CSV line: fields separated by commas, a field may be double-quoted (with ""
/// for a quote inside). Fields are trimmed. Returns false for an unterminated quote.
bool split_csv(std::string_view line, std::vector<std::string>& fields) {
  fields.clear();
  std::string cur;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur.push_back('"');
          ++i;
        } else {
          quoted = false;
        }
      } else {
        cur.push_back(c);
      }
    } else if (c == '"' && trim(cur).empty()) {
      quoted = was_quoted = true;
      cur.clear();
    } else if (c == ',') {
      fields.push_back(was_quoted ? cur : std::string(trim(cur)));
      cur.clear();
      was_quoted = false;
    } else if (!(was_quoted && (c == ' ' || c == '\t' || c == '\r'))) {
      cur.push_back(c);
    }
  }
  if (quoted) return false;
  fields.push_back(was_quoted ? cur : std::string(trim(cur)));
  return true;
}

struct Row {
  int line = 0;
  std::string file_cell;
  fs::path path;
  Params params;
};

double parse_number(const std::string& cell, const fs::path& csv, int line, const char* column) {
  double x = 0.0;
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  if (!cell.empty() && *first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, last, x);
  if (ec != std::errc() || ptr != last || !std::isfinite(x)) {
    throw InputError(csv.string(), line, column, "expected a number, got '" + cell + "'");
  }
  return x;
}

std::optional<double> optional_number(const std::string& cell, const fs::path& csv, int line,
                                      const char* column) {
  if (cell.empty()) return std::nullopt;
  return parse_number(cell, csv, line, column);
}

Row parse_row(const std::vector<std::string>& f, const fs::path& csv, int line) {
  Row r;
  r.line = line;
  r.file_cell = f[0];
  if (r.file_cell.empty()) throw InputError(csv.string(), line, "file", "the record file is empty");
  r.path = fs::path(r.file_cell);
  if (r.path.is_relative()) r.path = csv.parent_path() / r.path;
  r.path = r.path.lexically_normal();
  Params& p = r.params;
  p.method = f[1].empty() ? "rigid" : f[1];
  if (f[2].empty())
    throw InputError(csv.string(), line, "ky", "the yield acceleration [g] is required");
  p.ky_g = parse_number(f[2], csv, line, "ky");
  p.scale_pga_g = optional_number(f[3], csv, line, "scale_pga");
  p.height_m = optional_number(f[4], csv, line, "height");
  p.vs_slope_mps = optional_number(f[5], csv, line, "vs_slope");
  p.vs_base_mps = optional_number(f[6], csv, line, "vs_base");
  p.damping = optional_number(f[7], csv, line, "damping");
  if (f[8].empty() || f[8] == "0") {
    p.eql = false;
  } else if (f[8] == "1") {
    p.eql = true;
  } else {
    throw InputError(csv.string(), line, "eql", "expected 0, 1 or empty, got '" + f[8] + "'");
  }
  p.ref_strain = optional_number(f[9], csv, line, "ref_strain");
  try {
    check_params(p);
  } catch (const InputError& e) {
    throw InputError(csv.string(), line, e.key(), e.detail());
  }
  return r;
}

std::vector<Row> read_cases(const fs::path& csv) {
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(csv.string(), 0, "", "cannot open the batch file");
  std::vector<Row> rows;
  std::string line;
  std::vector<std::string> fields;
  int number = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++number;
    std::string_view view(line);
    if (number == 1 && view.starts_with("\xEF\xBB\xBF")) view.remove_prefix(3);  // UTF-8 BOM
    const std::string_view t = trim(view);
    if (t.empty() || t.front() == '#') continue;
    if (!split_csv(t, fields)) {
      throw InputError(csv.string(), number, "", "unterminated quote");
    }
    if (!header_seen) {
      bool ok = fields.size() == kNumColumns;
      for (std::size_t i = 0; ok && i < kNumColumns; ++i) ok = fields[i] == kColumns[i];
      if (!ok) {
        std::string want;
        for (std::size_t i = 0; i < kNumColumns; ++i) {
          if (i > 0) want += ',';
          want += kColumns[i];
        }
        throw InputError(csv.string(), number, "",
                         "expected the header '" + want + "', got '" + std::string(t) + "'");
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != kNumColumns) {
      throw InputError(csv.string(), number, "",
                       "expected " + std::to_string(kNumColumns) + " columns, got " +
                           std::to_string(fields.size()));
    }
    rows.push_back(parse_row(fields, csv, number));
  }
  if (!header_seen) throw InputError(csv.string(), number, "", "no header line: the file is empty");
  return rows;
}

}  // namespace

nlohmann::json newmark_analysis(const Record& rec, const NewmarkCommandOptions& opt) {
  check_record(rec);
  try {
    return analyse(rec, params_of(opt));
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw InputError("", 0, option_name(e.key()), e.detail());
  }
}

nlohmann::json newmark_command(const NewmarkCommandOptions& opt, const RecordLoader& load) {
  return newmark_analysis(load(opt.file), opt);
}

nlohmann::json newmark_empirical_analysis(const Record& rec, const NewmarkEmpiricalOptions& opt) {
  check_record(rec);
  if (!(opt.ky_g > 0.0) || !std::isfinite(opt.ky_g)) {
    fail("--ky", "expected a yield acceleration > 0 g, got " + std::to_string(opt.ky_g));
  }
  if (opt.ts_s && (!(*opt.ts_s >= 0.0) || !std::isfinite(*opt.ts_s))) {
    fail("--ts", "expected a period >= 0 s, got " + std::to_string(*opt.ts_s));
  }
  if (opt.magnitude && !std::isfinite(*opt.magnitude))
    fail("--magnitude", "expected a finite magnitude");
  EmpiricalInputs in;
  in.ky_g = opt.ky_g;
  const double peak = pga(rec);
  if (!(peak > 0.0)) throw InputError(rec.meta.source.string(), 0, "", "the record is all zeros");
  in.pga_g = peak / kStandardGravity;
  // PGV of the record as given (trapezoidal velocity from rest, intensity.h).
  in.pgv_cms = pgv(rec) * kCmPerM;
  in.magnitude = opt.magnitude;
  nlohmann::json out;
  out["ky_g"] = in.ky_g;
  out["pga_g"] = in.pga_g;
  out["pgv_cms"] = *in.pgv_cms;
  if (opt.ts_s) {
    in.ts_s = opt.ts_s;
    if (*opt.ts_s < 0.05) {
      // Bray and Travasarou (2007): a sliding mass with Ts < 0.05 s is rigid, Sa -> PGA.
      in.sa_1p5ts_g = in.pga_g;
    } else {
      SpectrumOptions so;
      so.damping = kBt07Damping;
      so.periods = {1.5 * *opt.ts_s};
      in.sa_1p5ts_g = response_spectrum(rec, so).psa_mps2.front() / kStandardGravity;
    }
    out["sa_1p5ts_g"] = *in.sa_1p5ts_g;
  }
  nlohmann::json models = nlohmann::json::object();
  for (const EmpiricalEstimate& e : empirical_estimates(in)) {
    nlohmann::json m;
    m["d_cm"] = e.d_cm;
    m["sigma_ln"] = e.sigma_ln;
    if (e.sigma_log10) m["sigma_log10"] = *e.sigma_log10;
    if (e.p_zero) m["p_zero"] = *e.p_zero;
    models[e.model] = m;
  }
  out["models"] = models;
  return out;
}

nlohmann::json newmark_empirical_command(const NewmarkEmpiricalOptions& opt,
                                         const RecordLoader& load) {
  return newmark_empirical_analysis(load(opt.file), opt);
}

nlohmann::json newmark_batch_command(const fs::path& csv, const RecordLoader& load) {
  const std::vector<Row> rows = read_cases(csv);
  std::map<std::string, Record> records;  // one read per distinct file
  nlohmann::json results = nlohmann::json::array();
  for (const Row& row : rows) {
    const std::string key = row.path.string();
    auto it = records.find(key);
    if (it == records.end()) {
      try {
        Record rec = load(row.path);
        check_record(rec);
        it = records.emplace(key, std::move(rec)).first;
      } catch (const InputError& e) {
        throw InputError(csv.string(), row.line, "file",
                         "cannot use the record '" + row.file_cell + "': " + e.what());
      }
    }
    nlohmann::json r;
    try {
      r = analyse(it->second, row.params);
    } catch (const InputError& e) {
      throw InputError(csv.string(), row.line, e.key(), e.detail());
    }
    r["line"] = row.line;
    r["file"] = row.file_cell;
    results.push_back(std::move(r));
  }
  nlohmann::json out;
  out["results"] = std::move(results);
  return out;
}

}  // namespace embank::app
