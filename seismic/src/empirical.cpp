// Empirical Newmark-displacement models. The coefficients are those of the papers cited in
// empirical.h; they were cross-checked against two independent implementations (USGS
// SLAMMER's RigidBlockSimplified.java / CoupledSimplified.java and pygeems' slope_disp.py)
// and against worked examples printed with the models (seismic/tests/screening_empirical_test.cpp).

#include "embank/seismic/empirical.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "embank/core/error.h"

namespace embank::seismic {
namespace {

constexpr double kLn10 = std::numbers::ln10;

void check_positive(double x, const char* key, const char* what) {
  if (!(x > 0.0) || !std::isfinite(x)) {
    throw InputError("", 0, key,
                     std::string("expected ") + what + " > 0, got " + std::to_string(x));
  }
}

void check_finite(double x, const char* key, const char* what) {
  if (!std::isfinite(x)) throw InputError("", 0, key, std::string("expected a finite ") + what);
}

/// The common form log D = c0 + log[(1 - r)^p r^-q] of AM88 and J07.
EmpiricalEstimate ratio_model(const char* name, double ky_g, double pga_g, double c0, double p,
                              double q, double sigma_log10) {
  check_positive(ky_g, "ky", "a yield acceleration [g]");
  check_positive(pga_g, "pga", "a PGA [g]");
  EmpiricalEstimate e;
  e.model = name;
  e.sigma_log10 = sigma_log10;
  e.sigma_ln = sigma_log10 * kLn10;
  const double r = ky_g / pga_g;
  if (r < 1.0) e.d_cm = std::pow(10.0, c0) * std::pow(1.0 - r, p) * std::pow(r, -q);
  return e;
}

/// Standard normal cumulative distribution.
double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

}  // namespace

EmpiricalEstimate ambraseys_menu_1988(double ky_g, double pga_g) {
  return ratio_model("AM88", ky_g, pga_g, 0.90, 2.53, 1.09, 0.30);
}

EmpiricalEstimate jibson_2007(double ky_g, double pga_g) {
  return ratio_model("J07", ky_g, pga_g, 0.215, 2.341, 1.438, 0.510);
}

EmpiricalEstimate saygili_rathje_2008(double ky_g, double pga_g, double pgv_cms) {
  check_positive(ky_g, "ky", "a yield acceleration [g]");
  check_positive(pga_g, "pga", "a PGA [g]");
  check_positive(pgv_cms, "pgv", "a PGV [cm/s]");
  EmpiricalEstimate e;
  e.model = "SR08";
  const double r = ky_g / pga_g;
  e.sigma_ln = 0.41 + 0.52 * std::min(r, 1.0);
  if (r < 1.0) {
    const double ln_d = -1.56 - 4.58 * r - 20.84 * r * r + 44.75 * r * r * r -
                        30.50 * r * r * r * r - 0.64 * std::log(pga_g) + 1.55 * std::log(pgv_cms);
    e.d_cm = std::exp(ln_d);
  }
  return e;
}

EmpiricalEstimate rathje_saygili_2008(double ky_g, double pga_g, double magnitude) {
  check_positive(ky_g, "ky", "a yield acceleration [g]");
  check_positive(pga_g, "pga", "a PGA [g]");
  check_finite(magnitude, "magnitude", "magnitude");
  EmpiricalEstimate e;
  e.model = "RS08";
  const double r = ky_g / pga_g;
  const double rc = std::min(r, 1.0);
  e.sigma_ln = 0.73 + 0.79 * rc - 0.54 * rc * rc;
  if (r < 1.0) {
    const double ln_d = 4.89 - 4.85 * r - 19.64 * r * r + 42.49 * r * r * r -
                        29.06 * r * r * r * r + 0.72 * std::log(pga_g) + 0.89 * (magnitude - 6.0);
    e.d_cm = std::exp(ln_d);
  }
  return e;
}

EmpiricalEstimate bray_travasarou_2007(double ky_g, double ts_s, double sa_g, double magnitude) {
  check_positive(ky_g, "ky", "a yield acceleration [g]");
  check_positive(sa_g, "sa", "a spectral acceleration [g]");
  check_finite(magnitude, "magnitude", "magnitude");
  if (!(ts_s >= 0.0) || !std::isfinite(ts_s)) {
    throw InputError("", 0, "ts", "expected a period >= 0 s, got " + std::to_string(ts_s));
  }
  const double lk = std::log(ky_g);
  const double ls = std::log(sa_g);
  const bool rigid = ts_s < 0.05;  // eq. (6)
  const double ln_d = (rigid ? -0.22 : -1.10) - 2.83 * lk - 0.333 * lk * lk + 0.566 * lk * ls +
                      3.04 * ls - 0.244 * ls * ls + (rigid ? 0.0 : 1.50 * ts_s) +
                      0.278 * (magnitude - 7.0);
  EmpiricalEstimate e;
  e.model = "BT07";
  e.d_cm = std::exp(ln_d);
  e.sigma_ln = 0.66;
  e.p_zero = 1.0 - normal_cdf(-1.76 - 3.22 * lk - 0.484 * ts_s * lk + 3.52 * ls);
  return e;
}

std::vector<EmpiricalEstimate> empirical_estimates(const EmpiricalInputs& in) {
  std::vector<EmpiricalEstimate> out;
  out.push_back(ambraseys_menu_1988(in.ky_g, in.pga_g));
  out.push_back(jibson_2007(in.ky_g, in.pga_g));
  if (in.pgv_cms) out.push_back(saygili_rathje_2008(in.ky_g, in.pga_g, *in.pgv_cms));
  if (in.magnitude) out.push_back(rathje_saygili_2008(in.ky_g, in.pga_g, *in.magnitude));
  if (in.magnitude && in.ts_s && in.sa_1p5ts_g) {
    out.push_back(bray_travasarou_2007(in.ky_g, *in.ts_s, *in.sa_1p5ts_g, *in.magnitude));
  }
  return out;
}

}  // namespace embank::seismic
