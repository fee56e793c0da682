// Element-level fits: synthetic data with seeded noise are recovered to the noise level,
// robust losses resist outliers, and a badly conditioned data set is flagged.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "embank/calibration/damping.h"
#include "embank/calibration/strength.h"
#include "embank/core/error.h"
#include "embank/seismic/spectrum.h"
#include "embank/seismic/synth.h"

namespace embank::calibration {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct ShearData {
  std::vector<double> sigma, tau;
};

ShearData direct_shear(double c, double phi, double lo, double hi, int n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  ShearData d;
  for (int i = 0; i < n; ++i) {
    const double s = lo + (hi - lo) * i / (n - 1);
    d.sigma.push_back(s);
    d.tau.push_back(c + s * std::tan(phi * kDeg) + (noise > 0 ? g(rng) : 0.0));
  }
  return d;
}

TEST(Strength, NoiseFreeDirectShearIsExact) {
  const auto d = direct_shear(10e3, 30.0, 25e3, 400e3, 8, 0.0, 1);
  const auto r = fit_strength(d.sigma, d.tau, {});
  EXPECT_NEAR(r.fit.value("c_pa"), 10e3, 1e-6 * 10e3);
  EXPECT_NEAR(r.fit.value("phi_deg"), 30.0, 1e-8);
}

TEST(Strength, DirectShearRecoversTruthToTheNoiseLevel) {
  // Gaussian noise of 2 kPa on tau: the fit is within 3 standard errors of the truth; without
  // a robust loss the standard error of phi is the textbook one (s / sqrt(Sxx) for the slope
  // tan phi, s the residual standard deviation), and the Huber fit's is within 40 % of it.
  const double noise = 2e3;
  const auto d = direct_shear(10e3, 30.0, 25e3, 400e3, 20, noise, 42);
  const auto r = fit_strength(d.sigma, d.tau, {});
  ASSERT_EQ(r.fit.std_error.size(), 2u);
  EXPECT_LT(std::abs(r.fit.value("c_pa") - 10e3), 3.0 * r.fit.error("c_pa"));
  EXPECT_LT(std::abs(r.fit.value("phi_deg") - 30.0), 3.0 * r.fit.error("phi_deg"));
  StrengthOptions plain;
  plain.loss = RobustLoss::kNone;
  const auto ls = fit_strength(d.sigma, d.tau, plain);
  double mean = 0, sxx = 0;
  for (double s : d.sigma) mean += s / d.sigma.size();
  for (double s : d.sigma) sxx += (s - mean) * (s - mean);
  const double se_slope = ls.fit.residual_sigma / std::sqrt(sxx);
  const double c2 = std::pow(std::cos(ls.fit.value("phi_deg") * kDeg), 2);
  const double se_phi_deg = se_slope * c2 / kDeg;  // d phi = cos^2 phi d tan phi
  EXPECT_NEAR(ls.fit.error("phi_deg"), se_phi_deg, 1e-6 * se_phi_deg);
  EXPECT_NEAR(r.fit.error("phi_deg"), se_phi_deg, 0.4 * se_phi_deg);
  EXPECT_NEAR(r.fit.residual_sigma, noise, 0.4 * noise);
  EXPECT_FALSE(r.fit.ill_conditioned);
  EXPECT_LT(r.fit.correlation[0][1], 0.0);  // c and phi trade off: negative correlation
}

TEST(Strength, TriaxialRecoversTruth) {
  const double c = 15e3, phi = 34.0, sp = std::sin(phi * kDeg), kp = (1 + sp) / (1 - sp);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 3e3);
  std::vector<double> s3, s1;
  for (double x : {50e3, 100e3, 150e3, 200e3, 300e3, 400e3}) {
    s3.push_back(x);
    s1.push_back(x * kp + 2 * c * std::sqrt(kp) + g(rng));
  }
  StrengthOptions o;
  o.test = StrengthTest::kTriaxial;
  const auto r = fit_strength(s3, s1, o);
  EXPECT_LT(std::abs(r.fit.value("c_pa") - c), 3.0 * r.fit.error("c_pa"));
  EXPECT_LT(std::abs(r.fit.value("phi_deg") - phi), 3.0 * r.fit.error("phi_deg"));
  EXPECT_LT(r.fit.error("phi_deg"), 1.0);
}

TEST(Strength, HuberResistsAnOutlier) {
  auto d = direct_shear(10e3, 30.0, 25e3, 400e3, 12, 1e3, 3);
  d.tau[6] += 80e3;  // one bad specimen
  StrengthOptions plain;
  plain.loss = RobustLoss::kNone;
  const auto ls = fit_strength(d.sigma, d.tau, plain);
  const auto hub = fit_strength(d.sigma, d.tau, {});
  StrengthOptions cau;
  cau.loss = RobustLoss::kCauchy;
  const auto ca = fit_strength(d.sigma, d.tau, cau);
  const double e_ls = std::abs(ls.fit.value("c_pa") - 10e3), e_h = std::abs(hub.fit.value("c_pa") - 10e3),
               e_c = std::abs(ca.fit.value("c_pa") - 10e3);
  EXPECT_LT(e_h, 0.5 * e_ls);
  EXPECT_LT(e_c, 0.5 * e_ls);
  EXPECT_GT(hub.loss_scale_pa, 0.0);
}

TEST(Strength, ClusteredNormalStressesAreFlaggedIllConditioned) {
  // All specimens at nearly the same normal stress far from zero: only the shear strength
  // there is determined, c and phi trade off one for one.
  const auto bad = direct_shear(10e3, 30.0, 200e3, 204e3, 6, 500.0, 5);
  const auto r = fit_strength(bad.sigma, bad.tau, {});
  EXPECT_TRUE(r.fit.ill_conditioned);
  EXPECT_GT(r.fit.max_correlation, kCorrelationLimit);
  EXPECT_FALSE(r.fit.warnings.empty());
  const auto good = direct_shear(10e3, 30.0, 25e3, 400e3, 6, 500.0, 5);
  EXPECT_FALSE(fit_strength(good.sigma, good.tau, {}).fit.ill_conditioned);
}

TEST(Strength, DruckerPragerMatchesTheFittedValues) {
  const auto d = direct_shear(20e3, 25.0, 25e3, 300e3, 8, 1e3, 9);
  for (auto fit : {solver::DpFit::kPlaneStrain, solver::DpFit::kOuter, solver::DpFit::kInner}) {
    StrengthOptions o;
    o.dp_fit = fit;
    o.dilatancy_deg = 5.0;
    const auto r = fit_strength(d.sigma, d.tau, o);
    const auto ref = solver::drucker_prager_fit(r.fit.value("c_pa"), r.fit.value("phi_deg"), 5.0, fit);
    EXPECT_DOUBLE_EQ(r.dp.alpha, ref.alpha);
    EXPECT_DOUBLE_EQ(r.dp.kappa, ref.kappa);
    EXPECT_GT(r.alpha_se, 0.0);
    EXPECT_GT(r.kappa_se_pa, 0.0);
  }
}

TEST(Strength, TooFewPointsIsAnInputError) {
  EXPECT_THROW(fit_strength({1e3, 2e3}, {1e3, 2e3}, {}), InputError);
  EXPECT_THROW(fit_strength({1e3, 2e3, 3e3}, {3e3, 2e3, 1e3}, {}), InputError);  // no friction
}

std::pair<std::vector<double>, std::vector<double>> decay(double h, double f, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  std::vector<double> t, y;
  const double w = 2 * std::numbers::pi * f, wd = w * std::sqrt(1 - h * h);
  for (int i = 0; i < 800; ++i) {
    const double ti = 0.005 * i;
    t.push_back(ti + 1.0);  // the record need not start at 0
    y.push_back(0.02 * std::exp(-h * w * ti) * std::cos(wd * ti + 0.4) + 0.001 + (noise > 0 ? g(rng) : 0.0));
  }
  return {t, y};
}

TEST(Damping, FreeVibrationRecoversHAndF) {
  const auto [t, y] = decay(0.05, 2.0, 2e-4, 11);
  const auto r = fit_free_vibration(t, y);
  ASSERT_EQ(r.std_error.size(), 5u);
  EXPECT_LT(std::abs(r.value("h") - 0.05), 3.0 * r.error("h"));
  EXPECT_LT(std::abs(r.value("f_hz") - 2.0), 3.0 * r.error("f_hz"));
  EXPECT_LT(r.error("h"), 0.002);  // 1 % noise of the first amplitude: h to a few percent
  EXPECT_NEAR(r.residual_sigma, 2e-4, 0.2e-4);
  EXPECT_FALSE(r.ill_conditioned);
}

TEST(Damping, FreeVibrationNoiseFreeIsExact) {
  const auto [t, y] = decay(0.08, 3.5, 0.0, 1);
  const auto r = fit_free_vibration(t, y);
  EXPECT_NEAR(r.value("h"), 0.08, 1e-7);
  EXPECT_NEAR(r.value("f_hz"), 3.5, 1e-7);
}

TEST(Damping, TooShortRecordIsAnInputError) {
  std::vector<double> t, y;
  for (int i = 0; i < 50; ++i) {
    t.push_back(0.01 * i);
    y.push_back(std::cos(2 * std::numbers::pi * 0.5 * t.back()));
  }
  EXPECT_THROW(fit_free_vibration(t, y), InputError);
}

TEST(Damping, TransferFunctionRecoversHAndFn) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 0.02);
  std::vector<double> f, a;
  for (int i = 1; i <= 60; ++i) {
    f.push_back(0.1 * i);
    a.push_back(transmissibility(f.back(), 3.0, 0.1) + g(rng));  // additive noise, as the fit assumes
  }
  const auto r = fit_transfer_function(f, a);
  EXPECT_LT(std::abs(r.value("h") - 0.1), 3.0 * r.error("h"));
  EXPECT_LT(std::abs(r.value("f_hz") - 3.0), 3.0 * r.error("f_hz"));
  EXPECT_LT(r.error("h"), 0.01);
}

TEST(Damping, ResponseSpectrumRecoversH) {
  // Sa of a seeded synthetic record at h = 0.07, 2 % relative scatter: h recovered within
  // 3 standard errors and 5 %.
  seismic::SynthOptions so;
  so.duration_s = 10.0;
  so.pga_g = 0.3;
  so.seed = 3;
  const auto rec = seismic::synthesize(so);
  seismic::SpectrumOptions o;
  o.damping = 0.07;
  for (int i = 0; i < 20; ++i) o.periods.push_back(0.05 * std::pow(40.0, i / 19.0));
  const auto spec = seismic::response_spectrum(rec, o);
  std::mt19937 rng(4);
  std::normal_distribution<double> g(0.0, 0.02);
  std::vector<double> sa = spec.sa_mps2;
  for (auto& v : sa) v *= 1.0 + g(rng);
  const auto r = fit_response_spectrum(rec, o.periods, sa);
  EXPECT_LT(std::abs(r.value("h") - 0.07), 3.0 * r.error("h"));
  EXPECT_NEAR(r.value("h"), 0.07, 0.05 * 0.07);
  EXPECT_NEAR(r.residual_sigma, 0.02, 0.01);
  const auto exact = fit_response_spectrum(rec, o.periods, spec.sa_mps2);
  EXPECT_NEAR(exact.value("h"), 0.07, 1e-5);
}

TEST(Damping, RayleighGivesHAtBothFrequenciesAndLessBetween) {
  const double h = 0.05, f1 = 2.0, f2 = 15.0;
  const auto rc = rayleigh_coefficients(h, f1, f2);
  auto ratio = [&](double f) {
    const double w = 2 * std::numbers::pi * f;
    return rc.a0_per_s / (2 * w) + rc.a1_s * w / 2;
  };
  EXPECT_NEAR(ratio(f1), h, 1e-14);
  EXPECT_NEAR(ratio(f2), h, 1e-14);
  EXPECT_LT(ratio(5.0), h);
}

}  // namespace
}  // namespace embank::calibration
