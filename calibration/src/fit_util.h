#pragma once
// Shared by the fits (private): Ceres options and the covariance step.

#include <ceres/ceres.h>

#include "embank/calibration/fit.h"

namespace embank::calibration::detail {

/// Dense QR Levenberg-Marquardt, quiet, tight tolerances (element fits are cheap).
ceres::Solver::Options solver_options(int max_iterations = 200);

/// Fills result.std_error, correlation, residual_sigma, condition number and the
/// ill-conditioning verdict from ceres::Covariance of the single parameter block `x`
/// (size p) of `problem`, scaled by s^2 = 2 cost / (n - p).
void fill_covariance(ceres::Problem& problem, double* x, int p, int n, double cost, FitResult& result);

/// Copies the summary's costs, iterations and message.
void fill_summary(const ceres::Solver::Summary& s, FitResult& result);

}  // namespace embank::calibration::detail
