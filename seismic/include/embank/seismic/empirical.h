#pragma once
// Empirical (regression) estimates of Newmark sliding displacement, for screening before any
// sliding-block or MPS analysis. Units as the papers: D in cm, accelerations in g, PGV in
// cm/s, log = log10, ln = natural log. Each model returns the median displacement and the
// standard deviation of ln D (models published with a log10 standard deviation also give
// it as published). See docs/seismic-screening.md for the equations and their sources.

#include <optional>
#include <string>
#include <vector>

namespace embank::seismic {

struct EmpiricalEstimate {
  std::string model;                  ///< "AM88", "J07", "SR08", "RS08", "BT07"
  double d_cm = 0.0;                  ///< median displacement [cm]
  double sigma_ln = 0.0;              ///< standard deviation of ln D
  std::optional<double> sigma_log10;  ///< AM88, J07: the log10 standard deviation published
  std::optional<double> p_zero;       ///< BT07: probability of negligible (<= 1 cm) displacement
};

/// Ambraseys and Menu (1988): log D = 0.90 + log[(1 - r)^2.53 r^-1.09], r = ky/PGA,
/// sigma_log10 = 0.30. D = 0 when r >= 1 (the block never slides).
EmpiricalEstimate ambraseys_menu_1988(double ky_g, double pga_g);

/// Jibson (2007), Eng. Geol. 91, eq. (6): log D = 0.215 + log[(1 - r)^2.341 r^-1.438],
/// r = ky/PGA, sigma_log10 = 0.510. D = 0 when r >= 1.
EmpiricalEstimate jibson_2007(double ky_g, double pga_g);

/// Saygili and Rathje (2008), JGGE 134(6) 790-803, vector PGA-PGV model:
/// ln D = -1.56 - 4.58 r - 20.84 r^2 + 44.75 r^3 - 30.50 r^4 - 0.64 ln PGA + 1.55 ln PGV,
/// sigma_ln = 0.41 + 0.52 r, r = ky/PGA, PGV in cm/s. D = 0 when r >= 1.
EmpiricalEstimate saygili_rathje_2008(double ky_g, double pga_g, double pgv_cms);

/// Rathje and Saygili (2008), JGGE 134(6) 804-814, scalar PGA-M model:
/// ln D = 4.89 - 4.85 r - 19.64 r^2 + 42.49 r^3 - 29.06 r^4 + 0.72 ln PGA + 0.89 (M - 6),
/// sigma_ln = 0.73 + 0.79 r - 0.54 r^2. D = 0 when r >= 1.
EmpiricalEstimate rathje_saygili_2008(double ky_g, double pga_g, double magnitude);

/// Bray and Travasarou (2007), JGGE 133(4) 381-392, eq. (5), Ts >= 0.05 s:
/// ln D = -1.10 - 2.83 ln ky - 0.333 (ln ky)^2 + 0.566 ln ky ln Sa + 3.04 ln Sa
///        - 0.244 (ln Sa)^2 + 1.50 Ts + 0.278 (M - 7),  sigma_ln = 0.66,
/// Sa = Sa(1.5 Ts), 5 % damped [g]; eq. (6), Ts < 0.05 s (rigid): intercept -0.22, no Ts
/// term, and Sa is the PGA (pass the PGA as `sa_g`). Eq. (3):
/// P(D = 0) = 1 - Phi(-1.76 - 3.22 ln ky - 0.484 Ts ln ky + 3.52 ln Sa).
EmpiricalEstimate bray_travasarou_2007(double ky_g, double ts_s, double sa_g, double magnitude);

/// What the models need; a model whose inputs are missing is left out.
struct EmpiricalInputs {
  double ky_g = 0.0;                 ///< yield acceleration [g], > 0
  double pga_g = 0.0;                ///< [g], > 0
  std::optional<double> pgv_cms;     ///< SR08 [cm/s]
  std::optional<double> magnitude;   ///< RS08, BT07 (moment magnitude)
  std::optional<double> ts_s;        ///< BT07: fundamental period of the sliding mass [s]
  std::optional<double> sa_1p5ts_g;  ///< BT07: Sa(1.5 Ts), 5 % damped [g] (PGA when Ts < 0.05 s)
};

/// Every model whose inputs are given, in the order AM88, J07, SR08, RS08, BT07. Invalid
/// values throw InputError (key = the input's name).
std::vector<EmpiricalEstimate> empirical_estimates(const EmpiricalInputs& in);

}  // namespace embank::seismic
