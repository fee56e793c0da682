// Intensity measures (intensity.h) of signals with known answers.

#include "embank/seismic/intensity.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "embank/core/error.h"

namespace embank::seismic {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;

Record sine(double amp, double f, double duration, double dt, double phase = 0.0) {
  Record r;
  r.dt = dt;
  const auto n = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  for (std::size_t k = 0; k < n; ++k)
    r.accel.push_back(amp * std::sin(2.0 * kPi * f * dt * static_cast<double>(k) + phase));
  return r;
}

// Time at which int_0^t sin^2(w s) ds = x T / 2 for T = whole periods: t/2 - sin(2wt)/(4w).
double sine_arias_time(double x, double w, double duration) {
  double lo = 0.0, hi = duration;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double f = mid / 2.0 - std::sin(2.0 * w * mid) / (4.0 * w) - x * duration / 2.0;
    (f < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Intensity, AriasOfASineIsExact) {
  // Trapezoidal sums of sin^2 over whole periods are exact: I = pi/(2g) A^2 T / 2.
  const double a = 2.5, f = 2.0, t = 10.0;
  const Record r = sine(a, f, t, 0.01);
  EXPECT_NEAR(arias_intensity(r), kPi / (2.0 * kG) * a * a * t / 2.0, 1e-10);
  const auto b = arias_buildup(r);
  EXPECT_EQ(b.size(), r.size());
  EXPECT_DOUBLE_EQ(b.front(), 0.0);
  for (std::size_t k = 1; k < b.size(); ++k) EXPECT_GE(b[k], b[k - 1]);
}

TEST(Intensity, SignificantDurationOfAConstantSine) {
  // The build-up of a constant-amplitude sine grows linearly (with a small ripple at 2f), so
  // D5-95 = 0.9 T up to that ripple; against the exact crossing times it is much closer.
  const double f = 5.0, t = 10.0, w = 2.0 * kPi * f;
  const Record r = sine(1.0, f, t, 0.001);
  const auto iv = arias_interval(r);
  EXPECT_NEAR(iv.start, sine_arias_time(0.05, w, t), 1e-4);
  EXPECT_NEAR(iv.end, sine_arias_time(0.95, w, t), 1e-4);
  EXPECT_NEAR(significant_duration(r), 0.9 * t, 0.02);
  EXPECT_NEAR(significant_duration(r, 0.25, 0.75), 0.5 * t, 0.02);
  // A sine in the middle of zeros: the interval moves with it.
  Record padded = r;
  padded.accel.insert(padded.accel.begin(), 5000, 0.0);
  padded.accel.insert(padded.accel.end(), 3000, 0.0);
  const auto ip = arias_interval(padded);
  EXPECT_NEAR(ip.start, 5.0 + iv.start, 1e-9);
  EXPECT_NEAR(ip.duration(), iv.duration(), 1e-9);
  // Zeros: no duration.
  Record zero = r;
  std::fill(zero.accel.begin(), zero.accel.end(), 0.0);
  EXPECT_DOUBLE_EQ(significant_duration(zero), 0.0);
}

TEST(Intensity, CavPeaksAndIntegration) {
  const double a = 3.0, f = 1.0, t = 4.0, w = 2.0 * kPi * f;
  const Record r = sine(a, f, t, 0.0005);
  // int |A sin| over whole periods = 2 A T / pi.
  EXPECT_NEAR(cav(r), 2.0 * a * t / kPi, 2e-5);
  EXPECT_DOUBLE_EQ(
      pga(r), std::abs(*std::max_element(r.accel.begin(), r.accel.end(), [](double x, double y) {
        return std::abs(x) < std::abs(y);
      })));
  // v = A/w (1 - cos wt): PGV = 2A/w; d = A/w (t - sin(wt)/w): PGD = A T / w at the end.
  EXPECT_NEAR(pgv(r), 2.0 * a / w, 1e-5);
  EXPECT_NEAR(pgd(r), a * t / w, 1e-5);
  const auto in = integrate(r);
  EXPECT_NEAR(in.final_velocity(), 0.0, 1e-6);
  EXPECT_NEAR(in.final_displacement(), a * t / w, 1e-5);
  // Constant acceleration: the trapezoidal rule is exact.
  Record c;
  c.dt = 0.1;
  c.accel.assign(11, 2.0);
  EXPECT_NEAR(integrate(c).final_velocity(), 2.0, 1e-12);
  EXPECT_NEAR(integrate(c).final_displacement(), 1.0, 1e-12);
}

TEST(Intensity, MeanPeriodOfOnBinSines) {
  // 4096 samples at 0.01 s: frequencies k / 40.96 Hz fall on DFT bins, so the Fourier
  // amplitude is one line per sine and Tm follows from Rathje's definition exactly.
  const double dt = 0.01;
  const std::size_t n = 4096;
  const double df = 1.0 / (n * dt);
  const double f1 = 82 * df, f2 = 300 * df, f_out = 5 * df;  // f_out = 0.12 Hz: below 0.25 Hz
  Record r;
  r.dt = dt;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    r.accel.push_back(1.0 * std::sin(2 * kPi * f1 * t) + 0.5 * std::cos(2 * kPi * f2 * t) +
                      3.0 * std::sin(2 * kPi * f_out * t));
  }
  const double c1 = 1.0, c2 = 0.25;  // squared amplitudes
  EXPECT_NEAR(mean_period(r), (c1 / f1 + c2 / f2) / (c1 + c2), 1e-9);
  const auto fs = fourier_amplitude(r);
  ASSERT_EQ(fs.freq_hz.size(), n / 2 + 1);
  EXPECT_NEAR(fs.freq_hz[82], f1, 1e-12);
  EXPECT_NEAR(fs.amplitude[82], 1.0 * n * dt / 2.0, 1e-9);
  EXPECT_NEAR(fs.amplitude[300], 0.5 * n * dt / 2.0, 1e-9);
  // One sine: Tm = 1/f.
  Record one = r;
  for (std::size_t k = 0; k < n; ++k)
    one.accel[k] = std::sin(2 * kPi * f1 * dt * static_cast<double>(k));
  EXPECT_NEAR(mean_period(one), 1.0 / f1, 1e-9);
  const auto m = intensity_measures(one);
  EXPECT_NEAR(m.tm_s, 1.0 / f1, 1e-9);
  EXPECT_DOUBLE_EQ(m.pga_mps2, pga(one));
}

TEST(Intensity, RejectsWhatItCannotMeasure) {
  Record v = sine(1.0, 1.0, 1.0, 0.01);
  v.meta.quantity = Quantity::kVelocity;
  EXPECT_THROW(pga(v), InputError);
  EXPECT_THROW(arias_intensity(v), InputError);
  Record empty;
  empty.dt = 0.01;
  EXPECT_THROW(cav(empty), InputError);
  EXPECT_THROW(arias_interval(sine(1.0, 1.0, 1.0, 0.01), 0.9, 0.1), InputError);
}

}  // namespace
}  // namespace embank::seismic
