// Rigid sliding block (newmark.h) against the closed forms of ../shared/docs/validation.md
// item 11 (g = 9.81 there), polarity, yield acceleration that steps with displacement.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/newmark.h"

namespace embank::seismic {
namespace {

constexpr double kG = 9.81;          // the closed forms of validation.md use 9.81
constexpr double kDt = 1.0 / 200.0;  // 200 samples per second
constexpr double kTol = 0.005;       // 0.5 %

RigidBlockOptions with_g(double g, double scale = 1.0) {
  RigidBlockOptions o;
  o.gravity_mps2 = g;
  o.scale = scale;
  return o;
}

/// a = `level` g for 0 <= t < t0, then rest until `total` s.
std::vector<double> pulse(double level, double t0, double total) {
  const auto n = static_cast<std::size_t>(std::lround(total / kDt));
  const auto n0 = static_cast<std::size_t>(std::lround(t0 / kDt));
  std::vector<double> a(n, 0.0);
  for (std::size_t k = 0; k < n0; ++k) a[k] = level * kG;
  return a;
}

/// One full cycle A g sin(2 pi f t), sampled at k dt for t in [0, 1/f], then rest.
std::vector<double> sine_cycle(double amplitude, double f, double rest_s) {
  const auto n = static_cast<std::size_t>(std::lround(1.0 / (f * kDt)));
  std::vector<double> a;
  for (std::size_t k = 0; k <= n; ++k) {
    a.push_back(amplitude * kG *
                std::sin(2.0 * std::numbers::pi * f * static_cast<double>(k) * kDt));
  }
  a.resize(a.size() + static_cast<std::size_t>(std::lround(rest_s / kDt)), 0.0);
  return a;
}

double pulse_closed_form(double a, double n, double t0) {
  const double v = a * kG * t0;
  return v * v / (2.0 * kG * n) * (1.0 - n / a);
}

TEST(RigidBlock, RectangularPulseMatchesClosedForm) {
  // A = 0.5, N = 0.1, t0 = 0.5 s: D = V^2 / (2 g N) (1 - N/A), V = A g t0 = 2.4525 m.
  const double d =
      rigid_block_displacement(pulse(0.5, 0.5, 5.0), kDt, YieldAcceleration(0.1), with_g(kG));
  EXPECT_NEAR(pulse_closed_form(0.5, 0.1, 0.5), 2.4525, 1e-12);
  EXPECT_NEAR(d, 2.4525, kTol * 2.4525);
}

struct SineCase {
  double f_hz, ky_g, d_m;
};

class RigidBlockSine : public ::testing::TestWithParam<SineCase> {};

TEST_P(RigidBlockSine, MatchesClosedForm) {
  const SineCase c = GetParam();
  const double d = rigid_block_displacement(sine_cycle(1.0, c.f_hz, 3.0), kDt,
                                            YieldAcceleration(c.ky_g), with_g(kG));
  EXPECT_NEAR(d, c.d_m, kTol * c.d_m) << "f = " << c.f_hz << " Hz, ky = " << c.ky_g;
}

// validation.md item 11: one full sine cycle, A = 1.
INSTANTIATE_TEST_SUITE_P(ValidationItem11, RigidBlockSine,
                         ::testing::Values(SineCase{1, 0.1, 1.182179}, SineCase{1, 0.2, 0.891448},
                                           SineCase{1, 0.4, 0.466652}, SineCase{1, 0.6, 0.195903},
                                           SineCase{1, 0.8, 0.046665}, SineCase{2, 0.2, 0.222862},
                                           SineCase{5, 0.4, 0.018666}));

TEST(RigidBlock, InverseOfAntisymmetricDoublePulse) {
  // +A g for t0, then -A g for t0, then rest. Normal: slides during the first pulse with
  // (A - N) g and stops under (A + N) g within the second; inverse: at rest during the
  // first (upslope) pulse, then the single-pulse closed form.
  const double A = 0.5, N = 0.1, t0 = 0.5;
  std::vector<double> a = pulse(A, t0, 5.0);
  const auto n0 = static_cast<std::size_t>(std::lround(t0 / kDt));
  for (std::size_t k = n0; k < 2 * n0; ++k) a[k] = -A * kG;
  const double v1 = (A - N) * kG * t0;
  const double normal = 0.5 * (A - N) * kG * t0 * t0 + v1 * v1 / (2.0 * (A + N) * kG);
  const double inverse = pulse_closed_form(A, N, t0);

  const auto both = rigid_block(a, kDt, YieldAcceleration(N), with_g(kG));
  EXPECT_NEAR(both.normal_m, normal, kTol * normal);
  EXPECT_NEAR(both.inverse_m, inverse, kTol * inverse);
  // Inverse polarity is the record times -1.
  std::vector<double> neg(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) neg[k] = -a[k];
  EXPECT_DOUBLE_EQ(both.inverse_m,
                   rigid_block_displacement(neg, kDt, YieldAcceleration(N), with_g(kG)));
  EXPECT_DOUBLE_EQ(both.inverse_m,
                   rigid_block_displacement(a, kDt, YieldAcceleration(N), with_g(kG, -1.0)));
}

TEST(RigidBlock, YieldAccelerationStepMatchesClosedForm) {
  // Pulse A g for t0 with ky = N1 until the block has slid d1, then N2 (a step).
  const double A = 0.5, t0 = 0.5, N1 = 0.2, N2 = 0.1, d1 = 0.1;
  const YieldAcceleration ky({{0.0, N1}, {d1, N1}, {d1, N2}});
  const double a1 = (A - N1) * kG, a2 = (A - N2) * kG;
  const double t1 = std::sqrt(2.0 * d1 / a1);  // reaches d1 before the pulse ends
  ASSERT_LT(t1, t0);
  const double v1 = a1 * t1, tau = t0 - t1;
  const double v2 = v1 + a2 * tau;
  const double d2 = d1 + v1 * tau + 0.5 * a2 * tau * tau;
  const double expected = d2 + v2 * v2 / (2.0 * N2 * kG);

  const double d = rigid_block_displacement(pulse(A, t0, 5.0), kDt, ky, with_g(kG));
  EXPECT_NEAR(d, expected, kTol * expected);
  // Between the two constant-ky answers.
  EXPECT_GT(d, pulse_closed_form(A, N1, t0));
  EXPECT_LT(d, pulse_closed_form(A, N2, t0));
}

TEST(RigidBlock, TableWithOneValueEqualsConstant) {
  const auto a = sine_cycle(1.0, 1.0, 2.0);
  const double constant = rigid_block_displacement(a, kDt, YieldAcceleration(0.3), with_g(kG));
  const double table = rigid_block_displacement(
      a, kDt, YieldAcceleration({{0.0, 0.3}, {0.05, 0.3}, {1.0, 0.3}}), with_g(kG));
  EXPECT_DOUBLE_EQ(constant, table);
}

TEST(RigidBlock, YieldAccelerationInterpolatesLinearly) {
  const YieldAcceleration ky({{0.0, 0.3}, {0.1, 0.1}, {0.1, 0.05}, {0.5, 0.05}});
  EXPECT_DOUBLE_EQ(ky.at(0.0), 0.3);
  EXPECT_NEAR(ky.at(0.05), 0.2, 1e-15);
  EXPECT_NEAR(ky.at(0.1), 0.1, 1e-15);  // the step takes effect beyond 0.1 m
  EXPECT_DOUBLE_EQ(ky.at(0.1000001), 0.05);
  EXPECT_DOUBLE_EQ(ky.at(7.0), 0.05);
  EXPECT_DOUBLE_EQ(ky.initial(), 0.3);
  EXPECT_FALSE(ky.is_constant());
}

TEST(RigidBlock, DisplacementScalesWithAccelerationAndYield) {
  // Doubling the record and ky doubles every acceleration in the recurrence: D doubles.
  const auto a = sine_cycle(0.7, 1.5, 2.0);
  const double d1 = rigid_block_displacement(a, kDt, YieldAcceleration(0.2), with_g(kG));
  const double d2 = rigid_block_displacement(a, kDt, YieldAcceleration(0.4), with_g(kG, 2.0));
  EXPECT_GT(d1, 0.0);
  EXPECT_NEAR(d2, 2.0 * d1, 1e-12 * d1);
}

TEST(RigidBlock, HistoryIsMonotoneAndEndsAtTheDisplacement) {
  const auto a = sine_cycle(1.0, 1.0, 1.0);
  const YieldAcceleration ky(0.2);
  const auto h = rigid_block_history(a, kDt, ky, with_g(kG));
  ASSERT_EQ(h.size(), a.size());
  for (std::size_t k = 1; k < h.size(); ++k) ASSERT_GE(h[k], h[k - 1]) << "sample " << k;
  EXPECT_DOUBLE_EQ(h.back(), rigid_block_displacement(a, kDt, ky, with_g(kG)));
}

TEST(RigidBlock, NoSlidingBelowYield) {
  const auto a = sine_cycle(0.3, 1.0, 1.0);
  EXPECT_EQ(rigid_block_displacement(a, kDt, YieldAcceleration(0.3), with_g(kG)), 0.0);
  EXPECT_GT(rigid_block_displacement(a, kDt, YieldAcceleration(0.29), with_g(kG)), 0.0);
}

TEST(RigidBlock, DefaultGravityIsSlammers) {
  // By default ky [g] is converted with SLAMMER's 9.80665 m/s2. With the pulse fixed in
  // m/s2 (a = 0.5 x 9.81), the closed form D = V^2 / (2 y) (1 - y / a), V = a t0, holds with
  // the yield acceleration y = 0.1 x 9.80665, and the smaller y slides further than
  // y = 0.1 x 9.81.
  const auto a = pulse(0.5, 0.5, 5.0);
  const double d_default = rigid_block_displacement(a, kDt, YieldAcceleration(0.1));
  const double d_981 = rigid_block_displacement(a, kDt, YieldAcceleration(0.1), with_g(kG));
  EXPECT_GT(d_default, d_981);
  const double acc = 0.5 * kG, y = 0.1 * kStandardGravity, v = acc * 0.5;
  EXPECT_NEAR(d_default, v * v / (2.0 * y) * (1.0 - y / acc), kTol * d_default);
}

TEST(RigidBlock, RejectsBadInput) {
  EXPECT_THROW(YieldAcceleration(0.0), InputError);
  EXPECT_THROW(YieldAcceleration(-0.1), InputError);
  EXPECT_THROW(YieldAcceleration(std::vector<YieldAcceleration::Point>{}), InputError);
  EXPECT_THROW(YieldAcceleration({{0.01, 0.1}}), InputError);  // must start at 0
  EXPECT_THROW(YieldAcceleration({{0.0, 0.1}, {0.2, 0.1}, {0.1, 0.1}}), InputError);  // decreasing
  EXPECT_THROW(YieldAcceleration({{0.0, 0.1}, {0.2, 0.0}}), InputError);              // ky > 0
  const std::vector<double> a = {0.0, 1.0, 0.0};
  EXPECT_THROW(rigid_block_displacement(a, 0.0, YieldAcceleration(0.1)), InputError);
  EXPECT_THROW(rigid_block_displacement(std::vector<double>{}, 0.01, YieldAcceleration(0.1)),
               InputError);
  try {
    YieldAcceleration bad(-1.0);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "ky");
  }
}

TEST(RigidBlock, ScaleToPga) {
  const std::vector<double> a = {0.0, 2.0, -4.0, 1.0};
  EXPECT_DOUBLE_EQ(scale_to_pga(a, 0.5, 9.81), 0.5 * 9.81 / 4.0);
  EXPECT_THROW(scale_to_pga(std::vector<double>{0.0, 0.0}, 0.5), InputError);
  EXPECT_THROW(scale_to_pga(a, 0.0), InputError);
}

}  // namespace
}  // namespace embank::seismic
