#pragma once
// Characterising an acceleration record: peaks, integration, Arias intensity, significant
// duration, CAV, Fourier amplitudes and the mean period. Implemented in
// seismic/src/intensity.cpp. Every function takes the record as given (no processing): run
// processing.h first where a corrected record is wanted.
//
// Each function needs meta.quantity == kAcceleration and at least one sample, and throws
// InputError (naming the record's source) otherwise.

#include <vector>

#include "embank/seismic/record.h"

namespace embank::seismic {

/// Velocity and displacement of the record from rest, by the trapezoidal rule:
/// v[k+1] = v[k] + dt (a[k] + a[k+1]) / 2, d[k+1] = d[k] + dt (v[k] + v[k+1]) / 2.
struct Integrated {
  std::vector<double> velocity;      ///< [m/s], same length as the record
  std::vector<double> displacement;  ///< [m]
  double final_velocity() const { return velocity.empty() ? 0.0 : velocity.back(); }
  double final_displacement() const { return displacement.empty() ? 0.0 : displacement.back(); }
};
Integrated integrate(const Record& rec);

/// Throws InputError unless `rec` is a non-empty acceleration record; `what` names the caller
/// for the message ("record info", "bandpass", ...).
void require_acceleration(const Record& rec, const char* what);

double pga(const Record& rec);  ///< [m/s2] max |a|
double pgv(const Record& rec);  ///< [m/s] max |v| of `integrate(rec)`
double pgd(const Record& rec);  ///< [m] max |d| of `integrate(rec)`

/// Arias (1970) intensity build-up I(t_k) = pi / (2 g) int_0^t_k a^2 dt [m/s], trapezoidal,
/// g = 9.80665 m/s2; I[0] = 0 and I.back() is the Arias intensity.
std::vector<double> arias_buildup(const Record& rec);
double arias_intensity(const Record& rec);  ///< [m/s]

/// Times [s] at which the normalised Arias build-up first reaches `from` and `to` (fractions
/// in [0, 1], from < to), interpolated linearly between samples (Trifunac and Brady 1975).
/// Both 0 for a record of zeros.
struct AriasInterval {
  double start = 0.0;
  double end = 0.0;
  double duration() const { return end - start; }
};
AriasInterval arias_interval(const Record& rec, double from = 0.05, double to = 0.95);
/// D5-95 by default [s].
double significant_duration(const Record& rec, double from = 0.05, double to = 0.95);

/// Cumulative absolute velocity int |a| dt [m/s] (EPRI 1988), trapezoidal.
double cav(const Record& rec);

/// One-sided Fourier amplitude spectrum |X(f_i)| dt [m/s] at f_i = i / (N dt), i = 0..N/2,
/// where X is the DFT of the record padded with zeros to N, the next power of two >= npts.
struct FourierSpectrum {
  std::vector<double> freq_hz;
  std::vector<double> amplitude;  ///< [m/s]
};
FourierSpectrum fourier_amplitude(const Record& rec);

/// Mean period Tm [s] of Rathje, Abrahamson and Bray (1998, J. Geotech. Geoenviron. Eng.
/// 124(2), eq. 3): Tm = sum(C_i^2 / f_i) / sum(C_i^2) over the Fourier amplitudes C_i of
/// `fourier_amplitude` at f_min <= f_i <= f_max (0.25-20 Hz in the paper). 0 when no
/// amplitude in the band is non-zero.
double mean_period(const Record& rec, double f_min_hz = 0.25, double f_max_hz = 20.0);

/// Everything above for `record info`.
struct IntensityMeasures {
  double pga_mps2 = 0.0;
  double pgv_mps = 0.0;
  double pgd_m = 0.0;
  double arias_mps = 0.0;
  double d5_95_s = 0.0;
  double cav_mps = 0.0;
  double tm_s = 0.0;
};
IntensityMeasures intensity_measures(const Record& rec);

}  // namespace embank::seismic
