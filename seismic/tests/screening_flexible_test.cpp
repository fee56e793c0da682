// Decoupled and coupled flexible sliding blocks (newmark.h): the stiff-slope limit, the
// damping and modulus laws, the equivalent-linear fixed point, polarity, bad input. The
// comparison with published SLAMMER v1.1 results is in screening_slammer_test.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/newmark.h"

namespace embank::seismic {
namespace {

constexpr double kG = 9.81;
constexpr double kDt = 0.005;

/// A few cycles of a decaying 1.5 Hz sine plus a 4 Hz component, peak about `peak_g`.
std::vector<double> test_motion(double peak_g, double seconds = 8.0) {
  std::vector<double> a;
  const auto n = static_cast<std::size_t>(std::lround(seconds / kDt));
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * kDt;
    const double env = t < 4.0 ? std::sin(std::numbers::pi * t / 4.0) : 0.0;
    a.push_back(peak_g * kG * env *
                (0.8 * std::sin(2.0 * std::numbers::pi * 1.5 * t) +
                 0.3 * std::sin(2.0 * std::numbers::pi * 4.0 * t + 0.7)));
  }
  return a;
}

FlexibleOptions opts(double scale = 1.0) {
  FlexibleOptions o;
  o.gravity_mps2 = kG;
  o.scale = scale;
  return o;
}

FlexibleSlope slope(double h, double vs, double vb, double damping) {
  FlexibleSlope s;
  s.height_m = h;
  s.vs_slope_mps = vs;
  s.vs_base_mps = vb;
  s.damping = damping;
  return s;
}

TEST(FlexibleBlock, RadiationDampingLaw) {
  // SLAMMER: min(0.2, 0.55016 (Vbase/Vslope)^-0.9904).
  EXPECT_DOUBLE_EQ(radiation_damping(600, 600), 0.2);  // 0.55 capped
  EXPECT_NEAR(radiation_damping(1800, 600), 0.55016 * std::pow(3.0, -0.9904), 1e-15);
  EXPECT_NEAR(radiation_damping(1800, 600), 0.185331, 1e-6);
  EXPECT_LT(radiation_damping(6000, 600), radiation_damping(1800, 600));
}

TEST(FlexibleBlock, HyperbolicModulusAndDamping) {
  const double gr = 1e-3;
  EXPECT_DOUBLE_EQ(hyperbolic_modulus_ratio(gr, gr), 0.5);
  EXPECT_DOUBLE_EQ(hyperbolic_modulus_ratio(0.0, gr), 1.0);
  // At gamma = gamma_r: D_Masing = (1/pi) (8 (1 - ln 2) - 2).
  const double masing = (8.0 * (1.0 - std::log(2.0)) - 2.0) / std::numbers::pi;
  EXPECT_NEAR(hyperbolic_soil_damping(gr, gr), 0.62 * std::pow(0.5, 0.1) * masing + 0.01, 1e-14);
  EXPECT_NEAR(hyperbolic_soil_damping(gr, gr), 0.0937492, 1e-7);
  // Small strain: D_Masing ~ (2 / 3 pi) x for x = gamma / gamma_r -> 0, so
  // D ~ 0.01 + 0.62 (2 / 3 pi) x, on both sides of the switch to the series at x = 1e-4.
  EXPECT_NEAR(hyperbolic_soil_damping(0.0, gr), 0.01, 1e-15);
  for (double x : {0.99e-4, 1.01e-4, 1e-6}) {
    EXPECT_NEAR(hyperbolic_soil_damping(x * gr, gr),
                0.01 + 0.62 * 2.0 / (3.0 * std::numbers::pi) * x, 5e-9)
        << "x = " << x;
  }
  // Large strain: D_Masing -> 2/pi while (G/Gmax)^0.1 -> 0 slowly.
  const double big = 1e4 * gr;
  EXPECT_NEAR(hyperbolic_soil_damping(big, gr),
              0.62 * std::pow(1.0 / (1.0 + 1e4), 0.1) *
                      (4.0 * (1e4 - std::log1p(1e4)) * (1.0 + 1e4) / 1e8 - 2.0) / std::numbers::pi +
                  0.01,
              1e-12);
}

TEST(FlexibleBlock, StiffSlopeGivesTheRigidBlock) {
  // H = 5 m, Vs = 2000 m/s: f1 = Vs / 4H = 100 Hz against a 1.5-4 Hz motion; the equivalent
  // acceleration is the ground's to < 0.1 %, and both flexible methods tend to the rigid
  // block (same polarity convention).
  const auto a = test_motion(0.5);
  const YieldAcceleration ky(0.15);
  RigidBlockOptions ro;
  ro.gravity_mps2 = kG;
  const auto rigid = rigid_block(a, kDt, ky, ro);
  ASSERT_GT(rigid.normal_m, 0.01);
  ASSERT_GT(rigid.inverse_m, 0.01);
  const FlexibleSlope s = slope(5.0, 2000.0, 2000.0, 0.0);
  const auto dec = decoupled_block(a, kDt, ky, s, opts());
  const auto cpl = coupled_block(a, kDt, ky, s, opts());
  for (const auto* r : {&dec, &cpl}) {
    EXPECT_NEAR(r->displacement.normal_m, rigid.normal_m, 0.01 * rigid.normal_m);
    EXPECT_NEAR(r->displacement.inverse_m, rigid.inverse_m, 0.01 * rigid.inverse_m);
  }
  double pga = 0.0;
  for (double x : a) pga = std::max(pga, std::abs(x));
  EXPECT_NEAR(dec.kmax_g, pga / kG, 1e-3 * pga / kG);
  EXPECT_DOUBLE_EQ(dec.beam.vs_mps, 2000.0);
  EXPECT_DOUBLE_EQ(dec.beam.damping, 0.2);
}

TEST(FlexibleBlock, DecoupledSlidingOnAPulseMatchesTheClosedForm) {
  // An equivalent acceleration that is a rectangular pulse: the rigid-block closed form.
  // decoupled_sliding takes HEA linear between samples, so the pulse's last step is a ramp
  // and the impulse is short by dt/2: D is low by about dt/t0; at dt = 1 ms that is 0.2 %.
  const double A = 0.5, N = 0.1, t0 = 0.5, dt = 0.001;
  std::vector<double> hea(5000, 0.0);
  for (std::size_t k = 0; k < 500; ++k) hea[k] = A * kG;
  const double v = A * kG * t0, expected = v * v / (2.0 * kG * N) * (1.0 - N / A);
  EXPECT_NEAR(decoupled_sliding(hea, dt, YieldAcceleration(N), kG), expected, 0.005 * expected);
}

TEST(FlexibleBlock, FlexibilityAmplifiesNearResonance) {
  // Slope period 4H/Vs = 0.667 s near the 1.5 Hz content: kmax exceeds the PGA and the
  // sliding exceeds the rigid block's for this motion.
  const auto a = test_motion(0.3);
  const YieldAcceleration ky(0.1);
  RigidBlockOptions ro;
  ro.gravity_mps2 = kG;
  const auto rigid = rigid_block(a, kDt, ky, ro);
  const auto dec = decoupled_block(a, kDt, ky, slope(50.0, 300.0, 900.0, 0.05), opts());
  double pga = 0.0;
  for (double x : a) pga = std::max(pga, std::abs(x));
  EXPECT_GT(dec.kmax_g, pga / kG);
  EXPECT_GT(dec.displacement.normal_m + dec.displacement.inverse_m,
            rigid.normal_m + rigid.inverse_m);
}

TEST(FlexibleBlock, UserDampingIsAddedToRadiationDamping) {
  const auto a = test_motion(0.4);
  const YieldAcceleration ky(0.1);
  const auto lo = decoupled_block(a, kDt, ky, slope(30.0, 400.0, 1200.0, -0.05), opts());
  const auto hi = decoupled_block(a, kDt, ky, slope(30.0, 400.0, 1200.0, 0.10), opts());
  const double rad = radiation_damping(1200.0, 400.0);
  EXPECT_DOUBLE_EQ(lo.beam.radiation_damping, rad);
  EXPECT_NEAR(lo.beam.damping, rad - 0.05, 1e-15);
  EXPECT_NEAR(hi.beam.damping, rad + 0.10, 1e-15);
  EXPECT_GT(lo.kmax_g, hi.kmax_g);  // less damping, more response
  EXPECT_EQ(lo.beam.iterations, 0);
}

TEST(FlexibleBlock, InversePolarityIsTheNegatedRecord) {
  const auto a = test_motion(0.4);
  std::vector<double> neg(a.size());
  std::transform(a.begin(), a.end(), neg.begin(), [](double x) { return -x; });
  const YieldAcceleration ky(0.12);
  const FlexibleSlope s = slope(40.0, 350.0, 700.0, 0.0);
  const auto dec = decoupled_block(a, kDt, ky, s, opts());
  const auto dec_neg = decoupled_block(neg, kDt, ky, s, opts());
  EXPECT_DOUBLE_EQ(dec.displacement.inverse_m, dec_neg.displacement.normal_m);
  const auto cpl = coupled_block(a, kDt, ky, s, opts());
  const auto cpl_neg = coupled_block(a, kDt, ky, s, opts(-1.0));
  EXPECT_DOUBLE_EQ(cpl.displacement.inverse_m, cpl_neg.displacement.normal_m);
  EXPECT_DOUBLE_EQ(cpl.displacement.normal_m, cpl_neg.displacement.inverse_m);
  EXPECT_NE(dec.displacement.normal_m, dec.displacement.inverse_m);
}

TEST(FlexibleBlock, EquivalentLinearConvergesToItsFixedPoint) {
  const auto a = test_motion(0.5);
  FlexibleSlope s = slope(40.0, 300.0, 900.0, 0.05);
  s.model = SoilModel::kEquivalentLinear;
  s.ref_strain = 5e-4;
  const FlexibleOptions o = opts();
  const ShearBeamState st = shear_beam_state(a, kDt, s, o);
  EXPECT_GE(st.iterations, 2);  // the first iteration never stops (no previous damping)
  EXPECT_LT(st.vs_mps, s.vs_slope_mps);
  // Responding with the converged properties reproduces them within the 5 % tolerance.
  double umax = 0.0;
  equivalent_acceleration(a, kDt, s.height_m, st.vs_mps, st.damping, 1.0, &umax);
  const double strain = 0.65 * 1.57 * umax / s.height_m;
  const double vs_next = s.vs_slope_mps * std::sqrt(hyperbolic_modulus_ratio(strain, s.ref_strain));
  EXPECT_LE(std::abs(vs_next * vs_next - st.vs_mps * st.vs_mps) / (st.vs_mps * st.vs_mps), 0.05);
  EXPECT_NEAR(st.radiation_damping, radiation_damping(s.vs_base_mps, st.vs_mps), 1e-15);
  EXPECT_NEAR(st.damping,
              st.radiation_damping + hyperbolic_soil_damping(st.effective_strain, s.ref_strain),
              1e-15);
  EXPECT_NEAR(
      st.vs_mps,
      s.vs_slope_mps * std::sqrt(hyperbolic_modulus_ratio(st.effective_strain, s.ref_strain)),
      1e-9);
  // The flexible results report the same state.
  const auto dec = decoupled_block(a, kDt, YieldAcceleration(0.1), s, o);
  EXPECT_DOUBLE_EQ(dec.beam.vs_mps, st.vs_mps);
  EXPECT_DOUBLE_EQ(dec.beam.damping, st.damping);
}

TEST(FlexibleBlock, EquivalentLinearWithALargeReferenceStrainIsLinear) {
  // gamma_r >> gamma: G/Gmax -> 1, the soil damping -> its 1 % minimum, which replaces the
  // user's damping after the first iteration.
  const auto a = test_motion(0.3);
  FlexibleSlope s = slope(40.0, 300.0, 900.0, 0.07);
  s.model = SoilModel::kEquivalentLinear;
  s.ref_strain = 100.0;
  const ShearBeamState st = shear_beam_state(a, kDt, s, opts());
  EXPECT_NEAR(st.vs_mps, 300.0, 0.01);
  EXPECT_NEAR(st.damping, radiation_damping(900.0, 300.0) + 0.01, 1e-4);
}

TEST(FlexibleBlock, EquivalentLinearThatCannotConvergeIsARunError) {
  const auto a = test_motion(0.5);
  FlexibleSlope s = slope(40.0, 300.0, 900.0, 0.05);
  s.model = SoilModel::kEquivalentLinear;
  s.ref_strain = 5e-4;
  FlexibleOptions o = opts();
  o.max_iterations = 1;
  EXPECT_THROW(shear_beam_state(a, kDt, s, o), RunError);
}

TEST(FlexibleBlock, YieldTableLowersTheDisplacementThreshold) {
  const auto a = test_motion(0.4);
  const FlexibleSlope s = slope(30.0, 400.0, 1200.0, 0.0);
  const auto high = decoupled_block(a, kDt, YieldAcceleration(0.15), s, opts());
  const auto low = decoupled_block(a, kDt, YieldAcceleration(0.10), s, opts());
  const auto step = decoupled_block(
      a, kDt, YieldAcceleration({{0.0, 0.15}, {0.001, 0.15}, {0.001, 0.10}}), s, opts());
  ASSERT_GT(high.displacement.normal_m, 0.001);
  EXPECT_GT(step.displacement.normal_m, high.displacement.normal_m);
  EXPECT_LT(step.displacement.normal_m, low.displacement.normal_m);
  const auto cstep = coupled_block(
      a, kDt, YieldAcceleration({{0.0, 0.15}, {0.001, 0.15}, {0.001, 0.10}}), s, opts());
  EXPECT_GT(cstep.displacement.normal_m,
            coupled_block(a, kDt, YieldAcceleration(0.15), s, opts()).displacement.normal_m);
}

TEST(FlexibleBlock, RejectsBadInput) {
  const auto a = test_motion(0.3, 2.0);
  const YieldAcceleration ky(0.1);
  EXPECT_THROW(decoupled_block(a, kDt, ky, slope(0.0, 300, 600, 0.0), opts()), InputError);
  EXPECT_THROW(decoupled_block(a, kDt, ky, slope(30, -1, 600, 0.0), opts()), InputError);
  EXPECT_THROW(coupled_block(a, kDt, ky, slope(30, 300, 0, 0.0), opts()), InputError);
  // Total damping below zero: radiation 0.2 (capped) - 0.3.
  try {
    decoupled_block(a, kDt, ky, slope(30, 300, 300, -0.3), opts());
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "damping");
  }
  FlexibleSlope eql = slope(30, 300, 600, 0.0);
  eql.model = SoilModel::kEquivalentLinear;
  EXPECT_THROW(decoupled_block(a, kDt, ky, eql, opts()), InputError);  // no reference strain
}

}  // namespace
}  // namespace embank::seismic
