#pragma once
// The result of any calibration fit: values, standard errors and correlations at the
// optimum, costs and the conditioning verdict. JSON keys carry unit suffixes (c_pa,
// phi_deg, h, f_hz).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace embank::calibration {

/// An off-diagonal correlation above this (in magnitude) flags the fit as ill-conditioned:
/// the data determine a combination of the two parameters, not each one.
inline constexpr double kCorrelationLimit = 0.95;
/// A correlation-matrix condition number above this also flags it.
inline constexpr double kConditionLimit = 1e3;

struct FitResult {
  std::vector<std::string> names;  ///< unit-suffixed names, e.g. "c_pa", "phi_deg"
  std::vector<double> values;
  std::vector<double> start;       ///< where the optimiser started
  /// The bounds of each parameter in the optimiser (+-infinity: none); "bounds" in JSON,
  /// [lower, upper] with null for an open side.
  std::vector<double> lower, upper;
  /// Standard errors: sqrt of the diagonal of s^2 (J^T J)^-1 from ceres::Covariance at the
  /// optimum, s^2 = 2 cost_final / (n - p) the residual variance (robustified residuals).
  /// Empty when the covariance could not be computed (rank-deficient Jacobian).
  std::vector<double> std_error;
  std::vector<std::vector<double>> correlation;  ///< p x p, empty with std_error
  double cost_initial = 0.0;  ///< Ceres cost 1/2 sum rho(r^2) at the start
  double cost_final = 0.0;
  int iterations = 0;
  int residuals = 0;          ///< n
  double residual_sigma = 0.0;  ///< s, in the residuals' unit
  double condition_number = 0.0;  ///< of the correlation matrix (0 when not computed)
  double max_correlation = 0.0;   ///< largest off-diagonal |correlation|
  bool ill_conditioned = false;
  std::vector<std::string> warnings;
  std::string termination;    ///< Ceres' termination message

  double value(const std::string& name) const;
  double error(const std::string& name) const;
};

/// {"parameters": {name: value}, "std_error": {name: se}, "correlation": [[...]],
///  "parameter_order": [...], "cost_initial", "cost_final", "iterations", "residuals",
///  "residual_sigma", "condition_number", "max_correlation", "ill_conditioned", "warnings",
///  "start": {...}, "bounds": {name: [lower | null, upper | null]}, "termination"}
nlohmann::json to_json(const FitResult& r);

}  // namespace embank::calibration
