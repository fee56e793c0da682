#pragma once
// `embank run`: a scene through its stages into DIR/results.h5 (+ .xdmf) and summary.json.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "embank/core/scene.h"
#include "embank/geometry/particle_lattice.h"
#include "embank/postproc/results_writer.h"

namespace embank::app {

struct RunOptions {
  std::filesystem::path out_dir = "results";
  int threads = 0;       ///< 0: OpenMP default
  bool progress = true;  ///< progress bar on a terminal, log lines otherwise
};

/// The results-file header of a scene (as read, not as built) and its particles: what
/// `embank run` and `embank srm` write.
postproc::RunHeader run_header(const Scene& scene, const geometry::ParticleLattice& lattice);

/// Runs the scene; returns the summary (also written to DIR/summary.json). Throws
/// RunError after flushing the results file when the run goes unstable. SIGINT or SIGTERM
/// during the stages stops the run at the end of the current step: the last state is
/// written, the file's status is "interrupted", and the summary says so (`status`,
/// `interrupted`: signal, exit_code 130 or 143, stage, t_s, step).
nlohmann::json run_scene(const Scene& scene, const RunOptions& opt);

}  // namespace embank::app
