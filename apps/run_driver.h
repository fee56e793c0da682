#pragma once
// `embank run`: a scene through its stages into DIR/results.h5 (+ .xdmf) and summary.json.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "embank/core/scene.h"

namespace embank::app {

struct RunOptions {
  std::filesystem::path out_dir = "results";
  int threads = 0;       ///< 0: OpenMP default
  bool progress = true;  ///< progress bar on a terminal, log lines otherwise
};

/// Runs the scene; returns the summary (also written to DIR/summary.json). Throws
/// RunError after flushing the results file when the run goes unstable.
nlohmann::json run_scene(const Scene& scene, const RunOptions& opt);

}  // namespace embank::app
