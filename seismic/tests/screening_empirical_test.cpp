// Empirical displacement models (empirical.h) at inputs with values printed by their authors,
// and which models a set of inputs selects.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "embank/core/error.h"
#include "embank/seismic/empirical.h"

namespace embank::seismic {
namespace {

TEST(Empirical, BrayTravasarouWorkedExample) {
  // The authors' spreadsheet for BT07 (Bray and Travasarou 2007, "BT07-BMT17 Seismic Slope
  // Displacement"): ky = 0.14, Ts = 0.33 s, M 7.5, Sa(1.5 Ts) = 0.483 g -> non-zero
  // displacement 9.77 cm (eq. 5), sigma 0.66, P(D = 0) = 0.01 (eq. 3).
  const EmpiricalEstimate e = bray_travasarou_2007(0.14, 0.33, 0.483, 7.5);
  EXPECT_EQ(e.model, "BT07");
  EXPECT_NEAR(e.d_cm, 9.77, 0.006);
  EXPECT_DOUBLE_EQ(e.sigma_ln, 0.66);
  ASSERT_TRUE(e.p_zero.has_value());
  EXPECT_NEAR(*e.p_zero, 0.01, 0.005);
}

TEST(Empirical, BrayTravasarouProbabilityOfZeroDisplacementTable1) {
  // BT07 Table 1 (as quoted in pygeems' tests): (ky, Ts, Sa(1.5Ts)) -> P(D = 0). Eq. (3)
  // does not involve the magnitude. Ts = 0 is the rigid case (Sa = PGA, eq. 6).
  struct Row {
    double ky, ts, sa, p0;
  };
  for (const Row& r :
       {Row{0.35, 0.45, 0.43, 0.85}, Row{0.08, 0.00, 0.24, 0.10}, Row{0.14, 0.33, 0.94, 0.00}}) {
    EXPECT_NEAR(*bray_travasarou_2007(r.ky, r.ts, r.sa, 7.0).p_zero, r.p0, 0.025)
        << "ky " << r.ky << " Ts " << r.ts;
  }
}

TEST(Empirical, BrayTravasarouRigidFormBelow50ms) {
  // Eq. (6), Ts < 0.05 s: intercept -0.22 and no Ts term.
  const double lk = std::log(0.1), ls = std::log(0.4);
  const double ln_d = -0.22 - 2.83 * lk - 0.333 * lk * lk + 0.566 * lk * ls + 3.04 * ls -
                      0.244 * ls * ls + 0.278 * (6.5 - 7.0);
  EXPECT_NEAR(bray_travasarou_2007(0.1, 0.04, 0.4, 6.5).d_cm, std::exp(ln_d), 1e-12);
  EXPECT_NEAR(bray_travasarou_2007(0.1, 0.0, 0.4, 6.5).d_cm, std::exp(ln_d), 1e-12);
}

TEST(Empirical, SaygiliRathjeWorkedExamples) {
  // Rathje et al. (2014, Bull. Earthq. Eng. 12) apply both 2008 models at ky = 0.1
  // (values as quoted in pygeems' tests, printed to the cm): PGA-M (M 6.75) and PGA-PGV.
  EXPECT_NEAR(rathje_saygili_2008(0.1, 0.54, 6.75).d_cm, 43.0, 2.0);
  EXPECT_NEAR(saygili_rathje_2008(0.1, 0.54, 42.0).d_cm, 29.0, 2.0);
  EXPECT_NEAR(rathje_saygili_2008(0.1, 0.88, 6.75).d_cm, 113.0, 2.0);
  EXPECT_NEAR(saygili_rathje_2008(0.1, 0.88, 71.0).d_cm, 81.0, 2.0);
  // Their standard deviations at r = ky/PGA = 0.25.
  EXPECT_NEAR(saygili_rathje_2008(0.1, 0.4, 30.0).sigma_ln, 0.41 + 0.52 * 0.25, 1e-15);
  EXPECT_NEAR(rathje_saygili_2008(0.1, 0.4, 7.0).sigma_ln, 0.73 + 0.79 * 0.25 - 0.54 * 0.0625,
              1e-15);
}

TEST(Empirical, AmbraseysMenuAndJibsonRatioModels) {
  // r = 0.25: AM88 10^0.90 0.75^2.53 0.25^-1.09 = 17.384 cm; J07 10^0.215 0.75^2.341
  // 0.25^-1.438 = 6.1416 cm (evaluated by hand from the published equations).
  const EmpiricalEstimate am = ambraseys_menu_1988(0.1, 0.4);
  const EmpiricalEstimate j = jibson_2007(0.1, 0.4);
  EXPECT_NEAR(am.d_cm, 17.384, 1e-3);
  EXPECT_NEAR(j.d_cm, 6.1416, 1e-4);
  EXPECT_DOUBLE_EQ(*am.sigma_log10, 0.30);
  EXPECT_DOUBLE_EQ(*j.sigma_log10, 0.510);
  EXPECT_NEAR(am.sigma_ln, 0.30 * std::numbers::ln10, 1e-15);
  EXPECT_NEAR(j.sigma_ln, 0.510 * std::numbers::ln10, 1e-15);
  // Displacement falls as ky approaches PGA, and is zero from there on.
  EXPECT_GT(jibson_2007(0.1, 0.4).d_cm, jibson_2007(0.2, 0.4).d_cm);
  EXPECT_EQ(jibson_2007(0.4, 0.4).d_cm, 0.0);
  EXPECT_EQ(ambraseys_menu_1988(0.5, 0.4).d_cm, 0.0);
  EXPECT_EQ(saygili_rathje_2008(0.5, 0.4, 30.0).d_cm, 0.0);
  EXPECT_EQ(rathje_saygili_2008(0.5, 0.4, 7.0).d_cm, 0.0);
}

TEST(Empirical, ModelsWhoseInputsAreGiven) {
  EmpiricalInputs in;
  in.ky_g = 0.1;
  in.pga_g = 0.4;
  auto names = [](const std::vector<EmpiricalEstimate>& v) {
    std::string s;
    for (const auto& e : v) s += e.model + " ";
    return s;
  };
  EXPECT_EQ(names(empirical_estimates(in)), "AM88 J07 ");
  in.pgv_cms = 30.0;
  EXPECT_EQ(names(empirical_estimates(in)), "AM88 J07 SR08 ");
  in.ts_s = 0.3;
  in.sa_1p5ts_g = 0.6;
  EXPECT_EQ(names(empirical_estimates(in)), "AM88 J07 SR08 ");  // BT07 needs M too
  in.magnitude = 7.0;
  EXPECT_EQ(names(empirical_estimates(in)), "AM88 J07 SR08 RS08 BT07 ");
}

TEST(Empirical, RejectsBadInput) {
  EXPECT_THROW(jibson_2007(0.0, 0.4), InputError);
  EXPECT_THROW(ambraseys_menu_1988(0.1, -0.4), InputError);
  EXPECT_THROW(saygili_rathje_2008(0.1, 0.4, 0.0), InputError);
  EXPECT_THROW(bray_travasarou_2007(0.1, -0.1, 0.4, 7.0), InputError);
  EXPECT_THROW(bray_travasarou_2007(0.1, 0.3, 0.0, 7.0), InputError);
  EXPECT_THROW(rathje_saygili_2008(0.1, 0.4, std::nan("")), InputError);
}

}  // namespace
}  // namespace embank::seismic
