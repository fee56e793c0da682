// The report's plot data (plot_data.h): the model before and after at the data, and the
// strength confidence band, which for a plain least-squares line must be the textbook band
// of the fitted mean, s sqrt(1/n + (x - xbar)^2 / Sxx) (the delta method is exact for a
// reparameterised linear model: tau = c + x tan phi).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "embank/calibration/damping.h"
#include "embank/calibration/plot_data.h"
#include "embank/calibration/strength.h"

namespace embank::calibration {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(PlotData, StrengthBandIsTheTextbookBandOfTheLeastSquaresLine) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 2e3);
  std::vector<double> x, y;
  for (int i = 0; i < 12; ++i) {
    x.push_back(30e3 + 30e3 * i);
    y.push_back(8e3 + x.back() * std::tan(32.0 * kDeg) + g(rng));
  }
  StrengthOptions o;
  o.loss = RobustLoss::kNone;
  o.c_start_pa = 4e3;  // a start away from the optimum: "before" differs from "after"
  o.phi_start_deg = 25.0;
  const auto r = fit_strength(x, y, o);
  const auto j = strength_plot(x, y, r, o.test);
  ASSERT_TRUE(j["curve"].contains("band_low"));
  const double n = static_cast<double>(x.size());
  double xbar = 0, sxx = 0;
  for (double v : x) xbar += v / n;
  for (double v : x) sxx += (v - xbar) * (v - xbar);
  const double s = r.fit.residual_sigma, z = j["band_z"];
  const auto& cx = j["curve"]["x"];
  ASSERT_EQ(cx.size(), 101u);
  for (std::size_t i = 0; i < cx.size(); ++i) {
    const double xi = cx[i], fit = j["curve"]["fitted"][i];
    const double half = z * s * std::sqrt(1.0 / n + (xi - xbar) * (xi - xbar) / sxx);
    EXPECT_NEAR(j["curve"]["band_high"][i].get<double>() - fit, half, 1e-5 * half) << xi;
    EXPECT_NEAR(fit - j["curve"]["band_low"][i].get<double>(), half, 1e-5 * half) << xi;
    EXPECT_NEAR(fit, r.fit.values[0] + xi * std::tan(r.fit.values[1] * kDeg), 1e-9 * std::abs(fit) + 1e-9);
    EXPECT_NEAR(j["curve"]["start"][i].get<double>(), 4e3 + xi * std::tan(25.0 * kDeg), 1e-6);
  }
  // At the data: the residuals after the fit have zero mean (least squares with intercept).
  double mean_after = 0;
  for (std::size_t i = 0; i < x.size(); ++i) mean_after += (y[i] - j["fitted_at_data"][i].get<double>()) / n;
  EXPECT_LT(std::abs(mean_after), 1e-6 * s);
  EXPECT_EQ(j["measured"].get<std::vector<double>>(), y);
}

TEST(PlotData, TriaxialCurveUsesTheFittedLine) {
  std::vector<double> s3{50e3, 100e3, 200e3, 400e3}, s1;
  const double kp = (1 + std::sin(30 * kDeg)) / (1 - std::sin(30 * kDeg));
  for (double v : s3) s1.push_back(v * kp + 2 * 5e3 * std::sqrt(kp));
  StrengthOptions o;
  o.test = StrengthTest::kTriaxial;
  const auto r = fit_strength(s3, s1, o);
  const auto j = strength_plot(s3, s1, r, o.test);
  EXPECT_EQ(j["x_name"], "sigma3");
  for (std::size_t i = 0; i < s3.size(); ++i) EXPECT_NEAR(j["fitted_at_data"][i].get<double>(), s1[i], 1e-6 * s1[i]);
}

TEST(PlotData, FreeVibrationAfterMatchesNoiseFreeRecordAndBeforeDoesNot) {
  std::vector<double> t, y;
  const double h = 0.06, f = 2.5, w = 2 * std::numbers::pi * f, wd = w * std::sqrt(1 - h * h);
  for (int i = 0; i < 600; ++i) {
    const double ti = 0.005 * i;
    t.push_back(ti + 2.0);
    y.push_back(0.01 * std::exp(-h * w * ti) * std::cos(wd * ti + 0.3));
  }
  const auto fit = fit_free_vibration(t, y);
  const auto j = free_vibration_plot(t, y, fit);
  double after = 0, before = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    after = std::max(after, std::abs(j["fitted_at_data"][i].get<double>() - y[i]));
    before = std::max(before, std::abs(j["start_at_data"][i].get<double>() - y[i]));
  }
  EXPECT_LT(after, 1e-8);
  EXPECT_GT(before, after);
  EXPECT_EQ(j["x"].get<std::vector<double>>(), t);
}

TEST(PlotData, TransferCurveSpansTheData) {
  std::vector<double> f, a;
  for (int i = 0; i < 40; ++i) {
    f.push_back(0.5 + 0.25 * i);
    a.push_back(transmissibility(f.back(), 4.0, 0.1));
  }
  const auto fit = fit_transfer_function(f, a);
  const auto j = transfer_function_plot(f, a, fit);
  ASSERT_EQ(j["curve"]["x"].size(), 400u);
  EXPECT_DOUBLE_EQ(j["curve"]["x"][0].get<double>(), f.front());
  EXPECT_DOUBLE_EQ(j["curve"]["x"][399].get<double>(), f.back());
  for (std::size_t i = 0; i < f.size(); ++i) EXPECT_NEAR(j["fitted_at_data"][i].get<double>(), a[i], 1e-6 * a[i]);
}

TEST(PlotData, CovarianceIsEmptyWithoutStandardErrors) {
  FitResult r;
  r.values = {1.0, 2.0};
  EXPECT_TRUE(covariance(r).empty());
  EXPECT_TRUE(std::isnan(prediction_sd(r, [](const std::vector<double>& p) { return p[0]; })));
}

}  // namespace
}  // namespace embank::calibration
