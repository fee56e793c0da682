#pragma once
// Linear elastic response spectra of an acceleration record by the piecewise-exact
// recurrence of Nigam and Jennings (1969, "Calculation of response spectra from strong-motion
// earthquake records", BSSA 59(2), 909-922). Implemented in seismic/src/spectrum.cpp.
//
// The oscillator u'' + 2 zeta w u' + w^2 u = -a_g(t), w = 2 pi / T, starts at rest and the
// ground acceleration is taken as linear between samples; the recurrence is then exact for
// any dt (no dt <= T/10 condition as for Newmark-beta). Peaks are taken over the samples, so
// for T much shorter than dt the peak between samples is missed (SA tends to PGA there).
// For zeta < 1 the coefficients are the closed forms of Nigam and Jennings; for zeta >= 1
// (critically and over-damped) the same recurrence is formed from the matrix exponential of
// the oscillator's state matrix (Van Loan 1978), which equals the closed forms where both
// exist.

#include <vector>

#include "embank/seismic/record.h"

namespace embank::seismic {

/// 100 periods log-spaced from 0.01 s to 10 s, both included: T_i = 0.01 * 1000^(i / 99).
std::vector<double> default_periods();

struct SpectrumOptions {
  double damping = 0.05;        ///< ratio of critical, >= 0
  std::vector<double> periods;  ///< [s], each > 0; empty: default_periods()
};

struct ResponseSpectrum {
  double damping = 0.05;
  std::vector<double> periods_s;
  std::vector<double> sd_m;      ///< max |u| [m]
  std::vector<double> psv_mps;   ///< w SD [m/s]
  std::vector<double> psa_mps2;  ///< w^2 SD [m/s2]
  std::vector<double> sa_mps2;   ///< max |u'' + a_g| = max |2 zeta w u' + w^2 u| [m/s2]
};

/// Throws InputError for a negative or non-finite damping, a period <= 0, or a record that
/// is not a non-empty acceleration record.
ResponseSpectrum response_spectrum(const Record& rec, const SpectrumOptions& opt = {});

/// The oscillator's history at the samples: relative displacement [m] and velocity [m/s],
/// and absolute acceleration u'' + a_g [m/s2].
struct SdofResponse {
  std::vector<double> displacement;
  std::vector<double> velocity;
  std::vector<double> abs_acceleration;
};
SdofResponse sdof_response(const Record& rec, double period_s, double damping);

/// The recurrence [u, u']_{k+1} = A [u, u']_k + B [a_k, a_{k+1}] for step dt, natural
/// circular frequency w [rad/s] and damping ratio zeta. Exposed for tests.
struct NigamJennings {
  double a11, a12, a21, a22;
  double b11, b12, b21, b22;
};
NigamJennings nigam_jennings(double omega, double zeta, double dt);
/// The same from the matrix exponential, for any zeta >= 0. Exposed for tests.
NigamJennings recurrence_by_exponential(double omega, double zeta, double dt);

}  // namespace embank::seismic
