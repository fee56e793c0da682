// PGV and one spectral ordinate for the empirical screening (see screening_motion.h).

#include "screening_motion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace embank::seismic::detail {

double peak_ground_velocity(std::span<const double> accel, double dt) {
  double v = 0.0, peak = 0.0;
  for (std::size_t k = 1; k < accel.size(); ++k) {
    v += 0.5 * dt * (accel[k - 1] + accel[k]);
    peak = std::max(peak, std::abs(v));
  }
  return peak;
}

double pseudo_spectral_acceleration(std::span<const double> accel, double dt, double period,
                                    double xi) {
  // Nigam, N. C. and Jennings, P. C. (1969), Calculation of response spectra from
  // strong-motion earthquake records, BSSA 59(2) 909-922: the state (u, u') after one step
  // is A (u, u') + B (a_k, a_k+1), both 2x2 and constant for a given period, damping, dt.
  const double w = 2.0 * std::numbers::pi / period;
  const double s = std::sqrt(1.0 - xi * xi);
  const double wd = w * s;
  const double e = std::exp(-xi * w * dt);
  const double sn = std::sin(wd * dt), cs = std::cos(wd * dt);
  const double w2 = w * w, w3 = w2 * w;

  const double a11 = e * (xi / s * sn + cs);
  const double a12 = e * sn / wd;
  const double a21 = -w / s * e * sn;
  const double a22 = e * (cs - xi / s * sn);

  const double t1 = (2.0 * xi * xi - 1.0) / (w2 * dt);
  const double t2 = 2.0 * xi / (w3 * dt);
  const double b11 = e * ((t1 + xi / w) * sn / wd + (t2 + 1.0 / w2) * cs) - t2;
  const double b12 = -e * (t1 * sn / wd + t2 * cs) - 1.0 / w2 + t2;
  const double b21 = e * ((t1 + xi / w) * (cs - xi / s * sn) - (t2 + 1.0 / w2) * (wd * sn + xi * w * cs)) +
                     1.0 / (w2 * dt);
  const double b22 = -e * (t1 * (cs - xi / s * sn) - t2 * (wd * sn + xi * w * cs)) - 1.0 / (w2 * dt);

  double u = 0.0, v = 0.0, peak = 0.0;
  for (std::size_t k = 1; k < accel.size(); ++k) {
    const double u1 = a11 * u + a12 * v + b11 * accel[k - 1] + b12 * accel[k];
    const double v1 = a21 * u + a22 * v + b21 * accel[k - 1] + b22 * accel[k];
    u = u1;
    v = v1;
    peak = std::max(peak, std::abs(u));
  }
  return w2 * peak;
}

}  // namespace embank::seismic::detail
