// Processing steps (embank/seismic/processing.h).

#include "embank/seismic/processing.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_interp.h>

#include <Eigen/Dense>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <memory>
#include <mutex>
#include <numbers>

#include "embank/core/error.h"
#include "embank/seismic/intensity.h"

namespace embank::seismic {
namespace {

[[noreturn]] void bad(const std::string& key, const std::string& what) {
  throw InputError("", 0, key, what);
}

std::string printf_string(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string printf_string(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return buf;
}

void quiet_gsl() {
  static std::once_flag once;
  std::call_once(once, [] { gsl_set_error_handler_off(); });
}

// One second-order section y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x.
struct Biquad {
  double b0, b1, b2, a1, a2;
};

// Butterworth low- or high-pass of order n at fc [Hz] for sample interval dt, as sections.
// Analogue prototype poles wc exp(i theta_k), theta_k = pi/2 + pi (2k + 1) / (2n); each
// conjugate pair gives s^2 - 2 Re(p) s + wc^2 (and the odd pole s + wc), mapped by the
// bilinear transform s = K (1 - z^-1) / (1 + z^-1), K = 2 / dt, with the corner pre-warped,
// wc = K tan(pi fc dt), so that the digital gain at fc is exactly 1/sqrt(2).
std::vector<Biquad> butterworth_sections(int n, double fc, double dt, bool high) {
  const double k = 2.0 / dt;
  const double wc = k * std::tan(std::numbers::pi * fc * dt);
  std::vector<Biquad> out;
  for (int i = 0; i < n / 2; ++i) {
    const double theta = 0.5 * std::numbers::pi + std::numbers::pi * (2.0 * i + 1.0) / (2.0 * n);
    const double re = wc * std::cos(theta);
    const double a0 = k * k - 2.0 * re * k + wc * wc;
    const double a1 = 2.0 * wc * wc - 2.0 * k * k;
    const double a2 = k * k + 2.0 * re * k + wc * wc;
    const double g = high ? k * k : wc * wc;
    const double s = high ? -1.0 : 1.0;
    out.push_back({g / a0, 2.0 * s * g / a0, g / a0, a1 / a0, a2 / a0});
  }
  if (n % 2 == 1) {
    const double a0 = k + wc;
    const double a1 = wc - k;
    if (high)
      out.push_back({k / a0, -k / a0, 0.0, a1 / a0, 0.0});
    else
      out.push_back({wc / a0, wc / a0, 0.0, a1 / a0, 0.0});
  }
  return out;
}

// Direct form II transposed, section by section, in place, from rest.
void run_sections(std::vector<double>& x, const std::vector<Biquad>& sections) {
  for (const auto& q : sections) {
    double z1 = 0.0, z2 = 0.0;
    for (double& v : x) {
      const double in = v;
      const double y = q.b0 * in + z1;
      z1 = q.b1 * in - q.a1 * y + z2;
      z2 = q.b2 * in - q.a2 * y;
      v = y;
    }
  }
}

void check_order(int order, const std::string& key) {
  if (order < 1 || order > 12) bad(key, "order " + std::to_string(order) + ": expected 1..12");
}

std::string hz(double f) { return printf_string("%g Hz", f); }

}  // namespace

std::size_t butterworth_pad(double dt, double f_low_hz, double f_high_hz, int order) {
  const double fc = f_low_hz > 0.0 ? f_low_hz : f_high_hz;
  return static_cast<std::size_t>(std::ceil(1.5 * order / fc / dt));
}

std::vector<double> zero_phase_butterworth(const std::vector<double>& x, double dt, double f_low_hz,
                                           double f_high_hz, int order, Pads pads) {
  const std::string key = "bandpass";
  check_order(order, key);
  if (!(dt > 0.0)) bad(key, "dt must be > 0");
  const double nyquist = 0.5 / dt;
  if (!(f_low_hz >= 0.0) || !(f_high_hz >= 0.0)) bad(key, "corner frequencies must be >= 0");
  if (f_low_hz == 0.0 && f_high_hz == 0.0)
    bad(key, "no corner frequency: expected f_low or f_high > 0");
  if (f_high_hz >= nyquist) {
    bad(key, "f_high = " + hz(f_high_hz) + ": expected below the Nyquist frequency " + hz(nyquist));
  }
  if (f_low_hz >= nyquist) {
    bad(key, "f_low = " + hz(f_low_hz) + ": expected below the Nyquist frequency " + hz(nyquist));
  }
  if (f_low_hz > 0.0 && f_high_hz > 0.0 && !(f_low_hz < f_high_hz)) {
    bad(key,
        "f_low = " + hz(f_low_hz) + ", f_high = " + hz(f_high_hz) + ": expected f_low < f_high");
  }
  std::vector<Biquad> sections;
  if (f_low_hz > 0.0) sections = butterworth_sections(order, f_low_hz, dt, true);
  if (f_high_hz > 0.0) {
    const auto lp = butterworth_sections(order, f_high_hz, dt, false);
    sections.insert(sections.end(), lp.begin(), lp.end());
  }
  const std::size_t pad = butterworth_pad(dt, f_low_hz, f_high_hz, order);
  std::vector<double> y(x.size() + 2 * pad, 0.0);
  std::copy(x.begin(), x.end(), y.begin() + static_cast<std::ptrdiff_t>(pad));
  run_sections(y, sections);
  std::reverse(y.begin(), y.end());
  run_sections(y, sections);
  std::reverse(y.begin(), y.end());
  if (pads == Pads::kKeep) return y;
  return {y.begin() + static_cast<std::ptrdiff_t>(pad),
          y.begin() + static_cast<std::ptrdiff_t>(pad + x.size())};
}

Record baseline_correct(const Record& rec, int order, BaselineFit fit) {
  require_acceleration(rec, "baseline");
  if (order < 0 || order > 10)
    bad("baseline", "order " + std::to_string(order) + ": expected 0..10");
  if (fit == BaselineFit::kDisplacement && order < 2) {
    bad("baseline", "order " + std::to_string(order) + " fitted to displacement: expected 2..10");
  }
  const std::size_t n = rec.size();
  const int ncoef = fit == BaselineFit::kAcceleration ? order + 1 : order - 1;
  if (n <= static_cast<std::size_t>(ncoef)) {
    bad("baseline", "order " + std::to_string(order) + " needs more than " + std::to_string(ncoef) +
                        " samples, the record has " + std::to_string(n));
  }
  const double span = rec.duration();
  Record out = rec;
  const auto rows = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd a(rows, ncoef);
  Eigen::VectorXd y(rows);
  if (fit == BaselineFit::kAcceleration) {
    for (Eigen::Index i = 0; i < rows; ++i) {
      const double tau = 2.0 * rec.dt * static_cast<double>(i) / span - 1.0;  // [-1, 1]
      double p = 1.0;
      for (int j = 0; j < ncoef; ++j, p *= tau) a(i, j) = p;
      y(i) = rec.accel[static_cast<std::size_t>(i)];
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(y);
    const Eigen::VectorXd trend = a * c;
    for (Eigen::Index i = 0; i < rows; ++i) out.accel[static_cast<std::size_t>(i)] -= trend(i);
    out.meta.processing.push_back(printf_string(
        "baseline: order-%d polynomial fitted to the acceleration by least squares, removed",
        order));
    return out;
  }
  const auto d = integrate(rec).displacement;
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double tau = rec.dt * static_cast<double>(i) / span;  // [0, 1]
    double p = tau * tau;
    for (int j = 0; j < ncoef; ++j, p *= tau) a(i, j) = p;
    y(i) = d[static_cast<std::size_t>(i)];
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(y);
  for (std::size_t i = 0; i < n; ++i) {
    const double tau = rec.dt * static_cast<double>(i) / span;
    double corr = 0.0, p = 1.0;  // d2/dt2 of sum c_j tau^j, tau = t / span
    for (int j = 0; j < ncoef; ++j, p *= tau) {
      const double power = j + 2.0;
      corr += c(j) * power * (power - 1.0) * p;
    }
    out.accel[i] -= corr / (span * span);
  }
  out.meta.processing.push_back(printf_string(
      "baseline: order-%d polynomial (terms t^2..t^%d) fitted to the displacement by least "
      "squares, its second derivative removed from the acceleration",
      order, order));
  return out;
}

Record bandpass(const Record& rec, double f_low_hz, double f_high_hz, int order, Pads pads) {
  require_acceleration(rec, "bandpass");
  Record out = rec;
  out.accel = zero_phase_butterworth(rec.accel, rec.dt, f_low_hz, f_high_hz, order, pads);
  const double pad =
      rec.dt * static_cast<double>(butterworth_pad(rec.dt, f_low_hz, f_high_hz, order));
  std::string what = f_low_hz > 0.0 && f_high_hz > 0.0
                         ? printf_string("band-pass %g-%g Hz", f_low_hz, f_high_hz)
                     : f_low_hz > 0.0 ? printf_string("high-pass %g Hz", f_low_hz)
                                      : printf_string("low-pass %g Hz", f_high_hz);
  out.meta.processing.push_back(printf_string(
      "bandpass: zero-phase Butterworth %s, order %d each way (forward-backward), zero pads of "
      "%g s at each end %s",
      what.c_str(), order, pad,
      pads == Pads::kKeep ? "kept (the input's first sample is now at t = pad length)"
                          : "removed after filtering"));
  return out;
}

Record lowpass(const Record& rec, double f_hz, int order, Pads pads) {
  if (!(f_hz > 0.0)) bad("lowpass", "corner " + hz(f_hz) + ": expected > 0");
  return bandpass(rec, 0.0, f_hz, order, pads);
}

Record highpass(const Record& rec, double f_hz, int order, Pads pads) {
  if (!(f_hz > 0.0)) bad("highpass", "corner " + hz(f_hz) + ": expected > 0");
  return bandpass(rec, f_hz, 0.0, order, pads);
}

Record taper(const Record& rec, double fraction) {
  require_acceleration(rec, "taper");
  if (!(fraction > 0.0 && fraction <= 0.5)) {
    bad("taper", printf_string("fraction %g: expected 0 < fraction <= 0.5", fraction));
  }
  Record out = rec;
  const double span = rec.duration();
  const double len = fraction * span;
  if (len > 0.0) {
    for (std::size_t k = 0; k < out.size(); ++k) {
      const double t = rec.dt * static_cast<double>(k);
      const double s = std::min(t, span - t);
      if (s < len) out.accel[k] *= 0.5 * (1.0 - std::cos(std::numbers::pi * s / len));
    }
  }
  out.meta.processing.push_back(printf_string(
      "taper: cosine, %g %% of the duration (%g s) at each end", 100.0 * fraction, len));
  return out;
}

Record resample(const Record& rec, double new_dt) {
  require_acceleration(rec, "resample");
  if (!(new_dt > 0.0) || !std::isfinite(new_dt))
    bad("resample", printf_string("dt %g s: expected > 0", new_dt));
  const std::size_t n = rec.size();
  if (n < 3) bad("resample", "needs at least 3 samples");
  quiet_gsl();
  std::vector<double> y = rec.accel;
  std::string lp;
  if (new_dt > rec.dt) {
    const double fc = 0.8 * 0.5 / new_dt;
    y = zero_phase_butterworth(y, rec.dt, 0.0, fc, 8);
    lp = printf_string(" after a zero-phase Butterworth low-pass at %g Hz (order 8 each way)", fc);
  }
  std::vector<double> t(n);
  for (std::size_t k = 0; k < n; ++k) t[k] = rec.dt * static_cast<double>(k);
  std::unique_ptr<gsl_interp, decltype(&gsl_interp_free)> spline(
      gsl_interp_alloc(gsl_interp_cspline, n), &gsl_interp_free);
  std::unique_ptr<gsl_interp_accel, decltype(&gsl_interp_accel_free)> acc(gsl_interp_accel_alloc(),
                                                                          &gsl_interp_accel_free);
  if (!spline || !acc) throw RunError("resample: out of memory for the spline");
  int status = gsl_interp_init(spline.get(), t.data(), y.data(), n);
  if (status != GSL_SUCCESS)
    throw RunError(std::string("resample: spline failed: ") + gsl_strerror(status));
  const double span = rec.duration();
  const auto m = static_cast<std::size_t>(std::floor(span / new_dt * (1.0 + 1e-12))) + 1;
  Record out = rec;
  out.dt = new_dt;
  out.accel.resize(m);
  for (std::size_t j = 0; j < m; ++j) {
    const double x = std::min(new_dt * static_cast<double>(j), t.back());
    double v = 0.0;
    status = gsl_interp_eval_e(spline.get(), t.data(), y.data(), x, acc.get(), &v);
    if (status != GSL_SUCCESS)
      throw RunError(std::string("resample: spline failed: ") + gsl_strerror(status));
    out.accel[j] = v;
  }
  out.meta.processing.push_back(
      printf_string("resample: dt %g -> %g s (%zu -> %zu samples), natural cubic spline%s", rec.dt,
                    new_dt, n, m, lp.c_str()));
  return out;
}

Record scale(const Record& rec, double factor) {
  require_acceleration(rec, "scale");
  if (!std::isfinite(factor)) bad("scale", "factor must be finite");
  Record out = rec;
  for (double& a : out.accel) a *= factor;
  out.meta.processing.push_back(printf_string("scale: x %.10g", factor));
  return out;
}

Record scale_to_pga(const Record& rec, double pga_g) {
  require_acceleration(rec, "scale-pga");
  if (!(pga_g > 0.0) || !std::isfinite(pga_g))
    bad("scale-pga", printf_string("PGA %g g: expected > 0", pga_g));
  std::size_t at = 0;
  for (std::size_t k = 1; k < rec.size(); ++k) {
    if (std::abs(rec.accel[k]) > std::abs(rec.accel[at])) at = k;
  }
  const double peak = std::abs(rec.accel[at]);
  if (!(peak > 0.0)) bad("scale-pga", "the record is all zeros: no PGA to scale");
  const double target = pga_g * kStandardGravity;
  const double factor = target / peak;
  Record out = rec;
  for (double& a : out.accel) a *= factor;
  out.accel[at] = std::copysign(target, rec.accel[at]);  // exactly the target at the peak
  out.meta.processing.push_back(
      printf_string("scale-pga: x %.10g, PGA %g -> %g g", factor, peak / kStandardGravity, pga_g));
  return out;
}

Record trim_arias(const Record& rec, double from, double to) {
  if (!(from >= 0.0 && to <= 1.0 && from < to)) {
    bad("trim-arias", printf_string("fractions %g, %g: expected 0 <= from < to <= 1", from, to));
  }
  const auto c = arias_buildup(rec);
  const double total = c.back();
  if (!(total > 0.0)) bad("trim-arias", "the record is all zeros: no Arias intensity to trim by");
  auto first_reaching = [&](double level) {
    return static_cast<std::size_t>(std::lower_bound(c.begin(), c.end(), level) - c.begin());
  };
  const std::size_t i0 = from > 0.0 ? first_reaching(from * total) : 0;
  std::size_t i1 = std::min(first_reaching(to * total), c.size() - 1);
  if (i1 <= i0) i1 = std::min(i0 + 1, c.size() - 1);
  Record out = rec;
  out.accel.assign(rec.accel.begin() + static_cast<std::ptrdiff_t>(i0),
                   rec.accel.begin() + static_cast<std::ptrdiff_t>(i1 + 1));
  out.meta.processing.push_back(printf_string(
      "trim-arias: kept %g-%g %% of the Arias intensity, t = %g..%g s of the input (%zu of %zu "
      "samples), time restarts at 0",
      100.0 * from, 100.0 * to, rec.dt * static_cast<double>(i0), rec.dt * static_cast<double>(i1),
      out.size(), rec.size()));
  return out;
}

Record to_velocity(const Record& rec) {
  const auto in = integrate(rec);
  Record out = rec;
  out.accel = in.velocity;
  out.meta.quantity = Quantity::kVelocity;
  out.meta.processing.push_back(printf_string(
      "integrate: velocity by the trapezoidal rule from rest; final velocity %.6g m/s",
      in.final_velocity()));
  return out;
}

Record to_displacement(const Record& rec) {
  const auto in = integrate(rec);
  Record out = rec;
  out.accel = in.displacement;
  out.meta.quantity = Quantity::kDisplacement;
  out.meta.processing.push_back(printf_string(
      "integrate: displacement by the trapezoidal rule from rest; final velocity %.6g m/s, "
      "final displacement %.6g m",
      in.final_velocity(), in.final_displacement()));
  return out;
}

ProcessingStep parse_step(std::string_view spec) {
  ProcessingStep step;
  step.spec = std::string(spec);
  const std::string key = "step '" + step.spec + "'";
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= spec.size(); ++i) {
    if (i == spec.size() || spec[i] == ':') {
      parts.emplace_back(spec.substr(start, i - start));
      start = i + 1;
    }
  }
  const std::string name = parts.front();
  const std::size_t nargs = parts.size() - 1;
  auto number = [&](std::size_t i, const char* usage) {
    const std::string& s = parts[i];
    double v = 0.0;
    const char* b = s.data();
    if (!s.empty() && s.front() == '+') ++b;
    auto [p, ec] = std::from_chars(b, s.data() + s.size(), v);
    if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) {
      bad(key, "'" + s + "' is not a number: expected " + usage);
    }
    return v;
  };
  auto arity = [&](std::size_t lo, std::size_t hi, const char* usage) {
    if (nargs < lo || nargs > hi) bad(key, std::string("expected ") + usage);
  };
  auto order_at = [&](std::size_t i, const char* usage) {
    const double v = number(i, usage);
    if (v != std::floor(v) || v < 1 || v > 12)
      bad(key, "order '" + parts[i] + "': expected an integer 1..12");
    return v;
  };
  using Kind = ProcessingStep::Kind;
  if (name == "baseline") {
    const char* usage = "baseline:ORDER[:acc|disp], ORDER an integer 0..10";
    arity(1, 2, usage);
    const double order = number(1, usage);
    if (order != std::floor(order) || order < 0 || order > 10)
      bad(key, std::string("expected ") + usage);
    step.kind = Kind::kBaseline;
    step.values = {order};
    if (nargs == 2) {
      if (parts[2] == "acc")
        step.fit = BaselineFit::kAcceleration;
      else if (parts[2] == "disp")
        step.fit = BaselineFit::kDisplacement;
      else
        bad(key, "'" + parts[2] + "': expected acc or disp");
      if (step.fit == BaselineFit::kDisplacement && order < 2)
        bad(key, "a displacement fit needs ORDER >= 2");
    }
  } else if (name == "bandpass" || name == "lowpass" || name == "highpass") {
    // An optional last field "keep" keeps the zero pads.
    std::size_t n = nargs;
    if (n >= 2 && parts.back() == "keep") {
      step.pads = Pads::kKeep;
      --n;
    }
    if (name == "bandpass") {
      const char* usage = "bandpass:F_LOW:F_HIGH[:ORDER[:keep]] with 0 < F_LOW < F_HIGH [Hz]";
      if (n < 2 || n > 3) bad(key, std::string("expected ") + usage);
      step.kind = Kind::kBandpass;
      step.values = {number(1, usage), number(2, usage), n == 3 ? order_at(3, usage) : 4.0};
      if (!(step.values[0] > 0.0 && step.values[0] < step.values[1])) {
        bad(key, std::string("expected ") + usage);
      }
    } else {
      const char* usage = name == "lowpass" ? "lowpass:F[:ORDER[:keep]], F > 0 [Hz]"
                                            : "highpass:F[:ORDER[:keep]], F > 0 [Hz]";
      if (n < 1 || n > 2) bad(key, std::string("expected ") + usage);
      step.kind = name == "lowpass" ? Kind::kLowpass : Kind::kHighpass;
      step.values = {number(1, usage), n == 2 ? order_at(2, usage) : 4.0};
      if (!(step.values[0] > 0.0)) bad(key, std::string("expected ") + usage);
    }
  } else if (name == "taper") {
    const char* usage = "taper:FRACTION with 0 < FRACTION <= 0.5";
    arity(1, 1, usage);
    step.kind = Kind::kTaper;
    step.values = {number(1, usage)};
    if (!(step.values[0] > 0.0 && step.values[0] <= 0.5))
      bad(key, std::string("expected ") + usage);
  } else if (name == "resample") {
    const char* usage = "resample:DT with DT > 0 [s]";
    arity(1, 1, usage);
    step.kind = Kind::kResample;
    step.values = {number(1, usage)};
    if (!(step.values[0] > 0.0)) bad(key, std::string("expected ") + usage);
  } else if (name == "scale") {
    const char* usage = "scale:FACTOR";
    arity(1, 1, usage);
    step.kind = Kind::kScale;
    step.values = {number(1, usage)};
  } else if (name == "scale-pga") {
    const char* usage = "scale-pga:PGA with PGA > 0 [g]";
    arity(1, 1, usage);
    step.kind = Kind::kScalePga;
    step.values = {number(1, usage)};
    if (!(step.values[0] > 0.0)) bad(key, std::string("expected ") + usage);
  } else if (name == "trim-arias") {
    const char* usage = "trim-arias:FROM:TO with 0 <= FROM < TO <= 1";
    arity(2, 2, usage);
    step.kind = Kind::kTrimArias;
    step.values = {number(1, usage), number(2, usage)};
    if (!(step.values[0] >= 0.0 && step.values[0] < step.values[1] && step.values[1] <= 1.0)) {
      bad(key, std::string("expected ") + usage);
    }
  } else {
    bad(key, "unknown step '" + name +
                 "': expected baseline, bandpass, lowpass, highpass, taper, resample, scale, "
                 "scale-pga or trim-arias");
  }
  return step;
}

std::vector<ProcessingStep> parse_pipeline(const std::vector<std::string>& specs) {
  std::vector<ProcessingStep> out;
  out.reserve(specs.size());
  for (const auto& s : specs) out.push_back(parse_step(s));
  return out;
}

Record apply_step(const Record& rec, const ProcessingStep& step) {
  using Kind = ProcessingStep::Kind;
  const auto& v = step.values;
  switch (step.kind) {
    case Kind::kBaseline:
      return baseline_correct(rec, static_cast<int>(v[0]), step.fit);
    case Kind::kBandpass:
      return bandpass(rec, v[0], v[1], static_cast<int>(v[2]), step.pads);
    case Kind::kLowpass:
      return lowpass(rec, v[0], static_cast<int>(v[1]), step.pads);
    case Kind::kHighpass:
      return highpass(rec, v[0], static_cast<int>(v[1]), step.pads);
    case Kind::kTaper:
      return taper(rec, v[0]);
    case Kind::kResample:
      return resample(rec, v[0]);
    case Kind::kScale:
      return scale(rec, v[0]);
    case Kind::kScalePga:
      return scale_to_pga(rec, v[0]);
    case Kind::kTrimArias:
      return trim_arias(rec, v[0], v[1]);
  }
  bad("step '" + step.spec + "'", "unknown step");
}

Record apply_pipeline(const Record& rec, const std::vector<ProcessingStep>& steps) {
  Record out = rec;
  for (const auto& s : steps) out = apply_step(out, s);
  return out;
}

}  // namespace embank::seismic
