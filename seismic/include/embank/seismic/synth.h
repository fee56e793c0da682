#pragma once
// Stochastic synthetic accelerograms, so that the project's own scenes need no third-party
// record. Implemented in seismic/src/synth.cpp.
//
// Method (a uniformly modulated non-stationary process):
//  1. Gaussian white noise w_k, k = 0..N-1, from std::mt19937_64 seeded with `seed` (Box-Muller
//     on its 53-bit uniforms, so the sequence is the same on every standard library).
//  2. Kanai-Tajimi filter (Kanai 1957; Tajimi 1960): the absolute acceleration of an
//     oscillator (wg, zg) driven by w, |H|^2 = (wg^4 + 4 zg^2 wg^2 w^2) /
//     ((wg^2 - w^2)^2 + 4 zg^2 wg^2 w^2), stepped by the exact recurrence of spectrum.h.
//     Optionally the Clough-Penzien (1975) high-pass: the relative acceleration of a second
//     oscillator (wf, zf) driven by the Kanai-Tajimi output, |H|^2 = w^4 / ((wf^2 - w^2)^2 +
//     4 zf^2 wf^2 w^2).
//  3. Saragoni and Hart (1974) envelope in the form of Boore (2003, Pure Appl. Geophys. 160,
//     635-676, its "Saragoni-Hart window"): e(t) = a (t/t_eta)^b exp(-c t/t_eta), b = -eps ln(eta)
//     / (1 + eps (ln(eps) - 1)), c = b / eps, a = (e / eps)^b; it rises from 0 at t = 0 to 1 at t =
//     eps t_eta and falls to eta at t = t_eta. Here t_eta = the duration, so the record ends at eta
//     times its envelope peak.
//  4. Baseline: the envelope-weighted linear correction e(t) (c0 + c1 t) whose coefficients
//     make the trapezoidal final velocity and displacement exactly zero.
//  5. Scaling to the target PGA (exact, after the baseline step).
// Defaults: 20 s, dt 0.01 s, 0.4 g, wg = 5 pi rad/s and zg = 0.6 (the firm-ground values
// commonly quoted after Kanai 1957 and Tajimi 1960), eps = 0.2, eta = 0.05 (Boore 2003),
// Clough-Penzien off.

#include <cstdint>
#include <numbers>

#include "embank/seismic/record.h"

namespace embank::seismic {

struct SynthOptions {
  double duration_s = 20.0;            ///< record length [s], > 0
  double dt_s = 0.01;                  ///< sample interval [s], > 0, < duration
  double pga_g = 0.4;                  ///< target peak ground acceleration [g], > 0
  std::uint64_t seed = 1;              ///< the same seed gives the same record
  double wg = 5.0 * std::numbers::pi;  ///< Kanai-Tajimi ground frequency [rad/s], > 0
  double zg = 0.6;                     ///< Kanai-Tajimi ground damping ratio, > 0
  double wf = 0.0;                     ///< Clough-Penzien high-pass frequency [rad/s]; 0: off
  double zf = 0.6;                     ///< Clough-Penzien damping ratio, > 0
  double envelope_eps = 0.2;           ///< Saragoni-Hart: time of the peak / t_eta, in (0, 1)
  double envelope_eta = 0.05;          ///< Saragoni-Hart: envelope at t_eta, in (0, 1)
};

/// Throws InputError (key: the option's name) for options out of range.
void validate(const SynthOptions& opt);

/// The Saragoni-Hart envelope e(t) described above (0 for t <= 0).
double saragoni_hart(double t, double t_eta, double eps, double eta);

/// A synthetic record (meta.format "synthetic", file unit g) with its steps in
/// meta.processing.
Record synthesize(const SynthOptions& opt);

}  // namespace embank::seismic
