// Response spectra (spectrum.h) against the closed-form response of a damped oscillator to a
// harmonic ground acceleration, and the Nigam-Jennings coefficients against the matrix
// exponential of the same recurrence.

#include "embank/seismic/spectrum.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "embank/core/error.h"

namespace embank::seismic {
namespace {

constexpr double kPi = std::numbers::pi;

Record harmonic(double amp, double f, double duration, double dt) {
  Record r;
  r.dt = dt;
  const auto n = static_cast<std::size_t>(std::llround(duration / dt)) + 1;
  for (std::size_t k = 0; k < n; ++k)
    r.accel.push_back(amp * std::sin(2.0 * kPi * f * dt * static_cast<double>(k)));
  return r;
}

// u'' + 2 z w u' + w^2 u = -A sin(W t), u(0) = u'(0) = 0: displacement and velocity, for
// under-, critically and over-damped oscillators.
struct Exact {
  double w, z, amp, big_w;
  double p, q, c1, c2, wd;
  Exact(double omega, double zeta, double a, double omega_in)
      : w(omega), z(zeta), amp(a), big_w(omega_in) {
    const double det = std::pow(w * w - big_w * big_w, 2) + std::pow(2 * z * w * big_w, 2);
    p = -amp * (w * w - big_w * big_w) / det;
    q = 2 * z * w * big_w * amp / det;
    c1 = -q;
    wd = w * std::sqrt(std::abs(1 - z * z));
    c2 = z == 1.0 ? w * c1 - big_w * p : (z * w * c1 - big_w * p) / wd;
  }
  double u(double t) const { return p * std::sin(big_w * t) + q * std::cos(big_w * t) + uh(t); }
  double v(double t) const {
    return big_w * p * std::cos(big_w * t) - big_w * q * std::sin(big_w * t) + vh(t);
  }
  double uh(double t) const {
    const double e = std::exp(-z * w * t);
    if (z < 1.0) return e * (c1 * std::cos(wd * t) + c2 * std::sin(wd * t));
    if (z == 1.0) return e * (c1 + c2 * t);
    return e * (c1 * std::cosh(wd * t) + c2 * std::sinh(wd * t));
  }
  double vh(double t) const {
    const double e = std::exp(-z * w * t);
    if (z < 1.0) {
      return e * ((-z * w * c1 + wd * c2) * std::cos(wd * t) +
                  (-z * w * c2 - wd * c1) * std::sin(wd * t));
    }
    if (z == 1.0) return e * (c2 - w * (c1 + c2 * t));
    return e * ((-z * w * c1 + wd * c2) * std::cosh(wd * t) +
                (-z * w * c2 + wd * c1) * std::sinh(wd * t));
  }
};

void check_against_closed_form(double period, double zeta, double f_in, double duration,
                               double dt) {
  SCOPED_TRACE(::testing::Message()
               << "T = " << period << " s, zeta = " << zeta << ", f = " << f_in);
  const double amp = 1.3;
  const Record rec = harmonic(amp, f_in, duration, dt);
  const double w = 2 * kPi / period;
  const Exact ex(w, zeta, amp, 2 * kPi * f_in);
  const auto h = sdof_response(rec, period, zeta);
  double umax = 0.0, amax = 0.0, err = 0.0;
  for (std::size_t k = 0; k < rec.size(); ++k) {
    const double t = dt * static_cast<double>(k);
    const double u = ex.u(t), v = ex.v(t);
    umax = std::max(umax, std::abs(u));
    amax = std::max(amax, std::abs(2 * zeta * w * v + w * w * u));
    err = std::max(err, std::abs(h.displacement[k] - u));
    EXPECT_NEAR(h.abs_acceleration[k], -(2 * zeta * w * h.velocity[k] + w * w * h.displacement[k]),
                1e-12);
  }
  EXPECT_LT(err, 1e-4 * umax);
  SpectrumOptions so;
  so.damping = zeta;
  so.periods = {period};
  const auto s = response_spectrum(rec, so);
  EXPECT_NEAR(s.sd_m[0], umax, 1e-4 * umax);
  EXPECT_DOUBLE_EQ(s.psv_mps[0], w * s.sd_m[0]);
  EXPECT_DOUBLE_EQ(s.psa_mps2[0], w * w * s.sd_m[0]);
  EXPECT_NEAR(s.sa_mps2[0], amax, 1e-4 * amax);
}

TEST(Spectrum, HarmonicInputMatchesClosedForm) {
  check_against_closed_form(0.5, 0.05, 1.0, 20.0, 0.001);  // below resonance
  check_against_closed_form(1.0, 0.05, 1.0, 20.0, 0.001);  // at resonance: beat up to 1/(2 zeta)
  check_against_closed_form(0.2, 0.0, 1.5, 10.0, 0.0005);  // undamped
  check_against_closed_form(1.0, 1.0, 2.0, 10.0, 0.001);   // critically damped
  check_against_closed_form(1.0, 1.5, 2.0, 10.0, 0.001);   // over-damped
}

TEST(Spectrum, SteadyStateAmplitude) {
  // After the transient (exp(-zeta w t) < 1e-4), the amplitude is
  // (A / w^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2), r = W / w.
  const double period = 0.5, zeta = 0.05, f = 1.0, amp = 1.0;
  const Record rec = harmonic(amp, f, 25.0, 0.002);
  const auto h = sdof_response(rec, period, zeta);
  const double w = 2 * kPi / period, r = 2 * kPi * f / w;
  const double want = amp / (w * w) / std::sqrt(std::pow(1 - r * r, 2) + std::pow(2 * zeta * r, 2));
  double late = 0.0;
  for (std::size_t k = static_cast<std::size_t>(20.0 / rec.dt); k < rec.size(); ++k) {
    late = std::max(late, std::abs(h.displacement[k]));
  }
  EXPECT_NEAR(late, want, 1e-3 * want);
}

TEST(Spectrum, NigamJenningsEqualsTheMatrixExponential) {
  for (double zeta : {0.0, 0.02, 0.05, 0.3, 0.7, 0.95}) {
    for (double period : {0.01, 0.1, 1.0, 10.0}) {
      for (double dt : {0.005, 0.02}) {
        SCOPED_TRACE(::testing::Message() << zeta << " " << period << " " << dt);
        const double w = 2 * kPi / period;
        const auto a = nigam_jennings(w, zeta, dt);
        const auto b = recurrence_by_exponential(w, zeta, dt);
        const double tol = 1e-7;
        EXPECT_NEAR(a.a11, b.a11, tol * (1 + std::abs(b.a11)));
        EXPECT_NEAR(a.a12, b.a12, tol * (1 + std::abs(b.a12)) * dt);
        EXPECT_NEAR(a.a21, b.a21, tol * (1 + std::abs(b.a21)));
        EXPECT_NEAR(a.a22, b.a22, tol * (1 + std::abs(b.a22)));
        EXPECT_NEAR(a.b11, b.b11, tol * (std::abs(b.b11) + dt * dt));
        EXPECT_NEAR(a.b12, b.b12, tol * (std::abs(b.b12) + dt * dt));
        EXPECT_NEAR(a.b21, b.b21, tol * (std::abs(b.b21) + dt));
        EXPECT_NEAR(a.b22, b.b22, tol * (std::abs(b.b22) + dt));
      }
    }
  }
}

TEST(Spectrum, DefaultPeriodsAndLimits) {
  const auto t = default_periods();
  ASSERT_EQ(t.size(), 100u);
  EXPECT_DOUBLE_EQ(t.front(), 0.01);
  EXPECT_DOUBLE_EQ(t.back(), 10.0);
  for (std::size_t i = 1; i < t.size(); ++i)
    EXPECT_NEAR(t[i] / t[i - 1], std::pow(1000.0, 1.0 / 99.0), 1e-12);
  // A stiff oscillator follows the ground: SA -> PGA for a slow input.
  const Record rec = harmonic(2.0, 0.5, 8.0, 0.005);
  SpectrumOptions so;
  so.periods = {0.01};
  const auto s = response_spectrum(rec, so);
  EXPECT_NEAR(s.sa_mps2[0], 2.0, 2e-3);
  const auto full = response_spectrum(rec);
  EXPECT_EQ(full.periods_s.size(), 100u);
  EXPECT_EQ(full.sa_mps2.size(), 100u);
  EXPECT_DOUBLE_EQ(full.damping, 0.05);
}

TEST(Spectrum, RejectsBadInput) {
  const Record rec = harmonic(1.0, 1.0, 1.0, 0.01);
  SpectrumOptions neg;
  neg.damping = -0.01;
  EXPECT_THROW(response_spectrum(rec, neg), InputError);
  SpectrumOptions zero_t;
  zero_t.periods = {0.5, 0.0};
  EXPECT_THROW(response_spectrum(rec, zero_t), InputError);
  Record disp = rec;
  disp.meta.quantity = Quantity::kDisplacement;
  EXPECT_THROW(response_spectrum(disp), InputError);
}

}  // namespace
}  // namespace embank::seismic
