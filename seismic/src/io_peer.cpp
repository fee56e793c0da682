// The PEER NGA .AT2 / .VT2 / .DT2 reader: four header lines, NPTS and DT in line 4 in several
// layouts (../shared/docs/validation.md item 10), values in reading order, any count per
// line. Layout in docs/seismic-records.md.

#include <optional>
#include <regex>
#include <string>
#include <utility>
#include <vector>

#include "io_common.h"

namespace embank::seismic::detail {
namespace {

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

}  // namespace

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

}  // namespace embank::seismic::detail
