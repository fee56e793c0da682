// Synthetic accelerograms (synth.h): deterministic for a seed, on target, drift-free, and
// shaped by their filter and envelope.

#include "embank/seismic/synth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"

namespace embank::seismic {
namespace {

constexpr double kG = 9.80665;

TEST(Synth, DeterministicForASeed) {
  SynthOptions o;
  o.duration_s = 10.0;
  const Record a = synthesize(o);
  const Record b = synthesize(o);
  EXPECT_EQ(a.accel, b.accel);
  o.seed = 2;
  const Record c = synthesize(o);
  ASSERT_EQ(c.size(), a.size());
  EXPECT_NE(c.accel, a.accel);
}

TEST(Synth, HitsTheTargetsAndEndsAtRest) {
  SynthOptions o;  // 20 s, 0.01 s, 0.4 g
  const Record r = synthesize(o);
  EXPECT_EQ(r.size(), 2001u);
  EXPECT_DOUBLE_EQ(r.dt, 0.01);
  EXPECT_DOUBLE_EQ(pga(r), 0.4 * kG);
  EXPECT_EQ(r.meta.format, "synthetic");
  EXPECT_EQ(r.meta.file_unit, AccelUnit::kG);
  ASSERT_EQ(r.meta.processing.size(), 3u);  // synth, baseline, scale-pga
  const auto in = integrate(r);
  double vmax = 0.0;
  for (double v : in.velocity) vmax = std::max(vmax, std::abs(v));
  EXPECT_LT(std::abs(in.final_velocity()), 1e-9 * vmax);
  EXPECT_LT(std::abs(in.final_displacement()), 1e-9 * vmax * r.duration());
  // The envelope: nothing at t = 0, the strong part near eps t_eta = 4 s.
  EXPECT_DOUBLE_EQ(r.accel.front(), 0.0);
  const auto iv = arias_interval(r);
  EXPECT_GT(iv.start, 0.5);
  EXPECT_LT(iv.start, 4.0);
  EXPECT_GT(iv.end, 4.0);
  EXPECT_LT(iv.end, 16.0);
  o.pga_g = 0.15;
  o.dt_s = 0.005;
  o.duration_s = 12.0;
  const Record s = synthesize(o);
  EXPECT_EQ(s.size(), 2401u);
  EXPECT_DOUBLE_EQ(pga(s), 0.15 * kG);
}

TEST(Synth, GroundFrequencySetsTheMeanPeriod) {
  // Kanai-Tajimi filtering moves the energy to around wg: a stiffer ground, a shorter Tm.
  SynthOptions soft, stiff;
  soft.wg = 2.0 * std::numbers::pi;   // 1 Hz
  stiff.wg = 8.0 * std::numbers::pi;  // 4 Hz
  double tm_soft = 0.0, tm_stiff = 0.0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    soft.seed = stiff.seed = seed;
    tm_soft += mean_period(synthesize(soft)) / 3.0;
    tm_stiff += mean_period(synthesize(stiff)) / 3.0;
  }
  EXPECT_GT(tm_soft, 1.5 * tm_stiff);
  EXPECT_GT(tm_stiff, 0.1);
  EXPECT_LT(tm_soft, 2.5);
  // The Clough-Penzien high-pass takes energy out below wf.
  SynthOptions cp;
  cp.wf = 0.5 * std::numbers::pi;
  SynthOptions kt;
  auto low_share = [](const Record& r) {
    const auto fs = fourier_amplitude(r);
    double low = 0.0, all = 0.0;
    for (std::size_t i = 1; i < fs.freq_hz.size(); ++i) {
      const double c2 = fs.amplitude[i] * fs.amplitude[i];
      all += c2;
      if (fs.freq_hz[i] < 0.25) low += c2;
    }
    return low / all;
  };
  EXPECT_LT(low_share(synthesize(cp)), 0.5 * low_share(synthesize(kt)));
}

TEST(Synth, SaragoniHartEnvelope) {
  const double t_eta = 20.0, eps = 0.2, eta = 0.05;
  EXPECT_DOUBLE_EQ(saragoni_hart(0.0, t_eta, eps, eta), 0.0);
  EXPECT_NEAR(saragoni_hart(eps * t_eta, t_eta, eps, eta), 1.0, 1e-12);
  EXPECT_NEAR(saragoni_hart(t_eta, t_eta, eps, eta), eta, 1e-12);
  EXPECT_LT(saragoni_hart(eps * t_eta - 0.5, t_eta, eps, eta), 1.0);
  EXPECT_LT(saragoni_hart(eps * t_eta + 0.5, t_eta, eps, eta), 1.0);
}

TEST(Synth, RejectsBadOptions) {
  auto key_of = [](SynthOptions o) {
    try {
      synthesize(o);
    } catch (const InputError& e) {
      return e.key();
    }
    return std::string("no error");
  };
  SynthOptions o;
  o.duration_s = 0.0;
  EXPECT_EQ(key_of(o), "duration");
  o = {};
  o.pga_g = -0.1;
  EXPECT_EQ(key_of(o), "pga");
  o = {};
  o.dt_s = 30.0;
  EXPECT_EQ(key_of(o), "dt");
  o = {};
  o.wg = 400.0;  // above pi/dt
  EXPECT_EQ(key_of(o), "wg");
  o = {};
  o.zg = 0.0;
  EXPECT_EQ(key_of(o), "zg");
}

}  // namespace
}  // namespace embank::seismic
