// Stochastic synthetic accelerograms (embank/seismic/synth.h).

#include "embank/seismic/synth.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"
#include "embank/seismic/io.h"
#include "embank/seismic/processing.h"
#include "embank/seismic/spectrum.h"

namespace embank::seismic {
namespace {

void require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw InputError("", 0, key, what);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Standard normal deviates from mt19937_64 by the Box-Muller transform on 53-bit uniforms in
// (0, 1): defined by the generator's output alone, unlike std::normal_distribution.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : gen_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = uniform(), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double phi = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

 private:
  double uniform() { return (static_cast<double>(gen_() >> 11) + 0.5) * 0x1.0p-53; }
  std::mt19937_64 gen_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

Record series(const std::vector<double>& a, double dt) {
  Record r;
  r.dt = dt;
  r.accel = a;
  return r;
}

}  // namespace

void validate(const SynthOptions& o) {
  require(o.duration_s > 0.0 && std::isfinite(o.duration_s), "duration",
          num(o.duration_s) + " s: expected > 0");
  require(o.dt_s > 0.0 && o.dt_s < o.duration_s, "dt",
          num(o.dt_s) + " s: expected 0 < dt < duration");
  require(o.duration_s / o.dt_s <= 1.0e8, "dt", "more than 1e8 samples: expected a larger dt");
  require(o.pga_g > 0.0 && std::isfinite(o.pga_g), "pga", num(o.pga_g) + " g: expected > 0");
  require(o.wg > 0.0 && std::isfinite(o.wg), "wg", num(o.wg) + " rad/s: expected > 0");
  require(o.wg * o.dt_s < std::numbers::pi, "wg",
          num(o.wg) + " rad/s: expected below the Nyquist frequency pi/dt = " +
              num(std::numbers::pi / o.dt_s));
  require(o.zg > 0.0 && std::isfinite(o.zg), "zg", num(o.zg) + ": expected > 0");
  require(o.wf >= 0.0 && o.wf * o.dt_s < std::numbers::pi, "wf",
          num(o.wf) + " rad/s: expected 0 (off) or 0 < wf < pi/dt");
  require(o.zf > 0.0 && std::isfinite(o.zf), "zf", num(o.zf) + ": expected > 0");
  require(o.envelope_eps > 0.0 && o.envelope_eps < 1.0, "envelope_eps",
          num(o.envelope_eps) + ": expected in (0, 1)");
  require(o.envelope_eta > 0.0 && o.envelope_eta < 1.0, "envelope_eta",
          num(o.envelope_eta) + ": expected in (0, 1)");
}

double saragoni_hart(double t, double t_eta, double eps, double eta) {
  if (t <= 0.0) return 0.0;
  const double b = -eps * std::log(eta) / (1.0 + eps * (std::log(eps) - 1.0));
  const double c = b / eps;
  const double a = std::pow(std::exp(1.0) / eps, b);
  const double x = t / t_eta;
  return a * std::pow(x, b) * std::exp(-c * x);
}

Record synthesize(const SynthOptions& o) {
  validate(o);
  const auto n = static_cast<std::size_t>(std::floor(o.duration_s / o.dt_s * (1.0 + 1e-12))) + 1;
  Gaussian gauss(o.seed);
  std::vector<double> w(n);
  for (double& x : w) x = gauss();

  // Kanai-Tajimi: absolute acceleration of the ground oscillator.
  const double tg = 2.0 * std::numbers::pi / o.wg;
  std::vector<double> a = sdof_response(series(w, o.dt_s), tg, o.zg).abs_acceleration;
  if (o.wf > 0.0) {
    // Clough-Penzien: relative acceleration of the second oscillator = absolute - input.
    const auto cp = sdof_response(series(a, o.dt_s), 2.0 * std::numbers::pi / o.wf, o.zf);
    for (std::size_t k = 0; k < n; ++k) a[k] = cp.abs_acceleration[k] - a[k];
  }
  std::vector<double> env(n);
  for (std::size_t k = 0; k < n; ++k) {
    env[k] = saragoni_hart(o.dt_s * static_cast<double>(k), o.duration_s, o.envelope_eps,
                           o.envelope_eta);
    a[k] *= env[k];
  }

  // Baseline: subtract e(t) (c0 + c1 t) with the trapezoidal final velocity and displacement
  // of the result zero. Both are linear in the record, so two 2x2 equations decide c0, c1.
  auto ends = [&](const std::vector<double>& x) {
    const auto in = integrate(series(x, o.dt_s));
    return std::pair{in.final_velocity(), in.final_displacement()};
  };
  std::vector<double> p0 = env, p1(n);
  for (std::size_t k = 0; k < n; ++k) p1[k] = env[k] * o.dt_s * static_cast<double>(k);
  const auto [va, da] = ends(a);
  const auto [v0, d0] = ends(p0);
  const auto [v1, d1] = ends(p1);
  const double det = v0 * d1 - v1 * d0;
  double c0 = 0.0, c1 = 0.0;
  if (std::abs(det) > 0.0) {
    c0 = (va * d1 - v1 * da) / det;
    c1 = (v0 * da - va * d0) / det;
  }
  for (std::size_t k = 0; k < n; ++k) a[k] -= c0 * p0[k] + c1 * p1[k];

  Record rec = series(a, o.dt_s);
  rec.meta.format = "synthetic";
  rec.meta.file_unit = AccelUnit::kG;
  rec.meta.file_unit_name = "g";
  rec.meta.event = "synthetic (seed " + std::to_string(o.seed) + ")";
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "synth: Kanai-Tajimi white noise, wg = %g rad/s, zg = %g%s; Saragoni-Hart "
                "envelope eps = %g, eta = %g, t_eta = %g s; mt19937_64 seed %llu; %zu samples at "
                "dt = %g s",
                o.wg, o.zg,
                o.wf > 0.0
                    ? (", Clough-Penzien wf = " + num(o.wf) + " rad/s, zf = " + num(o.zf)).c_str()
                    : "",
                o.envelope_eps, o.envelope_eta, o.duration_s,
                static_cast<unsigned long long>(o.seed), n, o.dt_s);
  rec.meta.processing.emplace_back(buf);
  std::snprintf(buf, sizeof buf,
                "baseline: envelope-weighted linear correction e(t) (%.6g + %.6g t) m/s2, final "
                "velocity and displacement set to zero",
                c0, c1);
  rec.meta.processing.emplace_back(buf);
  return scale_to_pga(rec, o.pga_g);
}

}  // namespace embank::seismic
