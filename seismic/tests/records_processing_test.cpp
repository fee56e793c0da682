// Processing steps (processing.h): each does what it claims on signals with known answers
// and logs one line.

#include "embank/seismic/processing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/synth.h"

namespace embank::seismic {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kG = 9.80665;

Record make(double duration, double dt, const std::function<double(double)>& a) {
  Record r;
  r.dt = dt;
  const auto n = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  for (std::size_t k = 0; k < n; ++k) r.accel.push_back(a(dt * static_cast<double>(k)));
  return r;
}

// Peak |a| over the samples with t in [t0, t1].
double peak_between(const Record& r, double t0, double t1) {
  double p = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double t = r.dt * static_cast<double>(k);
    if (t >= t0 && t <= t1) p = std::max(p, std::abs(r.accel[k]));
  }
  return p;
}

TEST(Processing, BaselineRemovesAPolynomialDrift) {
  auto drift = [](double t) { return 0.3 + 0.2 * t - 0.05 * t * t; };
  const Record pure = make(10.0, 0.01, drift);
  const Record fixed = baseline_correct(pure, 2);
  EXPECT_LT(peak_between(fixed, 0.0, 10.0), 1e-10);
  ASSERT_EQ(fixed.meta.processing.size(), 1u);
  EXPECT_NE(fixed.meta.processing[0].find("order-2"), std::string::npos);
  // A signal on top of the drift survives the correction.
  // (A cosine of whole periods projects onto the quadratic only by about 0.006 here.)
  const Record mixed =
      make(10.0, 0.01, [&](double t) { return std::cos(2 * kPi * 2.0 * t) + drift(t); });
  const Record out = baseline_correct(mixed, 2);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_NEAR(out.accel[k], std::cos(2 * kPi * 2.0 * mixed.dt * static_cast<double>(k)), 0.01);
  }
  // Order 1 cannot remove a quadratic.
  EXPECT_GT(peak_between(baseline_correct(pure, 1), 0.0, 10.0), 0.05);
}

TEST(Processing, BaselineFittedToDisplacementRemovesTheDrift) {
  // A constant offset in acceleration makes the displacement grow as t^2: the displacement
  // fit of order 2 removes it.
  const Record r = make(20.0, 0.01, [](double t) { return std::cos(2 * kPi * 1.5 * t) + 0.02; });
  const double before = integrate(r).final_displacement();
  const Record out = baseline_correct(r, 2, BaselineFit::kDisplacement);
  const double after = integrate(out).final_displacement();
  EXPECT_GT(std::abs(before), 3.0);
  EXPECT_LT(std::abs(after), 0.01 * std::abs(before));
  EXPECT_NE(out.meta.processing[0].find("displacement"), std::string::npos);
  EXPECT_THROW(baseline_correct(r, 1, BaselineFit::kDisplacement), InputError);
  EXPECT_THROW(baseline_correct(r, 11), InputError);
}

TEST(Processing, BandpassKeepsInBandAndRemovesOutOfBand) {
  const double dt = 0.005;
  auto amp_after = [&](double f, double lo, double hi, int order) {
    const Record r = make(20.0, dt, [&](double t) { return std::sin(2 * kPi * f * t); });
    const Record out = bandpass(r, lo, hi, order);
    EXPECT_EQ(out.size(), r.size());
    return peak_between(out, 5.0, 15.0);  // away from the ends
  };
  EXPECT_NEAR(amp_after(2.0, 0.1, 25.0, 4), 1.0, 0.01);
  EXPECT_NEAR(amp_after(10.0, 0.1, 25.0, 4), 1.0, 0.01);
  EXPECT_LT(amp_after(50.0, 0.1, 25.0, 4), 0.01);
  // Zero phase: the gain at a corner is |H|^2 = 1/2.
  EXPECT_NEAR(amp_after(25.0, 0.1, 25.0, 4), 0.5, 0.01);
  EXPECT_NEAR(amp_after(1.0, 1.0, 0.0, 3), 0.5, 0.01);
  // Below the band: two cycles of 0.02 Hz on a 100 s record, under a Hann window so that the
  // ends are smooth, are removed by a 0.5 Hz high-pass.
  const Record slow = make(100.0, 0.01, [](double t) {
    return std::sin(2 * kPi * 0.02 * t) * std::pow(std::sin(kPi * t / 100.0), 2);
  });
  EXPECT_LT(peak_between(highpass(slow, 0.5), 0.0, 100.0), 0.01);
  // The log says what and how.
  const Record r = bandpass(slow, 0.1, 20.0, 4);
  ASSERT_EQ(r.meta.processing.size(), 1u);
  EXPECT_NE(r.meta.processing[0].find("zero pads of 60 s"), std::string::npos)
      << r.meta.processing[0];
  EXPECT_THROW(bandpass(slow, 0.1, 50.0, 4), InputError);  // at Nyquist
  EXPECT_THROW(bandpass(slow, 5.0, 1.0, 4), InputError);
  EXPECT_THROW(bandpass(slow, 0.1, 20.0, 0), InputError);
}

TEST(Processing, BandpassWithKeptPadsEndsAtRest) {
  // Boore (2005): with the pads kept, the integrals of an acausally filtered record are
  // consistent with the filter, so velocity and displacement end at (nearly) zero.
  SynthOptions so;
  so.dt_s = 0.005;
  const Record r = synthesize(so);
  const Record k = bandpass(r, 0.1, 25.0, 4, Pads::kKeep);
  const std::size_t pad = butterworth_pad(r.dt, 0.1, 25.0, 4);
  EXPECT_EQ(pad, 12000u);  // 1.5 x 4 / 0.1 Hz = 60 s at 0.005 s
  ASSERT_EQ(k.size(), r.size() + 2 * pad);
  const auto in = integrate(k);
  EXPECT_LT(std::abs(in.final_velocity()), 1e-5 * pgv(k));
  EXPECT_LT(std::abs(in.final_displacement()), 1e-4 * pgd(k));
  EXPECT_NE(k.meta.processing.back().find("kept"), std::string::npos);
  // The same filter with the pads removed returns the record's own length.
  EXPECT_EQ(apply_step(r, parse_step("bandpass:0.1:25:4")).size(), r.size());
  EXPECT_EQ(apply_step(r, parse_step("highpass:0.1:4:keep")).size(), r.size() + 2 * pad);
}

TEST(Processing, ScaleToPgaIsExact) {
  const Record r =
      make(5.0, 0.01, [](double t) { return 1.7 * std::sin(3.1 * t) * std::exp(-0.3 * t); });
  const Record s = scale_to_pga(r, 0.3);
  EXPECT_DOUBLE_EQ(pga(s), 0.3 * kG);
  const Record f = scale(r, -2.0);
  EXPECT_DOUBLE_EQ(f.accel[37], -2.0 * r.accel[37]);
  EXPECT_THROW(scale_to_pga(r, 0.0), InputError);
  Record zero = r;
  std::fill(zero.accel.begin(), zero.accel.end(), 0.0);
  EXPECT_THROW(scale_to_pga(zero, 0.3), InputError);
}

TEST(Processing, ResamplingPreservesALowFrequencySine) {
  auto s = [](double t) { return std::sin(2 * kPi * 1.0 * t); };
  const Record r = make(10.0, 0.01, s);
  const Record up = resample(r, 0.005);
  EXPECT_DOUBLE_EQ(up.dt, 0.005);
  EXPECT_EQ(up.size(), 2001u);
  for (std::size_t k = 0; k < up.size(); ++k)
    EXPECT_NEAR(up.accel[k], s(0.005 * static_cast<double>(k)), 1e-4);
  const Record down = resample(r, 0.02);
  EXPECT_EQ(down.size(), 501u);
  for (std::size_t k = 0; k < down.size(); ++k) {
    const double t = 0.02 * static_cast<double>(k);
    if (t > 1.0 && t < 9.0) {
      EXPECT_NEAR(down.accel[k], s(t), 1e-3);
    }
  }
  EXPECT_NE(down.meta.processing.back().find("low-pass"), std::string::npos);
  // Downsampling removes what the new interval cannot carry.
  const Record fast = make(10.0, 0.002, [](double t) { return std::sin(2 * kPi * 40.0 * t); });
  EXPECT_LT(peak_between(resample(fast, 0.02), 1.0, 9.0), 0.01);
}

TEST(Processing, TaperAndTrimArias) {
  const Record r = make(10.0, 0.01, [](double) { return 1.0; });
  const Record t = taper(r, 0.1);
  EXPECT_DOUBLE_EQ(t.accel.front(), 0.0);
  EXPECT_DOUBLE_EQ(t.accel.back(), 0.0);
  EXPECT_NEAR(t.accel[50], 0.5, 1e-12);  // halfway through the 1 s taper
  EXPECT_DOUBLE_EQ(t.accel[500], 1.0);
  EXPECT_THROW(taper(r, 0.6), InputError);
  // A 4 s sine between zeros: trimming 0.1 % to 99.9 % keeps about the sine.
  Record z = make(20.0, 0.01, [](double x) {
    return x >= 8.0 && x <= 12.0 ? std::sin(2 * kPi * 2.0 * (x - 8.0)) : 0.0;
  });
  const Record c = trim_arias(z, 0.001, 0.999);
  // The build-up of sin^2 starts as t^3: 0.1 % is reached about 0.035 s into the sine.
  EXPECT_NEAR(c.duration(), 4.0 - 2 * 0.035, 0.02);
  EXPECT_NEAR(arias_intensity(c), arias_intensity(z), 0.0025 * arias_intensity(z));
  EXPECT_NE(c.meta.processing.back().find("trim-arias"), std::string::npos);
}

TEST(Processing, IntegrationReportsTheDrift) {
  const Record r = make(2.0, 0.01, [](double) { return 1.5; });
  const Record v = to_velocity(r);
  EXPECT_EQ(v.meta.quantity, Quantity::kVelocity);
  EXPECT_NEAR(v.accel.back(), 3.0, 1e-12);
  const Record d = to_displacement(r);
  EXPECT_NEAR(d.accel.back(), 3.0, 1e-12);
  EXPECT_NE(d.meta.processing.back().find("final displacement 3 m"), std::string::npos)
      << d.meta.processing.back();
  EXPECT_THROW(bandpass(v, 0.1, 10.0, 4), InputError);  // not an acceleration any more
}

TEST(Processing, PipelineSpecs) {
  const auto steps =
      parse_pipeline({"baseline:2", "baseline:4:disp", "bandpass:0.1:25:4", "bandpass:0.2:20",
                      "lowpass:30", "highpass:0.05:2", "taper:0.05", "resample:0.005", "scale:1.5",
                      "scale-pga:0.3", "trim-arias:0.001:0.999", "bandpass:0.1:25:4:keep"});
  ASSERT_EQ(steps.size(), 12u);
  EXPECT_EQ(steps[11].pads, Pads::kKeep);
  EXPECT_EQ(steps[2].pads, Pads::kRemove);
  EXPECT_EQ(steps[1].fit, BaselineFit::kDisplacement);
  EXPECT_EQ(steps[3].values, (std::vector<double>{0.2, 20.0, 4.0}));
  EXPECT_EQ(steps[9].kind, ProcessingStep::Kind::kScalePga);
  struct Bad {
    const char* spec;
    const char* says;
  };
  for (const Bad& b :
       {Bad{"bandpass:0.1", "bandpass:F_LOW:F_HIGH"}, Bad{"bandpass:x:25", "'x' is not a number"},
        Bad{"bandpass:10:1", "0 < F_LOW < F_HIGH"}, Bad{"bandpass:0.1:25:2.5", "order"},
        Bad{"scale-pga:-1", "PGA > 0"}, Bad{"trim-arias:0.9:0.1", "FROM < TO"},
        Bad{"frobnicate:1", "unknown step 'frobnicate'"}, Bad{"baseline:2:xyz", "acc or disp"},
        Bad{"taper:0.7", "FRACTION <= 0.5"}, Bad{"resample", "resample:DT"},
        Bad{"", "unknown step"}}) {
    try {
      parse_step(b.spec);
      ADD_FAILURE() << "no error for '" << b.spec << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
      EXPECT_NE(e.key().find(b.spec), std::string::npos) << e.key();
    }
  }
  // Applied in order, one log line each.
  const Record r = make(10.0, 0.01, [](double t) { return 0.1 + std::sin(2 * kPi * 1.0 * t); });
  const Record out = apply_pipeline(
      r, parse_pipeline({"baseline:1", "taper:0.05", "bandpass:0.2:20", "scale-pga:0.25"}));
  ASSERT_EQ(out.meta.processing.size(), 4u);
  EXPECT_EQ(out.meta.processing[0].rfind("baseline", 0), 0u);
  EXPECT_EQ(out.meta.processing[3].rfind("scale-pga", 0), 0u);
  EXPECT_DOUBLE_EQ(pga(out), 0.25 * kG);
}

}  // namespace
}  // namespace embank::seismic
