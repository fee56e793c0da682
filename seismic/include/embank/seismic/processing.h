#pragma once
// Processing of acceleration records. Each step is a function Record -> Record that leaves
// its input alone and appends one line to the result's meta.processing saying what it did.
// Implemented in seismic/src/processing.cpp; the choices are discussed in
// docs/seismic-records.md. Every step needs a non-empty acceleration record and throws
// InputError (key: the step's name) for parameters out of range.

#include <string>
#include <string_view>
#include <vector>

#include "embank/seismic/record.h"

namespace embank::seismic {

/// What the baseline polynomial is fitted to.
enum class BaselineFit {
  /// a(t) ~ sum_{j<=order} c_j t^j by least squares, subtracted from a.
  kAcceleration,
  /// d(t) ~ sum_{j=2..order} c_j t^j fitted to the trapezoidal double integral of a (no
  /// constant or linear term: d and v start at 0); its second derivative, a polynomial of
  /// order `order - 2`, is subtracted from a (a displacement fit of the kind reviewed by
  /// Boore and Bommer 2005, Soil Dyn. Earthq. Eng. 25, 93-115). Needs order >= 2.
  kDisplacement,
};

/// Least-squares polynomial baseline of order 0..10 (time scaled to [-1, 1] or [0, 1] for
/// conditioning; solved by column-pivoted Householder QR).
Record baseline_correct(const Record& rec, int order, BaselineFit fit = BaselineFit::kAcceleration);

/// What `bandpass` does with its zero pads after filtering.
enum class Pads {
  /// Cut them off: the record keeps its length and time origin. The acausal filter's
  /// response reaches into the pads, so the velocity and displacement integrated from rest
  /// over the cut record need not end at zero; follow with `baseline:N:disp` where that
  /// matters.
  kRemove,
  /// Keep them (Boore 2005's advice): the record grows by the pads at both ends and its first
  /// sample moves to t = pad length; its integrals are then consistent with the filter.
  kKeep,
};

/// Zero-phase Butterworth band-pass: a high-pass of order `order` at f_low and a low-pass of
/// order `order` at f_high, each a cascade of second-order sections from the analogue
/// prototype by the bilinear transform with pre-warped corners, run forward then backward
/// (so the gain is |H|^2: 1/2 at each corner, and the effective order doubles). f_low = 0
/// skips the high-pass, f_high = 0 the low-pass; f_high must be below the Nyquist frequency.
/// Padding: zeros at each end of length 1.5 order / f_c, f_c the lowest corner used (Boore
/// 2005, BSSA 95(2), 745-750, gives this as the total pad length for an acausal filter; we
/// put it at each end, which is safer), then removed or kept as `pads` says.
Record bandpass(const Record& rec, double f_low_hz, double f_high_hz, int order = 4,
                Pads pads = Pads::kRemove);
Record lowpass(const Record& rec, double f_hz, int order = 4, Pads pads = Pads::kRemove);
Record highpass(const Record& rec, double f_hz, int order = 4, Pads pads = Pads::kRemove);

/// Cosine (Tukey) taper: the first and the last `fraction` of the duration are multiplied by
/// (1 - cos(pi s / L)) / 2, s the time from the nearer end, L = fraction * duration;
/// fraction in (0, 0.5].
Record taper(const Record& rec, double fraction);

/// Resampling to `new_dt` [s]: when new_dt > dt, first a zero-phase Butterworth low-pass
/// (order 8 each way) at 0.8 times the new Nyquist frequency, against aliasing; then a
/// natural cubic spline through the samples (GSL) evaluated at k new_dt for k new_dt <= the
/// duration. Needs at least 3 samples.
Record resample(const Record& rec, double new_dt);

/// Multiplies by `factor` (finite; negative reverses the polarity).
Record scale(const Record& rec, double factor);
/// Scales so that max |a| = pga_g g exactly (g = 9.80665 m/s2); pga_g > 0.
Record scale_to_pga(const Record& rec, double pga_g);

/// Keeps the samples from the first where the Arias build-up reaches `from` of the total to
/// the first where it reaches `to` (0 <= from < to <= 1), and restarts time at 0.
Record trim_arias(const Record& rec, double from, double to);

/// The velocity [m/s] or displacement [m] history by trapezoidal integration from rest, as a
/// record with meta.quantity set; the log line states the final value (the drift).
Record to_velocity(const Record& rec);
Record to_displacement(const Record& rec);

/// One step of a textual pipeline, parsed:
///   baseline:ORDER[:acc|disp]    polynomial baseline (default fitted to acceleration)
///   bandpass:F_LOW:F_HIGH[:N[:keep]]  zero-phase Butterworth band-pass, N = 4 by default;
///                                "keep" keeps the zero pads (Pads::kKeep)
///   lowpass:F[:N[:keep]], highpass:F[:N[:keep]]
///   taper:FRACTION               cosine taper of each end, fraction of the duration
///   resample:DT                  new sample interval [s]
///   scale:FACTOR                 multiply by a factor
///   scale-pga:PGA                scale to a peak ground acceleration [g]
///   trim-arias:FROM:TO           keep between two fractions of the Arias intensity
struct ProcessingStep {
  enum class Kind {
    kBaseline,
    kBandpass,
    kLowpass,
    kHighpass,
    kTaper,
    kResample,
    kScale,
    kScalePga,
    kTrimArias
  };
  Kind kind = Kind::kScale;
  std::string spec;            ///< as written
  std::vector<double> values;  ///< the numbers, in order
  BaselineFit fit = BaselineFit::kAcceleration;
  Pads pads = Pads::kRemove;
};

/// Throws InputError (key "step 'SPEC'") naming what was expected.
ProcessingStep parse_step(std::string_view spec);
std::vector<ProcessingStep> parse_pipeline(const std::vector<std::string>& specs);
Record apply_step(const Record& rec, const ProcessingStep& step);
Record apply_pipeline(const Record& rec, const std::vector<ProcessingStep>& steps);

/// The zero-phase Butterworth filter of `bandpass` on a plain series sampled at dt (no
/// record, no log); with Pads::kKeep the result has `butterworth_pad(...)` extra samples at
/// each end. Exposed for resampling and tests.
std::vector<double> zero_phase_butterworth(const std::vector<double>& x, double dt, double f_low_hz,
                                           double f_high_hz, int order, Pads pads = Pads::kRemove);
/// Samples of zero padding at each end: ceil(1.5 order / f_c / dt).
std::size_t butterworth_pad(double dt, double f_low_hz, double f_high_hz, int order);

}  // namespace embank::seismic
