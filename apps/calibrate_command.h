#pragma once
// `embank calibrate CALIB.toml [--json]`: fits c, phi and h to test data (element level) or
// to measured embankment response with the solver in the loop (system level). The file
// format and the method are in docs/calibration.md. With -o DIR: DIR/calibration.json (the
// report plus its plot data) and DIR/calibration.html (embank_report.py --calibration;
// skipped with a warning when no Python with matplotlib, h5py and numpy is found, or with
// --no-report).

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace embank::app {

struct CalibrateOptions {
  std::filesystem::path file;
  int threads = 0;  ///< > 0: concurrent simulations, replacing [system].threads
  bool schema_markdown = false;  ///< print the file format (docs/calibration.md part) instead
  std::filesystem::path output_dir;  ///< non-empty: write calibration.json (and .html) there
  bool no_report = false;            ///< with output_dir: no calibration.html
};

/// The calibration report (calibration::run_calibration_file): {"parameters", "std_error",
/// "correlation", "cost_initial", "cost_final", "iterations", "simulations", "wall_s", ...}.
nlohmann::json run_calibrate(const CalibrateOptions& opt);

/// The readable form printed without --json: parameters +- standard errors, correlation,
/// warnings.
std::string calibrate_text(const nlohmann::json& report);

/// Writes output_dir/calibration.json (the full report, "plot" included) and, unless
/// no_report, output_dir/calibration.html. Adds to `report` (the printed object, whose "plot"
/// is removed): "calibration_json", and "report" (the HTML path, or null with
/// "report_error" when the page could not be made; a warning goes to stderr).
void write_calibration_outputs(const CalibrateOptions& opt, nlohmann::json& report);

/// The subcommand: prints the schema, the JSON report (json) or the text; returns 0.
/// InputError and RunError propagate to the caller's exit-code mapping.
int calibrate_main(const CalibrateOptions& opt, bool json);

}  // namespace embank::app
