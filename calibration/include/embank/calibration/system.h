#pragma once
// System-level calibration: the MPS solver in the loop. Chosen parameters (c or phi of
// named drucker_prager materials, and the scene's damping ratio h) are fitted so that
// simulated observations match measured ones (displacements relative to the base: a
// particle of the first moving wall, so the rigid base motion is not part of them):
//   history   a monitor's displacement component at given times (linear interpolation of
//             the history recorded every `history_interval`)
//   residual  a monitor's displacement component at the end of the run
//   profile   the vertical displacement of the surface at given x at the end of the run:
//             the surface particles are the highest soil particle of each l0-wide column
//             at the start of the dynamic stage; their final uy is interpolated in x.
// Residuals are (simulated - measured) / sigma, dimensionless. Each evaluation is one run
// per case (a case is a scene with a motion scale, e.g. two PGA levels); the Jacobian is
// by central differences with a relative step, the 2p perturbed runs of every case run
// concurrently on `threads` std::threads, each simulation single-threaded (OpenMP set to
// one thread in each worker), so results do not depend on OMP_NUM_THREADS.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "embank/calibration/fit.h"
#include "embank/core/scene.h"

namespace embank::calibration {

enum class ParameterKind { kCohesion, kFriction, kDamping };

struct SystemParameter {
  ParameterKind kind = ParameterKind::kCohesion;
  std::string material;  ///< for c and phi: a drucker_prager material of every case's scene
  double lower = 0.0, upper = 0.0;
  /// "MATERIAL.c_pa", "MATERIAL.phi_deg" or "h".
  std::string name() const;
};

enum class ObservationType { kHistory, kResidual, kProfile };

struct Observation {
  ObservationType type = ObservationType::kResidual;
  std::size_t run = 0;        ///< index into SystemProblem::runs
  std::string monitor;        ///< history, residual
  int component = 0;          ///< 0: ux, 1: uy (history, residual)
  std::vector<double> at;     ///< history: times [s]; profile: x [m]; residual: empty
  std::vector<double> value;  ///< measured [m]; residual: one value
  double sigma_m = 1e-3;      ///< residual weight: (sim - measured) / sigma
  std::string label;          ///< for reports ("file.csv" or key path)
};

struct SystemRun {
  Scene scene;              ///< as read (validated); base-motion amplitude scaled below
  double motion_scale = 1.0;  ///< multiplies the amplitude of every moving wall's motion
  std::string label;
};

struct SystemOptions {
  /// Lattice spacing during the iterations and for the final check [m]; 0: the scene's.
  double l0_iterations = 0.0, l0_final = 0.0;
  /// Central-difference step h_k = relative_step max(|x_k|, typical_k), where typical_k is
  /// the mean of the parameter's bounds' magnitudes; the perturbed points are clipped to
  /// the bounds (then the difference is one-sided over the clipped interval).
  double relative_step = 0.01;
  int max_iterations = 20;
  int threads = 2;  ///< concurrent simulations (each single-threaded)
  bool final_check = true;
  bool verbose = true;  ///< one stderr line per evaluation
};

struct SystemProblem {
  std::vector<SystemParameter> parameters;
  std::vector<std::vector<double>> starts;  ///< one or more starting points, each size p
  std::vector<SystemRun> runs;
  std::vector<Observation> observations;
};

struct SystemResult {
  FitResult best;                 ///< the start with the lowest final cost
  std::vector<FitResult> starts;  ///< every start's fit (best among them)
  std::int64_t simulations = 0;   ///< MPS runs in total (all starts, covariance, final check)
  double wall_s = 0.0;
  double l0_iterations = 0.0, l0_final = 0.0;
  /// Final check at l0_final: cost 1/2 sum r^2 and RMS residual at the optimum.
  double cost_final_check = -1.0, rms_final_check = -1.0, rms_iterations = -1.0;
  /// Measured, and simulated before (first start) and after (optimum), per observation.
  nlohmann::json observed_vs_fitted;
};

/// Validates the problem (parameters refer to drucker_prager materials of every run's
/// scene, monitors exist, starts within bounds) and throws InputError naming the key.
void check_system_problem(const SystemProblem& problem);

/// Simulated observations (same layout as the measured ones, concatenated) for parameter
/// values x at lattice spacing l0 (0: the scene's). One run per case, serially; for tests
/// and twin experiments.
std::vector<double> simulate_observations(const SystemProblem& problem, const std::vector<double>& x, double l0,
                                          int threads = 1);

/// Runs the calibration from every start; covariance at the optimum (ceres::Covariance of
/// the residuals at the iteration resolution); final check at l0_final.
SystemResult calibrate_system(const SystemProblem& problem, const SystemOptions& options);

/// {"parameters","std_error","correlation","cost_initial","cost_final","iterations",
///  "simulations","wall_s", plus "parameter_order","condition_number","max_correlation",
///  "ill_conditioned","warnings","starts":[...],"l0_iterations_m","l0_final_m",
///  "cost_final_check","rms_final_check","rms_iterations","observed_vs_fitted"}
nlohmann::json to_json(const SystemResult& r);

}  // namespace embank::calibration
