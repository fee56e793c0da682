#pragma once
// The `embank newmark` command, as plain functions for the command line (apps/embank.cpp
// wires the options): each returns the JSON object the command prints and throws
// InputError for bad input (exit code 2). Every JSON key carries its unit.
//
//   embank newmark FILE --ky KY [--scale-pga PGA_G] [--method rigid|decoupled|coupled]
//                  [--height H --vs-slope VS --vs-base VB --damping D [--eql --ref-strain R]]
//     -> {"method","ky_g","normal_cm","inverse_cm","kmax_g","vs_final_mps","damping_final"}
//        (kmax_g, vs_final_mps, damping_final are null for rigid)
//   embank newmark FILE --empirical --ky KY [--magnitude M] [--ts TS]
//     -> {"ky_g","pga_g","pgv_cms",["sa_1p5ts_g"],"models":{"AM88":{"d_cm","sigma_ln",...},...}}
//   embank newmark --batch CASES.csv
//     -> {"results":[{"line","file", ...the single-analysis keys...}, ...]} in row order
//
// Options are SI and ratios: --height [m], --vs-slope/--vs-base [m/s], --damping a ratio
// added to the radiation damping, --ref-strain a ratio (0.001 = 0.1 %), --ts [s].

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "embank/seismic/record.h"

namespace embank::app {

/// Reads the record of a file. The commands use read_record (io.h) unless given another
/// (the tests count reads with one).
using RecordLoader = std::function<seismic::Record(const std::filesystem::path&)>;

struct NewmarkCommandOptions {
  std::filesystem::path file;
  double ky_g = 0.0;                   ///< --ky [g], > 0
  std::optional<double> scale_pga_g;   ///< --scale-pga: scale the record to this PGA [g]
  std::string method = "rigid";        ///< --method: "rigid", "decoupled" or "coupled"
  std::optional<double> height_m;      ///< --height, flexible methods
  std::optional<double> vs_slope_mps;  ///< --vs-slope, flexible methods
  std::optional<double> vs_base_mps;   ///< --vs-base, flexible methods
  std::optional<double> damping;       ///< --damping, flexible methods (ratio, may be < 0)
  bool eql = false;                    ///< --eql: equivalent linear (flexible methods)
  std::optional<double> ref_strain;    ///< --ref-strain, with --eql (ratio)
};

struct NewmarkEmpiricalOptions {
  std::filesystem::path file;
  double ky_g = 0.0;                ///< --ky [g], > 0
  std::optional<double> magnitude;  ///< --magnitude (RS08, BT07)
  std::optional<double> ts_s;       ///< --ts [s] (BT07, with --magnitude)
};

/// One sliding-block analysis of a record already read: the single-command JSON object.
/// Option errors name the command-line option (key "--ky", ...).
nlohmann::json newmark_analysis(const seismic::Record& rec, const NewmarkCommandOptions& opt);

/// `embank newmark FILE ...`: reads opt.file with read_record, then newmark_analysis.
nlohmann::json newmark_command(const NewmarkCommandOptions& opt);
nlohmann::json newmark_command(const NewmarkCommandOptions& opt, const RecordLoader& load);

/// Empirical estimates for a record already read (PGA, PGV and Sa(1.5 Ts) from it).
nlohmann::json newmark_empirical_analysis(const seismic::Record& rec,
                                          const NewmarkEmpiricalOptions& opt);

/// `embank newmark FILE --empirical ...`.
nlohmann::json newmark_empirical_command(const NewmarkEmpiricalOptions& opt);
nlohmann::json newmark_empirical_command(const NewmarkEmpiricalOptions& opt,
                                         const RecordLoader& load);

/// `embank newmark --batch CASES.csv`: one analysis per row, header
/// `file,method,ky,scale_pga,height,vs_slope,vs_base,damping,eql,ref_strain` (empty cells
/// where a column does not apply; method empty = rigid; eql 0 or 1; file relative to the
/// CSV's folder or absolute). Blank lines and lines starting with '#' are skipped. Each
/// distinct record file is read once however many rows use it. Errors name the CSV file,
/// its line and the column.
nlohmann::json newmark_batch_command(const std::filesystem::path& csv);
nlohmann::json newmark_batch_command(const std::filesystem::path& csv, const RecordLoader& load);

}  // namespace embank::app
