// The `embank record ...` commands (record_commands.h).

#include "record_commands.h"

#include <charconv>
#include <cmath>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/processing.h"
#include "embank/seismic/spectrum.h"
#include "embank/seismic/synth.h"

namespace embank::app {

using namespace seismic;

namespace {

constexpr double kCm = 100.0;

void add_names(nlohmann::json& j, const Record& rec) {
  if (!rec.meta.station.empty()) j["station"] = rec.meta.station;
  if (!rec.meta.event.empty()) j["event"] = rec.meta.event;
  if (!rec.meta.component.empty()) j["component"] = rec.meta.component;
  if (!rec.meta.start_time.empty()) j["start_time"] = rec.meta.start_time;
  if (rec.meta.pretrigger_s != 0.0) j["pretrigger_s"] = rec.meta.pretrigger_s;
}

double peak_abs(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::abs(x));
  return p;
}

}  // namespace

std::vector<double> parse_number_list(std::string_view text, const std::string& key) {
  std::vector<double> out;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ',' || text[i] == ' ' || text[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < text.size() && text[j] != ',' && text[j] != ' ' && text[j] != '\t') ++j;
    if (j > i) {
      const std::string_view tok = text.substr(i, j - i);
      double v = 0.0;
      auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
      if (ec != std::errc() || p != tok.data() + tok.size() || !std::isfinite(v)) {
        throw InputError(
            "", 0, key,
            "'" + std::string(tok) + "' is not a number: expected a list like 0.1,0.2,0.5");
      }
      out.push_back(v);
    }
    i = j;
  }
  if (out.empty()) throw InputError("", 0, key, "empty list: expected numbers like 0.1,0.2,0.5");
  return out;
}

Record read_input(const RecordInput& in) {
  if (in.file.empty()) throw InputError("", 0, "FILE", "expected a record file");
  ReadOptions o;
  o.format = in.format;
  if (!in.unit.empty()) o.unit = parse_unit(in.unit, "--unit");
  if (in.dt != 0.0) {
    if (!(in.dt > 0.0)) throw InputError("", 0, "--dt", std::to_string(in.dt) + ": expected > 0 s");
    o.dt = in.dt;
  }
  o.component = in.component;
  return read_record(in.file, o);
}

nlohmann::json info_json(const Record& rec) {
  nlohmann::json j;
  j["format"] = rec.meta.format;
  j["npts"] = rec.size();
  j["dt_s"] = rec.dt;
  j["units"] = rec.meta.file_unit_name;
  if (rec.meta.quantity == Quantity::kAcceleration) {
    const auto m = intensity_measures(rec);
    j["pga_g"] = m.pga_mps2 / kStandardGravity;
    j["pgv_cms"] = m.pgv_mps * kCm;
    j["pgd_cm"] = m.pgd_m * kCm;
    j["arias_mps"] = m.arias_mps;
    j["d5_95_s"] = m.d5_95_s;
    j["cav_mps"] = m.cav_mps;
    j["tm_s"] = m.tm_s;
  } else {
    j["quantity"] = quantity_name(rec.meta.quantity);
    if (rec.meta.quantity == Quantity::kVelocity) {
      j["pgv_cms"] = peak_abs(rec.accel) * kCm;
      // Displacement by the trapezoidal rule from rest, as for acceleration records.
      double d = 0.0, pd = 0.0;
      for (std::size_t k = 1; k < rec.size(); ++k) {
        d += 0.5 * rec.dt * (rec.accel[k - 1] + rec.accel[k]);
        pd = std::max(pd, std::abs(d));
      }
      j["pgd_cm"] = pd * kCm;
    } else {
      j["pgd_cm"] = peak_abs(rec.accel) * kCm;
    }
  }
  add_names(j, rec);
  return j;
}

nlohmann::json record_info(const RecordInfoOptions& opt) {
  return info_json(read_input(opt.input));
}

nlohmann::json record_spectrum(const RecordSpectrumOptions& opt) {
  if (!opt.periods.empty() && !opt.freqs.empty()) {
    throw InputError("", 0, "--periods/--freqs", "give periods or frequencies, not both");
  }
  SpectrumOptions so;
  so.damping = opt.damping;
  for (double f : opt.freqs) {
    if (!(f > 0.0) || !std::isfinite(f))
      throw InputError("", 0, "--freqs", std::to_string(f) + " Hz: expected > 0");
    so.periods.push_back(1.0 / f);
  }
  if (opt.freqs.empty()) so.periods = opt.periods;
  const Record rec = read_input(opt.input);
  const auto s = response_spectrum(rec, so);
  nlohmann::json j;
  j["damping"] = s.damping;
  j["periods_s"] = s.periods_s;
  if (!opt.freqs.empty()) j["freqs_hz"] = opt.freqs;
  auto scaled = [](const std::vector<double>& v, double f) {
    std::vector<double> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * f;
    return out;
  };
  j["sd_cm"] = scaled(s.sd_m, kCm);
  j["psv_cms"] = scaled(s.psv_mps, kCm);
  j["psa_g"] = scaled(s.psa_mps2, 1.0 / kStandardGravity);
  j["sa_g"] = scaled(s.sa_mps2, 1.0 / kStandardGravity);
  return j;
}

nlohmann::json record_process(const RecordProcessOptions& opt) {
  if (opt.output.empty()) throw InputError("", 0, "-o", "expected an output file");
  const auto steps = parse_pipeline(opt.steps);  // errors before any reading
  Record rec = read_input(opt.input);
  require_acceleration(rec, "record process");
  nlohmann::json applied = nlohmann::json::array();
  for (const auto& step : steps) {
    const std::size_t before = rec.meta.processing.size();
    rec = apply_step(rec, step);
    std::string log;
    for (std::size_t k = before; k < rec.meta.processing.size(); ++k) {
      log += (log.empty() ? "" : "; ") + rec.meta.processing[k];
    }
    applied.push_back({{"spec", step.spec}, {"log", log}});
  }
  const auto in = integrate(rec);
  write_record(opt.output, rec);
  nlohmann::json j;
  j["input"] = opt.input.file;
  j["output"] = opt.output;
  j["steps"] = applied;
  j["final_velocity_cms"] = in.final_velocity() * kCm;
  j["final_displacement_cm"] = in.final_displacement() * kCm;
  j["info"] = info_json(read_record(opt.output));
  return j;
}

nlohmann::json record_synth(const RecordSynthOptions& opt) {
  if (opt.output.empty()) throw InputError("", 0, "-o", "expected an output file");
  SynthOptions so;
  so.duration_s = opt.duration;
  so.pga_g = opt.pga;
  so.dt_s = opt.dt;
  so.seed = opt.seed;
  so.wg = opt.wg;
  so.zg = opt.zg;
  so.wf = opt.wf;
  so.zf = opt.zf;
  const Record rec = synthesize(so);
  write_record(opt.output, rec);
  nlohmann::json j = info_json(read_record(opt.output));
  j["output"] = opt.output;
  j["seed"] = opt.seed;
  return j;
}

}  // namespace embank::app
