#pragma once
// Mohr-Coulomb c, phi from laboratory failure data, with a robust loss, standard errors and
// the matching Drucker-Prager alpha, kappa (drucker_prager.h) for the chosen fit.
//
//  direct shear  (sigma_n, tau_peak):  tau = c + sigma_n tan(phi)                 residual in tau
//  triaxial      (sigma3, sigma1):     sigma1 = sigma3 Kp + 2 c sqrt(Kp),
//                                      Kp = (1 + sin phi) / (1 - sin phi)          residual in sigma1
// Laboratory convention: compression positive, stresses in Pa (effective stresses for
// drained tests). Parameters: c [Pa], phi [deg].

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "embank/calibration/fit.h"
#include "embank/solver/drucker_prager.h"

namespace embank::calibration {

enum class StrengthTest { kDirectShear, kTriaxial };
enum class RobustLoss { kNone, kHuber, kCauchy };

struct StrengthOptions {
  StrengthTest test = StrengthTest::kDirectShear;
  RobustLoss loss = RobustLoss::kHuber;
  /// Scale of the robust loss [Pa] (Huber: quadratic below, linear above; Cauchy: rho =
  /// s^2 log(1 + r^2/s^2)). 0: automatic, 1.345 x 1.4826 MAD of the residuals of an
  /// ordinary least-squares fit (Huber's 95 %-efficiency constant times a robust sigma),
  /// or 1e-6 of the largest stress when those residuals are all zero.
  double loss_scale_pa = 0.0;
  /// Starting point; NaN: from the ordinary least-squares line through the data.
  double c_start_pa = std::numeric_limits<double>::quiet_NaN();
  double phi_start_deg = std::numeric_limits<double>::quiet_NaN();
  double c_min_pa = 0.0, c_max_pa = 1e9;
  double phi_min_deg = 0.0, phi_max_deg = 89.0;
  /// For the matching Drucker-Prager parameters.
  solver::DpFit dp_fit = solver::DpFit::kPlaneStrain;
  double dilatancy_deg = 0.0;  ///< psi, in [0, phi]; clipped to phi if larger
};

struct StrengthResult {
  FitResult fit;  ///< names "c_pa", "phi_deg"
  double loss_scale_pa = 0.0;  ///< the scale used
  solver::DruckerPragerParameters dp;
  /// Standard errors of alpha, kappa [Pa] by the delta method (J C J^T); NaN without
  /// covariance.
  double alpha_se = 0.0, kappa_se_pa = 0.0;
};

/// The Mohr-Coulomb failure line: tau at sigma_n = x (direct shear) or sigma1 at sigma3 = x
/// (triaxial), for c [Pa] and phi [deg]. A template so that the fit (Ceres autodiff) and the
/// report's plot data use the one formula.
template <typename T>
T mohr_coulomb_failure(StrengthTest test, double x, const T& c_pa, const T& phi_deg) {
  using std::sin;
  using std::sqrt;
  using std::tan;
  const T phi = phi_deg * (std::numbers::pi / 180.0);
  if (test == StrengthTest::kDirectShear) return c_pa + x * tan(phi);
  const T kp = (1.0 + sin(phi)) / (1.0 - sin(phi));
  return x * kp + 2.0 * c_pa * sqrt(kp);
}

/// x: sigma_n (direct shear) or sigma3 (triaxial); y: tau or sigma1; at least 3 points.
/// Throws InputError for fewer than 3 points, or data that give no positive slope.
StrengthResult fit_strength(const std::vector<double>& x, const std::vector<double>& y, const StrengthOptions& opt);

/// {"test", "loss", "loss_scale_pa", ...to_json(fit)..., "drucker_prager": {"fit",
///  "dilatancy_deg", "alpha", "kappa_pa", "beta", "alpha_se", "kappa_se_pa"}}
nlohmann::json to_json(const StrengthResult& r, const StrengthOptions& opt);

}  // namespace embank::calibration
