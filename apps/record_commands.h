#pragma once
// The `embank record ...` commands as functions: each takes a plain options struct (what the
// command line parsed) and returns the JSON object the command prints. Bad input throws
// InputError (exit code 2). Documented with examples in docs/seismic-records.md.

#include <cstdint>
#include <numbers>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "embank/seismic/io.h"
#include "embank/seismic/record.h"

namespace embank::app {

/// Which record to read and how (shared by info, spectrum and process).
struct RecordInput {
  /// FILE: the record (positional)
  std::string file;
  /// --format: "" to sniff, or peer-at2, knet, cosmos-v2, usgs-smc, text, csv
  std::string format;
  /// --unit: "" for the file's own, or g, gal, m/s2 (needed for text that states none)
  std::string unit;
  /// --dt [s]: sample interval for text without a time column; 0: from the file
  double dt = 0.0;
  /// --component: K-NET sibling (NS, UD2...), COSMOS channel (2, 090), text column (name)
  std::string component;
};

/// `embank record info FILE`:
/// {"format","npts","dt_s","units","pga_g","pgv_cms","pgd_cm","arias_mps","d5_95_s",
///  "cav_mps","tm_s"} plus "station", "event", "component", "start_time", "pretrigger_s"
/// where the file has them. For a velocity or displacement file (PEER .VT2/.DT2) "quantity"
/// is added and only the peaks that make sense for it are given.
struct RecordInfoOptions {
  RecordInput input;
};
nlohmann::json record_info(const RecordInfoOptions& opt);

/// `embank record spectrum FILE [--damping 0.05] [--periods LIST | --freqs LIST]`:
/// {"damping","periods_s":[...],"sd_cm":[...],"psv_cms":[...],"psa_g":[...],"sa_g":[...]}
/// (and "freqs_hz" when frequencies were given).
struct RecordSpectrumOptions {
  RecordInput input;
  /// --damping: ratio of critical, >= 0
  double damping = 0.05;
  /// --periods [s]: e.g. 0.1,0.2,0.5; empty (and no freqs): 100 from 0.01 to 10 s
  std::vector<double> periods;
  /// --freqs [Hz]: instead of periods; not both
  std::vector<double> freqs;
};
nlohmann::json record_spectrum(const RecordSpectrumOptions& opt);

/// `embank record process FILE [STEP...] -o OUT`: applies the steps (processing.h syntax,
/// e.g. baseline:2 bandpass:0.1:25:4 taper:0.05 resample:0.005 scale:1.5 scale-pga:0.3
/// trim-arias:0.001:0.999) in order and writes OUT with write_record:
/// {"input","output","steps":[{"spec","log"}],"final_velocity_cms","final_displacement_cm",
///  "info":{record info of OUT as read back}}.
struct RecordProcessOptions {
  RecordInput input;
  std::vector<std::string> steps;  ///< STEP...: in order; none just converts to embank's text
  std::string output;              ///< -o OUT: the file to write (required)
};
nlohmann::json record_process(const RecordProcessOptions& opt);

/// `embank record synth [--duration S] [--pga G] [--dt S] [--seed N] [--wg W] [--zg Z]
/// [--wf W] [--zf Z] -o OUT`: a synthetic record (synth.h) written to OUT; returns the record
/// info of OUT as read back plus "output" and "seed".
struct RecordSynthOptions {
  double duration = 20.0;              ///< --duration [s]: record length
  double pga = 0.4;                    ///< --pga [g]: target peak ground acceleration
  double dt = 0.01;                    ///< --dt [s]: sample interval
  std::uint64_t seed = 1;              ///< --seed: the same seed gives the same record
  double wg = 5.0 * std::numbers::pi;  ///< --wg [rad/s]: Kanai-Tajimi ground frequency
  double zg = 0.6;                     ///< --zg: Kanai-Tajimi ground damping ratio
  double wf = 0.0;     ///< --wf [rad/s]: Clough-Penzien high-pass frequency, 0 = off
  double zf = 0.6;     ///< --zf: Clough-Penzien damping ratio
  std::string output;  ///< -o OUT: the file to write (required)
};
nlohmann::json record_synth(const RecordSynthOptions& opt);

/// Reads `in` (the options of read_record from the strings of the command line).
seismic::Record read_input(const RecordInput& in);

/// The `record info` object of a record already in memory.
nlohmann::json info_json(const seismic::Record& rec);

/// "0.1,0.2, 0.5" (commas and/or spaces) -> numbers; InputError (key `key`) on anything else.
std::vector<double> parse_number_list(std::string_view text, const std::string& key);

}  // namespace embank::app
