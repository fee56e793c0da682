#include "embank/calibration/strength.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "embank/core/error.h"
#include "fit_util.h"

namespace embank::calibration {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// One failure point; x = {c [Pa], phi [deg]}.
struct StrengthResidual {
  double x, y;
  StrengthTest test;
  template <typename T>
  bool operator()(const T* const p, T* r) const {
    r[0] = y - mohr_coulomb_failure(test, x, p[0], p[1]);
    return true;
  }
};

/// Ordinary least-squares line y = a + b x.
std::pair<double, double> line_fit(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double d = n * sxx - sx * sx;
  const double b = d != 0.0 ? (n * sxy - sx * sy) / d : 0.0;
  return {(sy - b * sx) / n, b};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

const char* test_name(StrengthTest t) { return t == StrengthTest::kDirectShear ? "direct_shear" : "triaxial"; }
const char* loss_name(RobustLoss l) {
  return l == RobustLoss::kHuber ? "huber" : l == RobustLoss::kCauchy ? "cauchy" : "none";
}
const char* fit_name(solver::DpFit f) {
  return f == solver::DpFit::kOuter ? "outer" : f == solver::DpFit::kInner ? "inner" : "plane_strain";
}

}  // namespace

StrengthResult fit_strength(const std::vector<double>& x, const std::vector<double>& y, const StrengthOptions& opt) {
  if (x.size() != y.size() || x.size() < 3) {
    throw InputError("", 0, "data", "a strength fit needs at least 3 failure points (c and phi, plus one to estimate the scatter)");
  }
  const auto [a, b] = line_fit(x, y);
  double c0 = 0.0, phi0 = 0.0;
  if (opt.test == StrengthTest::kDirectShear) {
    if (!(b > 0.0)) throw InputError("", 0, "data", "tau does not grow with sigma_n: no friction angle can be fitted");
    c0 = a;
    phi0 = std::atan(b) / kDeg;
  } else {
    if (!(b > 1.0)) throw InputError("", 0, "data", "sigma1 / sigma3 slope is not above 1: no friction angle can be fitted");
    c0 = a / (2.0 * std::sqrt(b));
    phi0 = std::asin((b - 1.0) / (b + 1.0)) / kDeg;
  }
  double p[2] = {std::isnan(opt.c_start_pa) ? c0 : opt.c_start_pa,
                 std::isnan(opt.phi_start_deg) ? phi0 : opt.phi_start_deg};
  p[0] = std::clamp(p[0], opt.c_min_pa, opt.c_max_pa);
  p[1] = std::clamp(p[1], opt.phi_min_deg, opt.phi_max_deg);

  StrengthResult out;
  out.loss_scale_pa = opt.loss_scale_pa;
  if (opt.loss != RobustLoss::kNone && !(out.loss_scale_pa > 0.0)) {
    std::vector<double> res(x.size());
    double ymax = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      res[i] = y[i] - (a + b * x[i]);
      ymax = std::max(ymax, std::abs(y[i]));
    }
    const double med = median(res);
    for (auto& r : res) r = std::abs(r - med);
    out.loss_scale_pa = 1.345 * 1.4826 * median(res);
    if (!(out.loss_scale_pa > 0.0)) out.loss_scale_pa = 1e-6 * std::max(ymax, 1.0);
  }

  ceres::Problem problem;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ceres::LossFunction* loss = nullptr;
    if (opt.loss == RobustLoss::kHuber) loss = new ceres::HuberLoss(out.loss_scale_pa);
    if (opt.loss == RobustLoss::kCauchy) loss = new ceres::CauchyLoss(out.loss_scale_pa);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<StrengthResidual, 1, 2>(new StrengthResidual{x[i], y[i], opt.test}), loss, p);
  }
  problem.SetParameterLowerBound(p, 0, opt.c_min_pa);
  problem.SetParameterUpperBound(p, 0, opt.c_max_pa);
  problem.SetParameterLowerBound(p, 1, opt.phi_min_deg);
  problem.SetParameterUpperBound(p, 1, opt.phi_max_deg);
  out.fit.names = {"c_pa", "phi_deg"};
  out.fit.start = {p[0], p[1]};
  out.fit.lower = {opt.c_min_pa, opt.phi_min_deg};
  out.fit.upper = {opt.c_max_pa, opt.phi_max_deg};
  ceres::Solver::Summary summary;
  ceres::Solve(detail::solver_options(), &problem, &summary);
  detail::fill_summary(summary, out.fit);
  out.fit.values = {p[0], p[1]};
  detail::fill_covariance(problem, p, 2, static_cast<int>(x.size()), summary.final_cost, out.fit);
  if (p[0] <= opt.c_min_pa || p[0] >= opt.c_max_pa || p[1] <= opt.phi_min_deg || p[1] >= opt.phi_max_deg) {
    out.fit.warnings.push_back("a parameter ended on its bound: its standard error does not describe the bound");
  }

  // Matching Drucker-Prager parameters and their standard errors (delta method).
  const double psi = std::min(opt.dilatancy_deg, p[1]);
  out.dp = solver::drucker_prager_fit(p[0], p[1], psi, opt.dp_fit);
  out.alpha_se = out.kappa_se_pa = std::nan("");
  if (out.fit.std_error.size() == 2) {
    double jac[2][2];  // d(alpha, kappa) / d(c, phi)
    const double hc = std::max(1e-6 * std::abs(p[0]), 1e-3), hp = 1e-5;
    for (int k = 0; k < 2; ++k) {
      double lo[2] = {p[0], p[1]}, hi[2] = {p[0], p[1]};
      const double h = k == 0 ? hc : hp;
      lo[k] -= h;
      hi[k] += h;
      const auto dl = solver::drucker_prager_fit(lo[0], lo[1], std::min(opt.dilatancy_deg, lo[1]), opt.dp_fit);
      const auto dh = solver::drucker_prager_fit(hi[0], hi[1], std::min(opt.dilatancy_deg, hi[1]), opt.dp_fit);
      jac[0][k] = (dh.alpha - dl.alpha) / (2 * h);
      jac[1][k] = (dh.kappa - dl.kappa) / (2 * h);
    }
    double cov[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        cov[i][j] = out.fit.correlation[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] *
                    out.fit.std_error[static_cast<std::size_t>(i)] * out.fit.std_error[static_cast<std::size_t>(j)];
    auto var = [&](int row) {
      double v = 0.0;
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) v += jac[row][i] * cov[i][j] * jac[row][j];
      return std::sqrt(std::max(v, 0.0));
    };
    out.alpha_se = var(0);
    out.kappa_se_pa = var(1);
  }
  return out;
}

nlohmann::json to_json(const StrengthResult& r, const StrengthOptions& opt) {
  nlohmann::json j = to_json(r.fit);
  j["test"] = test_name(opt.test);
  j["loss"] = loss_name(opt.loss);
  j["loss_scale_pa"] = r.loss_scale_pa;
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  j["drucker_prager"] = {{"fit", fit_name(opt.dp_fit)},
                         {"dilatancy_deg", std::min(opt.dilatancy_deg, r.fit.values[1])},
                         {"alpha", r.dp.alpha},
                         {"kappa_pa", r.dp.kappa},
                         {"beta", r.dp.beta},
                         {"alpha_se", num(r.alpha_se)},
                         {"kappa_se_pa", num(r.kappa_se_pa)}};
  return j;
}

}  // namespace embank::calibration
