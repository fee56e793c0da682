#pragma once
// Internal to seismic/: the two ground-motion measures the empirical screening needs from a
// record, PGV and one ordinate of the elastic response spectrum. Kept here, small and
// private, so that the screening does not depend on the records half's processing.

#include <span>

namespace embank::seismic::detail {

/// Peak |v| [m/s] of the velocity integrated from rest by the trapezoidal rule (no baseline
/// correction: a record with a baseline error should be processed first).
double peak_ground_velocity(std::span<const double> accel_mps2, double dt_s);

/// Pseudo-spectral acceleration w^2 max|u| [m/s2] of a linear SDOF oscillator,
/// u'' + 2 xi w u' + w^2 u = -a, w = 2 pi / period, by the Nigam and Jennings (1969)
/// recurrence, exact for acceleration varying linearly between samples. period > 0,
/// 0 <= damping < 1.
double pseudo_spectral_acceleration(std::span<const double> accel_mps2, double dt_s,
                                    double period_s, double damping);

}  // namespace embank::seismic::detail
