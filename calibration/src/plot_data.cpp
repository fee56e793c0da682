#include "embank/calibration/plot_data.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <utility>

#include "embank/calibration/damping.h"
#include "embank/seismic/spectrum.h"

namespace embank::calibration {
namespace {

using nlohmann::json;

/// 95 % two-sided normal quantile: the band is the fitted line +- kBandZ standard deviations.
constexpr double kBandZ = 1.959964;

json base(const char* kind, const char* xn, const char* xu, const char* yn, const char* yu, bool xlog, bool ylog) {
  return {{"kind", kind}, {"x_name", xn}, {"x_unit", xu}, {"y_name", yn}, {"y_unit", yu}, {"x_log", xlog},
          {"y_log", ylog}};
}

using Model = std::function<double(const std::vector<double>&, double)>;

/// The model at xs with the start and with the fitted parameters.
std::pair<std::vector<double>, std::vector<double>> start_and_fitted(const Model& model, const FitResult& fit,
                                                                     const std::vector<double>& xs) {
  std::vector<double> s, f;
  for (double x : xs) {
    s.push_back(model(fit.start, x));
    f.push_back(model(fit.values, x));
  }
  return {s, f};
}

/// The data points of a plot: x, the measurements and the model before and after the fit.
void set_data(json& j, const std::vector<double>& x, const std::vector<double>& measured,
              const std::vector<double>& start, const std::vector<double>& fitted) {
  j["x"] = x;
  j["measured"] = measured;
  j["start_at_data"] = start;
  j["fitted_at_data"] = fitted;
}

}  // namespace

std::vector<std::vector<double>> covariance(const FitResult& fit) {
  const std::size_t p = fit.values.size();
  if (fit.std_error.size() != p || fit.correlation.size() != p) return {};
  std::vector<std::vector<double>> c(p, std::vector<double>(p));
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < p; ++j) c[i][j] = fit.std_error[i] * fit.std_error[j] * fit.correlation[i][j];
  return c;
}

double prediction_sd(const FitResult& fit, const std::function<double(const std::vector<double>&)>& g) {
  const auto c = covariance(fit);
  if (c.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t p = fit.values.size();
  std::vector<double> grad(p);
  for (std::size_t k = 0; k < p; ++k) {
    const double h = 1e-6 * std::max(std::abs(fit.values[k]), 1e-6);
    auto lo = fit.values, hi = fit.values;
    lo[k] -= h;
    hi[k] += h;
    grad[k] = (g(hi) - g(lo)) / (2.0 * h);
  }
  double v = 0.0;
  for (std::size_t i = 0; i < p; ++i)
    for (std::size_t j = 0; j < p; ++j) v += grad[i] * c[i][j] * grad[j];
  return std::sqrt(std::max(v, 0.0));
}

json strength_plot(const std::vector<double>& x, const std::vector<double>& y, const StrengthResult& r,
                   StrengthTest test) {
  const bool ds = test == StrengthTest::kDirectShear;
  json j = ds ? base("strength", "sigma_n", "Pa", "tau", "Pa", false, false)
              : base("strength", "sigma3", "Pa", "sigma1", "Pa", false, false);
  const auto& f = r.fit;
  auto model = [&](const std::vector<double>& p, double xi) { return mohr_coulomb_failure(test, xi, p[0], p[1]); };
  const auto [sd, sf] = start_and_fitted(model, f, x);
  set_data(j, x, y, sd, sf);
  const double xmax = 1.1 * *std::max_element(x.begin(), x.end());
  std::vector<double> cx, cs, cf, lo, hi;
  const bool band = !covariance(f).empty();
  for (int i = 0; i <= 100; ++i) {
    const double xi = xmax * i / 100.0;
    cx.push_back(xi);
    cs.push_back(model(f.start, xi));
    cf.push_back(model(f.values, xi));
    if (band) {
      const double s = prediction_sd(f, [&](const std::vector<double>& p) { return model(p, xi); });
      lo.push_back(cf.back() - kBandZ * s);
      hi.push_back(cf.back() + kBandZ * s);
    }
  }
  j["curve"] = {{"x", cx}, {"start", cs}, {"fitted", cf}};
  if (band) {
    j["curve"]["band_low"] = lo;
    j["curve"]["band_high"] = hi;
    j["band_z"] = kBandZ;
    j["band_level"] = 0.95;
  }
  return j;
}

json free_vibration_plot(const std::vector<double>& t, const std::vector<double>& y, const FitResult& fit) {
  json j = base("free_vibration", "t", "s", "response", "record unit", false, false);
  auto model = [&](const std::vector<double>& p, double ti) { return free_vibration_response(ti - t.front(), p.data()); };
  const auto [sd, sf] = start_and_fitted(model, fit, t);
  set_data(j, t, y, sd, sf);
  j["curve"] = {{"x", t}, {"start", sd}, {"fitted", sf}};
  return j;
}

json transfer_function_plot(const std::vector<double>& f_hz, const std::vector<double>& amplification,
                            const FitResult& fit) {
  json j = base("transfer_function", "f", "Hz", "|H|", "-", false, false);
  auto model = [](const std::vector<double>& p, double f) { return transmissibility(f, p[1], p[0]); };
  const auto [sd, sf] = start_and_fitted(model, fit, f_hz);
  set_data(j, f_hz, amplification, sd, sf);
  std::vector<double> cx;
  const double a = f_hz.front(), b = f_hz.back();
  for (int i = 0; i < 400; ++i) cx.push_back(a + (b - a) * i / 399.0);
  const auto [cs, cf] = start_and_fitted(model, fit, cx);
  j["curve"] = {{"x", cx}, {"start", cs}, {"fitted", cf}};
  return j;
}

json response_spectrum_plot(const seismic::Record& record, const std::vector<double>& periods_s,
                            const std::vector<double>& sa_mps2, const FitResult& fit) {
  json j = base("response_spectrum", "T", "s", "Sa", "g", true, true);
  auto sa_g = [&](double h) {
    seismic::SpectrumOptions o;
    o.damping = h;
    o.periods = periods_s;
    auto s = seismic::response_spectrum(record, o).sa_mps2;
    for (auto& v : s) v /= seismic::kStandardGravity;
    return s;
  };
  std::vector<double> meas = sa_mps2;
  for (auto& v : meas) v /= seismic::kStandardGravity;
  const auto sd = sa_g(fit.start[0]);
  const auto sf = sa_g(fit.values[0]);
  set_data(j, periods_s, meas, sd, sf);
  j["curve"] = {{"x", periods_s}, {"start", sd}, {"fitted", sf}};
  return j;
}

}  // namespace embank::calibration
