// Intensity measures (embank/seismic/intensity.h).

#include "embank/seismic/intensity.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_real.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <string>

#include "embank/core/error.h"
#include "embank/seismic/io.h"

namespace embank::seismic {
namespace {

double peak_abs(const std::vector<double>& v) {
  double p = 0.0;
  for (double x : v) p = std::max(p, std::abs(x));
  return p;
}

// Time at which the cumulative `c` (non-decreasing, c[0] = 0) first reaches `level`,
// interpolated linearly between samples.
double crossing_time(const std::vector<double>& c, double level, double dt) {
  if (level <= c.front()) return 0.0;
  const auto it = std::lower_bound(c.begin(), c.end(), level);
  if (it == c.end()) return dt * static_cast<double>(c.size() - 1);
  const auto k = static_cast<std::size_t>(it - c.begin());
  const double lo = c[k - 1], hi = c[k];
  const double frac = hi > lo ? (level - lo) / (hi - lo) : 0.0;
  return dt * (static_cast<double>(k - 1) + frac);
}

void quiet_gsl() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

}  // namespace

void require_acceleration(const Record& rec, const char* what) {
  if (rec.meta.quantity != Quantity::kAcceleration) {
    throw InputError(rec.meta.source.string(), 0, "",
                     std::string(what) + " needs an acceleration record; this one holds " +
                         quantity_name(rec.meta.quantity));
  }
  if (rec.accel.empty())
    throw InputError(rec.meta.source.string(), 0, "", std::string(what) + ": empty record");
  if (!(rec.dt > 0.0)) {
    throw InputError(rec.meta.source.string(), 0, "dt", std::string(what) + ": expected dt > 0");
  }
}

Integrated integrate(const Record& rec) {
  require_acceleration(rec, "integration");
  const std::size_t n = rec.size();
  Integrated out;
  out.velocity.assign(n, 0.0);
  out.displacement.assign(n, 0.0);
  const double h = 0.5 * rec.dt;
  for (std::size_t k = 1; k < n; ++k) {
    out.velocity[k] = out.velocity[k - 1] + h * (rec.accel[k - 1] + rec.accel[k]);
    out.displacement[k] = out.displacement[k - 1] + h * (out.velocity[k - 1] + out.velocity[k]);
  }
  return out;
}

double pga(const Record& rec) {
  require_acceleration(rec, "PGA");
  return peak_abs(rec.accel);
}

double pgv(const Record& rec) { return peak_abs(integrate(rec).velocity); }

double pgd(const Record& rec) { return peak_abs(integrate(rec).displacement); }

std::vector<double> arias_buildup(const Record& rec) {
  require_acceleration(rec, "Arias intensity");
  const double c = std::numbers::pi / (2.0 * kStandardGravity) * 0.5 * rec.dt;
  std::vector<double> out(rec.size(), 0.0);
  for (std::size_t k = 1; k < rec.size(); ++k) {
    out[k] = out[k - 1] + c * (rec.accel[k - 1] * rec.accel[k - 1] + rec.accel[k] * rec.accel[k]);
  }
  return out;
}

double arias_intensity(const Record& rec) { return arias_buildup(rec).back(); }

AriasInterval arias_interval(const Record& rec, double from, double to) {
  if (!(from >= 0.0 && to <= 1.0 && from < to)) {
    throw InputError("", 0, "arias interval",
                     "fractions " + std::to_string(from) + ", " + std::to_string(to) +
                         ": expected 0 <= from < to <= 1");
  }
  const auto c = arias_buildup(rec);
  const double total = c.back();
  if (!(total > 0.0)) return {};
  return {crossing_time(c, from * total, rec.dt), crossing_time(c, to * total, rec.dt)};
}

double significant_duration(const Record& rec, double from, double to) {
  return arias_interval(rec, from, to).duration();
}

double cav(const Record& rec) {
  require_acceleration(rec, "CAV");
  double s = 0.0;
  for (std::size_t k = 1; k < rec.size(); ++k) {
    s += 0.5 * rec.dt * (std::abs(rec.accel[k - 1]) + std::abs(rec.accel[k]));
  }
  return s;
}

FourierSpectrum fourier_amplitude(const Record& rec) {
  require_acceleration(rec, "Fourier spectrum");
  quiet_gsl();
  std::size_t n = 1;
  while (n < rec.size()) n <<= 1;
  std::vector<double> x(n, 0.0);
  std::copy(rec.accel.begin(), rec.accel.end(), x.begin());
  FourierSpectrum out;
  out.freq_hz.resize(n / 2 + 1);
  out.amplitude.resize(n / 2 + 1);
  if (n == 1) {
    out.freq_hz[0] = 0.0;
    out.amplitude[0] = std::abs(x[0]) * rec.dt;
    return out;
  }
  // Half-complex result: x[0] = Re X_0, x[i] = Re X_i, x[n - i] = Im X_i, x[n/2] = Re X_{n/2}.
  const int status = gsl_fft_real_radix2_transform(x.data(), 1, n);
  if (status != GSL_SUCCESS) {
    throw RunError(std::string("Fourier transform failed: ") + gsl_strerror(status));
  }
  const double df = 1.0 / (static_cast<double>(n) * rec.dt);
  for (std::size_t i = 0; i <= n / 2; ++i) {
    const double re = x[i];
    const double im = (i == 0 || i == n / 2) ? 0.0 : x[n - i];
    out.freq_hz[i] = df * static_cast<double>(i);
    out.amplitude[i] = std::hypot(re, im) * rec.dt;
  }
  return out;
}

double mean_period(const Record& rec, double f_min_hz, double f_max_hz) {
  if (!(f_min_hz > 0.0 && f_max_hz > f_min_hz)) {
    throw InputError("", 0, "mean period", "band: expected 0 < f_min < f_max");
  }
  const auto fs = fourier_amplitude(rec);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 1; i < fs.freq_hz.size(); ++i) {
    const double f = fs.freq_hz[i];
    if (f < f_min_hz || f > f_max_hz) continue;
    const double c2 = fs.amplitude[i] * fs.amplitude[i];
    num += c2 / f;
    den += c2;
  }
  return den > 0.0 ? num / den : 0.0;
}

IntensityMeasures intensity_measures(const Record& rec) {
  require_acceleration(rec, "intensity measures");
  const auto in = integrate(rec);
  IntensityMeasures m;
  m.pga_mps2 = peak_abs(rec.accel);
  m.pgv_mps = peak_abs(in.velocity);
  m.pgd_m = peak_abs(in.displacement);
  m.arias_mps = arias_intensity(rec);
  m.d5_95_s = significant_duration(rec);
  m.cav_mps = cav(rec);
  m.tm_s = mean_period(rec);
  return m;
}

}  // namespace embank::seismic
