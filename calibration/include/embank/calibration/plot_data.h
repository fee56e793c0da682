#pragma once
// What the calibration report's figures need (embank calibrate -o DIR writes it into
// DIR/calibration.json as "plot"; postproc/report/embank_report.py --calibration draws it):
// the measured points and the model at the start ("before") and at the optimum ("after"),
// at the data and on a curve, computed with the fit's own model functions. One shape for
// every element-level fit:
//
//   {"kind": "strength" | "free_vibration" | "transfer_function" | "response_spectrum",
//    "x_name", "x_unit", "y_name", "y_unit", "x_log", "y_log",
//    "x": [...], "measured": [...], "start_at_data": [...], "fitted_at_data": [...],
//    "curve": {"x": [...], "start": [...], "fitted": [...],
//              strength only: "band_low", "band_high" (the fitted line +- z sd)},
//    strength only: "band_z", "band_level"}
//
// Units are those named by x_unit, y_unit (Pa, s, Hz, g, or the record's own unit).
// System fits carry their plot data in the report's "observed_vs_fitted" (system.h).

#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "embank/calibration/fit.h"
#include "embank/calibration/strength.h"
#include "embank/seismic/record.h"

namespace embank::calibration {

/// The parameter covariance of a fit, C_ij = se_i se_j corr_ij (s^2 (J^T J)^-1); empty
/// when the fit has no standard errors.
std::vector<std::vector<double>> covariance(const FitResult& fit);

/// Standard deviation of a prediction g(p) at the optimum by the delta method,
/// sqrt(grad^T C grad), grad by central differences (step 1e-6 max(|p_k|, 1e-6)).
/// NaN when the fit has no covariance.
double prediction_sd(const FitResult& fit, const std::function<double(const std::vector<double>&)>& g);

/// Strength: the failure points, the Mohr-Coulomb line at the start and at the optimum on
/// 101 points from 0 to 1.1 x the largest x, and the 95 % confidence band of the fitted
/// line (+- 1.96 prediction_sd; absent without covariance).
nlohmann::json strength_plot(const std::vector<double>& x, const std::vector<double>& y, const StrengthResult& r,
                             StrengthTest test);

/// Free vibration: the record, the fitted and the starting model at the record's times
/// (t from the first sample as in the fit; "x" holds the record's own times).
nlohmann::json free_vibration_plot(const std::vector<double>& t, const std::vector<double>& y, const FitResult& fit);

/// Transfer function: the measured |H|, the model at the data and on 400 frequencies over
/// the data's range.
nlohmann::json transfer_function_plot(const std::vector<double>& f_hz, const std::vector<double>& amplification,
                                      const FitResult& fit);

/// Response spectrum: the measured Sa [g] and seismic::response_spectrum of the record with
/// the start and the fitted h at the measured periods (the curve is the same points).
nlohmann::json response_spectrum_plot(const seismic::Record& record, const std::vector<double>& periods_s,
                                      const std::vector<double>& sa_mps2, const FitResult& fit);

}  // namespace embank::calibration
