#pragma once
// `embank analyse RESULTS.h5 [-o DIR] [--moving-threshold M]`: the answers of a results
// file (postproc/residual.h, failure_surface.h; docs/results-format.md, "Post-processing"):
// residual displacements relative to the base (crest settlement, slopes, monitors), the
// failure mechanism (moving mass, slip polyline, fitted circle), the performance check
// against the scene's [criteria], and the Newmark rigid-block comparison for the recorded
// base acceleration and the scene's ky (Bishop, docs/stability.md). Writes
// DIR/analysis.json (the JSON printed), DIR/residual_displacements.csv and one CSV per
// history series in DIR/histories/ (DIR: the results file's folder by default). Works on
// the file of a killed run (status "running"): it analyses what the file holds.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace embank::app {

struct AnalyseOptions {
  std::filesystem::path results;
  std::filesystem::path out_dir;    ///< empty: the results file's folder
  double moving_threshold = 0.01;   ///< [m]
  bool write_files = true;
};

nlohmann::json analyse_results(const AnalyseOptions& opt);

/// What `embank run` adds to its summary (and summary.json) from the analysis:
/// "performance" (the pass/fail table with margins), "residual" (crest settlement, crest
/// centre settlement, largest lateral displacement [m]) and "screening" (ky, Newmark block
/// and sliding mass [cm], or why not available).
void add_analysis_to_summary(nlohmann::json& summary, const nlohmann::json& analysis);

}  // namespace embank::app
