// Response spectra by the Nigam-Jennings recurrence (embank/seismic/spectrum.h).

#include "embank/seismic/spectrum.h"

#include <Eigen/Core>
#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"

namespace embank::seismic {
namespace {

void check_damping(double zeta) {
  if (!(zeta >= 0.0) || !std::isfinite(zeta)) {
    throw InputError("", 0, "damping", std::to_string(zeta) + ": expected a ratio >= 0");
  }
}

void check_period(double t) {
  if (!(t > 0.0) || !std::isfinite(t)) {
    throw InputError("", 0, "periods", std::to_string(t) + " s: expected periods > 0");
  }
}

NigamJennings coefficients(double omega, double zeta, double dt) {
  return zeta < 1.0 ? nigam_jennings(omega, zeta, dt) : recurrence_by_exponential(omega, zeta, dt);
}

}  // namespace

std::vector<double> default_periods() {
  std::vector<double> t(100);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = 0.01 * std::pow(1000.0, static_cast<double>(i) / 99.0);
  }
  t.back() = 10.0;
  return t;
}

NigamJennings nigam_jennings(double omega, double zeta, double dt) {
  // Nigam and Jennings (1969), eqs. for A(zeta, w, dt) and B(zeta, w, dt), zeta < 1.
  const double w = omega;
  const double s1z = std::sqrt(1.0 - zeta * zeta);
  const double wd = w * s1z;
  const double e = std::exp(-zeta * w * dt);
  const double s = std::sin(wd * dt);
  const double c = std::cos(wd * dt);
  const double r = zeta / s1z;
  NigamJennings k{};
  k.a11 = e * (r * s + c);
  k.a12 = e * s / wd;
  k.a21 = -w / s1z * e * s;
  k.a22 = e * (c - r * s);
  const double t1 = (2.0 * zeta * zeta - 1.0) / (w * w * dt);
  const double t2 = 2.0 * zeta / (w * w * w * dt);
  const double w2 = 1.0 / (w * w);
  const double cr = c - r * s;
  const double ws = wd * s + zeta * w * c;
  k.b11 = e * ((t1 + zeta / w) * s / wd + (t2 + w2) * c) - t2;
  k.b12 = -e * (t1 * s / wd + t2 * c) - w2 + t2;
  k.b21 = e * ((t1 + zeta / w) * cr - (t2 + w2) * ws) + w2 / dt;
  k.b22 = -e * (t1 * cr - t2 * ws) - w2 / dt;
  return k;
}

NigamJennings recurrence_by_exponential(double omega, double zeta, double dt) {
  // State x = [u, u'], x' = F x + G a(t), a linear over the step: a = a_k + s (a_{k+1} - a_k)/dt.
  // With z = [x, a, a'], z' = M z and exp(M dt) = [[Phi, P, Q], [0, 1, dt], [0, 0, 1]], so
  // x_{k+1} = Phi x_k + (P - Q/dt) a_k + (Q/dt) a_{k+1} (Van Loan 1978, block exponentials).
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 1) = 1.0;
  m(1, 0) = -omega * omega;
  m(1, 1) = -2.0 * zeta * omega;
  m(1, 2) = -1.0;
  m(2, 3) = 1.0;
  const Eigen::Matrix4d e = (m * dt).exp();
  NigamJennings k{};
  k.a11 = e(0, 0);
  k.a12 = e(0, 1);
  k.a21 = e(1, 0);
  k.a22 = e(1, 1);
  k.b11 = e(0, 2) - e(0, 3) / dt;
  k.b12 = e(0, 3) / dt;
  k.b21 = e(1, 2) - e(1, 3) / dt;
  k.b22 = e(1, 3) / dt;
  return k;
}

SdofResponse sdof_response(const Record& rec, double period_s, double damping) {
  require_acceleration(rec, "SDOF response");
  check_period(period_s);
  check_damping(damping);
  const double w = 2.0 * std::numbers::pi / period_s;
  const auto k = coefficients(w, damping, rec.dt);
  const std::size_t n = rec.size();
  SdofResponse out;
  out.displacement.assign(n, 0.0);
  out.velocity.assign(n, 0.0);
  out.abs_acceleration.assign(n, 0.0);
  double u = 0.0, v = 0.0;
  const double cv = 2.0 * damping * w, cu = w * w;
  out.abs_acceleration[0] = 0.0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a0 = rec.accel[i], a1 = rec.accel[i + 1];
    const double un = k.a11 * u + k.a12 * v + k.b11 * a0 + k.b12 * a1;
    const double vn = k.a21 * u + k.a22 * v + k.b21 * a0 + k.b22 * a1;
    u = un;
    v = vn;
    out.displacement[i + 1] = u;
    out.velocity[i + 1] = v;
    out.abs_acceleration[i + 1] = -(cv * v + cu * u);
  }
  return out;
}

ResponseSpectrum response_spectrum(const Record& rec, const SpectrumOptions& opt) {
  require_acceleration(rec, "response spectrum");
  check_damping(opt.damping);
  ResponseSpectrum out;
  out.damping = opt.damping;
  out.periods_s = opt.periods.empty() ? default_periods() : opt.periods;
  for (double t : out.periods_s) check_period(t);
  const std::size_t np = out.periods_s.size();
  out.sd_m.resize(np);
  out.psv_mps.resize(np);
  out.psa_mps2.resize(np);
  out.sa_mps2.resize(np);
  const std::size_t n = rec.size();
  const double* a = rec.accel.data();
  for (std::size_t p = 0; p < np; ++p) {
    const double w = 2.0 * std::numbers::pi / out.periods_s[p];
    const auto k = coefficients(w, opt.damping, rec.dt);
    const double cv = 2.0 * opt.damping * w, cu = w * w;
    double u = 0.0, v = 0.0, umax = 0.0, amax = 0.0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double un = k.a11 * u + k.a12 * v + k.b11 * a[i] + k.b12 * a[i + 1];
      const double vn = k.a21 * u + k.a22 * v + k.b21 * a[i] + k.b22 * a[i + 1];
      u = un;
      v = vn;
      umax = std::max(umax, std::abs(u));
      amax = std::max(amax, std::abs(cv * v + cu * u));
    }
    out.sd_m[p] = umax;
    out.psv_mps[p] = w * umax;
    out.psa_mps2[p] = w * w * umax;
    out.sa_mps2[p] = amax;
  }
  return out;
}

}  // namespace embank::seismic
