#include "fit_util.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

namespace embank::calibration {

double FitResult::value(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return values[k];
  return std::nan("");
}

double FitResult::error(const std::string& name) const {
  for (std::size_t k = 0; k < names.size() && k < std_error.size(); ++k)
    if (names[k] == name) return std_error[k];
  return std::nan("");
}

nlohmann::json to_json(const FitResult& r) {
  nlohmann::json j;
  j["parameters"] = nlohmann::json::object();
  j["start"] = nlohmann::json::object();
  j["std_error"] = nlohmann::json::object();
  for (std::size_t k = 0; k < r.names.size(); ++k) {
    j["parameters"][r.names[k]] = r.values[k];
    if (k < r.start.size()) j["start"][r.names[k]] = r.start[k];
    if (k < r.std_error.size()) j["std_error"][r.names[k]] = r.std_error[k];
  }
  j["bounds"] = nlohmann::json::object();
  for (std::size_t k = 0; k < r.names.size() && k < r.lower.size() && k < r.upper.size(); ++k) {
    auto side = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["bounds"][r.names[k]] = {side(r.lower[k]), side(r.upper[k])};
  }
  j["parameter_order"] = r.names;
  j["correlation"] = r.correlation;
  j["cost_initial"] = r.cost_initial;
  j["cost_final"] = r.cost_final;
  j["iterations"] = r.iterations;
  j["residuals"] = r.residuals;
  j["residual_sigma"] = r.residual_sigma;
  j["condition_number"] = r.condition_number;
  j["max_correlation"] = r.max_correlation;
  j["ill_conditioned"] = r.ill_conditioned;
  j["warnings"] = r.warnings;
  j["termination"] = r.termination;
  return j;
}

namespace detail {

ceres::Solver::Options solver_options(int max_iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-14;
  o.parameter_tolerance = 1e-12;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;
  return o;
}

void fill_summary(const ceres::Solver::Summary& s, FitResult& r) {
  r.cost_initial = s.initial_cost;
  r.cost_final = s.final_cost;
  r.iterations = static_cast<int>(s.iterations.size()) - 1;
  r.termination = s.message;
  if (s.termination_type == ceres::FAILURE || s.termination_type == ceres::USER_FAILURE) {
    r.warnings.push_back("the optimiser failed: " + s.message);
  } else if (s.termination_type == ceres::NO_CONVERGENCE) {
    r.warnings.push_back("the optimiser stopped at its iteration limit: " + s.message);
  }
}

void fill_covariance(ceres::Problem& problem, double* x, int p, int n, double cost, FitResult& r) {
  r.residuals = n;
  const int dof = n - p;
  const double s2 = dof > 0 ? 2.0 * cost / dof : 0.0;
  r.residual_sigma = std::sqrt(s2);
  if (dof <= 0) r.warnings.push_back("no residual degrees of freedom (n <= p): standard errors are not defined");
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;  // rank-deficient Jacobians are detected, not inverted
  co.min_reciprocal_condition_number = 1e-14;
  co.null_space_rank = 0;
  co.apply_loss_function = true;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks{{x, x}};
  if (dof <= 0 || !cov.Compute(blocks, &problem)) {
    r.ill_conditioned = true;
    r.warnings.push_back(
        "the covariance could not be computed: the Jacobian is rank-deficient at the optimum (the data do "
        "not determine every parameter)");
    return;
  }
  Eigen::MatrixXd c(p, p);
  cov.GetCovarianceBlock(x, x, c.data());  // row-major p x p; symmetric, so layout does not matter
  c *= s2;
  r.std_error.assign(static_cast<std::size_t>(p), 0.0);
  r.correlation.assign(static_cast<std::size_t>(p), std::vector<double>(static_cast<std::size_t>(p), 0.0));
  Eigen::MatrixXd corr(p, p);
  for (int i = 0; i < p; ++i) r.std_error[static_cast<std::size_t>(i)] = std::sqrt(std::max(c(i, i), 0.0));
  r.max_correlation = 0.0;
  for (int i = 0; i < p; ++i) {
    for (int j = 0; j < p; ++j) {
      const double d = std::sqrt(std::max(c(i, i), 0.0) * std::max(c(j, j), 0.0));
      corr(i, j) = i == j ? 1.0 : (d > 0.0 ? c(i, j) / d : 0.0);
      r.correlation[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] = corr(i, j);
      if (i != j) r.max_correlation = std::max(r.max_correlation, std::abs(corr(i, j)));
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(corr);
  const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
  r.condition_number = lo > 0.0 ? hi / lo : INFINITY;
  char buf[200];
  if (r.max_correlation > kCorrelationLimit) {
    r.ill_conditioned = true;
    std::snprintf(buf, sizeof buf,
                  "ill-conditioned: |correlation| = %.3f > %.2f between parameters (the data trade them off; "
                  "add data that separate them)",
                  r.max_correlation, kCorrelationLimit);
    r.warnings.emplace_back(buf);
  }
  if (r.condition_number > kConditionLimit) {
    r.ill_conditioned = true;
    std::snprintf(buf, sizeof buf, "ill-conditioned: condition number of the correlation matrix %.3g > %.0e",
                  r.condition_number, kConditionLimit);
    r.warnings.emplace_back(buf);
  }
}

}  // namespace detail
}  // namespace embank::calibration
