// Decoupled and coupled flexible sliding blocks (Rathje and Bray 1999, 2000) with the
// conventions of USGS SLAMMER v1.1 (slammer/analysis/Decoupled.java, Coupled.java and
// DeCoupledCommon.java): first shear-beam mode, Newmark beta = 1/4, gamma = 1/2, radiation
// damping of the base added to the user's damping, equivalent-linear iteration on the
// effective shear strain. The SLAMMER v1.1 results this reproduces (to the 5 decimals they
// were published with) are listed in seismic/tests/data/screening/slammer_v1_1_reference.csv.

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/newmark.h"
#include "sliding_ky.h"

namespace embank::seismic {
namespace {

using std::numbers::pi;

// First mode of a uniform shear beam of height H and density rho (per unit area), mode
// shape cos(pi z / 2H): modal participation L = 2 rho H / pi, modal mass M = rho H / 2,
// total mass M_tot = rho H (Rathje and Bray 2000; SLAMMER: L = -2 rho H / pi cos(pi)).
// Only their ratios enter, so rho cancels.
constexpr double kLOverM = 4.0 / pi;              // L / M
constexpr double kLOverMtot = 2.0 / pi;           // L / M_tot
constexpr double kL2OverMMtot = 8.0 / (pi * pi);  // L^2 / (M M_tot)
// Newmark average acceleration, as SLAMMER.
constexpr double kBeta = 0.25;
constexpr double kGamma = 0.5;
// SLAMMER's peak strain of the first mode is 1.57 max|u| / H (1.57 for pi/2).
constexpr double kModeStrainFactor = 1.57;

std::string num(double x) { return std::to_string(x); }

void check_slope(const FlexibleSlope& s) {
  auto positive = [](double x, const char* key, const char* what) {
    if (!(x > 0.0) || !std::isfinite(x)) {
      throw InputError("", 0, key, std::string("expected ") + what + " > 0, got " + num(x));
    }
  };
  positive(s.height_m, "height", "a height [m]");
  positive(s.vs_slope_mps, "vs_slope", "a shear-wave velocity of the slope [m/s]");
  positive(s.vs_base_mps, "vs_base", "a shear-wave velocity of the base [m/s]");
  if (!std::isfinite(s.damping))
    throw InputError("", 0, "damping", "expected a finite damping ratio");
  const double total = s.damping + radiation_damping(s.vs_base_mps, s.vs_slope_mps);
  if (total < 0.0 || total >= 1.0) {
    throw InputError("", 0, "damping",
                     "the damping ratio " + num(s.damping) + " plus the radiation damping " +
                         num(total - s.damping) + " gives " + num(total) +
                         ": expected a total in [0, 1)");
  }
  if (s.model == SoilModel::kEquivalentLinear) {
    if (!(s.ref_strain > 0.0) || !std::isfinite(s.ref_strain)) {
      throw InputError("", 0, "ref_strain",
                       "expected a reference shear strain > 0 (a ratio: 0.001 = 0.1 %), got " +
                           num(s.ref_strain));
    }
  }
}

void check_options(const FlexibleOptions& o) {
  detail::check_gravity(o.gravity_mps2);
  if (!std::isfinite(o.scale)) throw InputError("", 0, "scale", "expected a finite scale factor");
  if (!(o.effective_strain_ratio > 0.0) || o.effective_strain_ratio > 1.0) {
    throw InputError("", 0, "effective_strain_ratio", "expected a ratio in (0, 1]");
  }
  if (!(o.tolerance_pct > 0.0)) throw InputError("", 0, "tolerance_pct", "expected > 0");
  if (o.max_iterations < 1) throw InputError("", 0, "max_iterations", "expected >= 1");
}

/// Constants of SLAMMER's incremental Newmark step for the modal equation
/// d1 u'' + 2 xi w u' + w^2 u = -(L/M) p, d1 = 1 at rest (and in the decoupled response),
/// 1 - L^2/(M M_tot) while the coupled block slides.
struct ModalStep {
  double w, xi, dt, d1;
  double khat, a, b;
  ModalStep(double w_, double xi_, double dt_, double d1_) : w(w_), xi(xi_), dt(dt_), d1(d1_) {
    khat = w * w + 2.0 * xi * w * kGamma / (kBeta * dt) + d1 / (kBeta * dt * dt);
    a = d1 / (kBeta * dt) + 2.0 * xi * w * kGamma / kBeta;
    b = d1 / (2.0 * kBeta) + dt * 2.0 * xi * w * (kGamma / (2.0 * kBeta) - 1.0);
  }
};

struct ModalState {
  double u = 0.0, v = 0.0, acc = 0.0;  // modal displacement, velocity, acceleration
};

/// One step from `prev` under the load going from p1 to p2 [m/s2]. The first step of a
/// record starts from rest (SLAMMER j == 1). The acceleration comes from equilibrium at the
/// end of the step (Coupled.solvu) or from the Newmark increment (decoupled d_response).
ModalState modal_step(const ModalStep& k, const ModalState& prev, double p1, double p2, bool first,
                      bool acc_from_equilibrium) {
  ModalState next;
  if (first) {
    const double du = -kLOverM * (p2 - p1) / k.khat;
    next.u = du;
    next.v = kGamma / (kBeta * k.dt) * du;
    next.acc = (-kLOverM * p2 - 2.0 * k.xi * k.w * next.v - k.w * k.w * next.u) / k.d1;
    return next;
  }
  const double dp = -kLOverM * (p2 - p1) + k.a * prev.v + k.b * prev.acc;
  const double du = dp / k.khat;
  const double dv = kGamma / (kBeta * k.dt) * du - kGamma / kBeta * prev.v +
                    k.dt * (1.0 - kGamma / (2.0 * kBeta)) * prev.acc;
  next.u = prev.u + du;
  next.v = prev.v + dv;
  if (acc_from_equilibrium) {
    next.acc = (-kLOverM * p2 - 2.0 * k.xi * k.w * next.v - k.w * k.w * next.u) / k.d1;
  } else {
    const double dacc =
        1.0 / (kBeta * k.dt * k.dt) * du - 1.0 / (kBeta * k.dt) * prev.v - 0.5 / kBeta * prev.acc;
    next.acc = prev.acc + dacc;
  }
  return next;
}

double circular_frequency(double height_m, double vs_mps) { return pi * vs_mps / (2.0 * height_m); }

/// Masing damping ratio of the hyperbolic curve at x = gamma / gamma_ref (a ratio, not %).
double masing_damping(double x) {
  if (!(x > 0.0)) return 0.0;
  // 4 (x - ln(1 + x)) / (x^2 / (1 + x)) - 2, with x - ln(1+x) by its series when x is
  // small (the difference cancels to x^2/2 there).
  double x_minus_log;
  if (x < 1e-4) {
    x_minus_log = x * x * (0.5 - x / 3.0 + x * x / 4.0);
  } else {
    x_minus_log = x - std::log1p(x);
  }
  return (4.0 * x_minus_log * (1.0 + x) / (x * x) - 2.0) / pi;
}

/// Coupled sliding for one polarity (SLAMMER Coupled.java main loop, c_slideacc,
/// c_slidingcheck and slidestop), on the base excitation b = -scale * accel. Returns the
/// final displacement [m].
double coupled_sliding(std::span<const double> accel, double dt, double scale,
                       const YieldAcceleration& ky, const ShearBeamState& beam, double height_m,
                       double g) {
  const double w = circular_frequency(height_m, beam.vs_mps);
  const double xi = beam.damping;
  const ModalStep rest(w, xi, dt, 1.0);
  const ModalStep slipping(w, xi, dt, 1.0 - kL2OverMMtot);
  detail::KyTracker t(ky, g);
  const bool table = !ky.is_constant();
  auto base = [&](std::size_t j) { return -scale * accel[j]; };

  ModalState cur;                       // modal state at the end of the step
  double s = 0.0, sd = 0.0, sdd = 0.0;  // sliding displacement, velocity, acceleration
  bool sliding = false;
  for (std::size_t j = 0; j < accel.size(); ++j) {
    const ModalState prev = cur;
    const double s1 = s, sd1 = sd, sdd1 = sdd;
    const double kyg = t.value();
    // Load on the beam: the base acceleration at rest, the yield acceleration of the
    // sliding interface (-ky g on a horizontal base) while sliding.
    double p1, p2;
    if (j == 0) {
      p1 = 0.0;
      p2 = base(0);
    } else if (!sliding) {
      p1 = base(j - 1);
      p2 = base(j);
    } else {
      p1 = -kyg;
      p2 = -kyg;
    }
    cur = modal_step(sliding ? slipping : rest, prev, p1, p2, j == 0, true);
    if (sliding) sdd = -base(j) - kyg - kLOverMtot * cur.acc;
    // Base shear per unit mass; the block slides when it exceeds ky g (normal force g).
    const double base_force = -base(j) - kLOverMtot * cur.acc;
    if (sliding) {
      sd = sd1 + 0.5 * dt * (sdd + sdd1);
      s = s1 + 0.5 * dt * (sd + sd1);
    }
    if (!sliding) {
      if (base_force > kyg) sliding = true;
    } else if (sd <= 0.0) {
      // End of sliding inside the step (SLAMMER slidestop): at the fraction dd where the
      // sliding velocity of the full-step solution vanishes, then at rest for the rest.
      const double dd = -sd1 / (sd - sd1);
      if (dd != 0.0) {
        const ModalState at_stop = cur;  // the full sliding step, as SLAMMER re-solves it
        const double ddt = dd * dt;
        const double b_stop = base(j - 1) + dd * (base(j) - base(j - 1));
        sdd = -b_stop - kyg - kLOverMtot * at_stop.acc;
        sd = sd1 + 0.5 * ddt * (sdd + sdd1);
        s = s1 + 0.5 * ddt * (sd1 + sd);
        // Rest of the step without sliding, acceleration form of Newmark from at_stop.
        const double rdt = (1.0 - dd) * dt;
        const double q1 = -kyg, q2 = base(j);
        const double khat = 1.0 + 2.0 * xi * w * kGamma * rdt + w * w * kBeta * rdt * rdt;
        const double a = (1.0 - kL2OverMMtot) + 2.0 * xi * w * rdt * (kGamma - 1.0) +
                         w * w * rdt * rdt * (kBeta - 0.5);
        const double b = w * w * rdt;
        ModalState after;
        after.acc = (-kLOverM * (q2 - q1) + a * at_stop.acc - b * at_stop.v) / khat;
        after.v = at_stop.v + (1.0 - kGamma) * rdt * at_stop.acc + kGamma * rdt * after.acc;
        after.u = at_stop.u + at_stop.v * rdt + (0.5 - kBeta) * rdt * rdt * at_stop.acc +
                  kBeta * rdt * rdt * after.acc;
        cur = after;
      }
      sliding = false;
      sd = 0.0;
      sdd = 0.0;
    }
    if (table) t.update(std::abs(s));
  }
  return std::abs(s);
}

}  // namespace

double radiation_damping(double vs_base_mps, double vs_slope_mps) {
  return std::min(0.2, 0.55016 * std::pow(vs_base_mps / vs_slope_mps, -0.9904));
}

double hyperbolic_modulus_ratio(double strain, double ref_strain) {
  return 1.0 / (1.0 + std::abs(strain) / ref_strain);
}

double hyperbolic_soil_damping(double strain, double ref_strain) {
  const double x = std::abs(strain) / ref_strain;
  return 0.62 * std::pow(hyperbolic_modulus_ratio(strain, ref_strain), 0.1) * masing_damping(x) +
         0.01;
}

std::vector<double> equivalent_acceleration(std::span<const double> accel_mps2, double dt_s,
                                            double height_m, double vs_mps, double damping,
                                            double scale, double* peak_u) {
  detail::check_series(accel_mps2, dt_s);
  const ModalStep k(circular_frequency(height_m, vs_mps), damping, dt_s, 1.0);
  std::vector<double> hea(accel_mps2.size());
  ModalState st;
  double umax = 0.0;
  double p_prev = 0.0;
  for (std::size_t j = 0; j < accel_mps2.size(); ++j) {
    const double p = scale * accel_mps2[j];
    st = modal_step(k, st, p_prev, p, j == 0, false);
    hea[j] = p + kLOverMtot * st.acc;
    umax = std::max(umax, std::abs(st.u));
    p_prev = p;
  }
  if (peak_u) *peak_u = umax;
  return hea;
}

double decoupled_sliding(std::span<const double> hea, double dt, const YieldAcceleration& ky,
                         double gravity_mps2) {
  detail::check_series(hea, dt);
  detail::check_gravity(gravity_mps2);
  detail::KyTracker t(ky, gravity_mps2);
  const bool table = !ky.is_constant();
  double s = 0.0;  // sliding displacement [m]
  double v = 0.0;  // relative (downslope) velocity [m/s]
  bool sliding = false;
  for (std::size_t j = 0; j < hea.size(); ++j) {
    const double kyg = t.value();
    if (j > 0 && sliding) {
      // Exact for HEA linear over the step: relative acceleration (h_{j-1} - ky g) + delta t/dt.
      const double rel = hea[j - 1] - kyg;
      const double delta = hea[j] - hea[j - 1];
      const double v_new = v + rel * dt + 0.5 * delta * dt;
      const double s_new = s + v * dt + 0.5 * rel * dt * dt + delta * dt * dt / 6.0;
      if (v_new <= 0.0) {  // stops within the step: SLAMMER keeps the previous displacement
        sliding = false;
        v = 0.0;
      } else {
        v = v_new;
        s = s_new;
      }
    } else if (!sliding && hea[j] > kyg) {
      sliding = true;
      v = 0.0;
    }
    if (table) t.update(s);
  }
  return s;
}

ShearBeamState shear_beam_state(std::span<const double> accel_mps2, double dt_s,
                                const FlexibleSlope& slope, const FlexibleOptions& opt) {
  detail::check_series(accel_mps2, dt_s);
  check_slope(slope);
  check_options(opt);
  ShearBeamState st;
  st.vs_mps = slope.vs_slope_mps;
  st.radiation_damping = radiation_damping(slope.vs_base_mps, slope.vs_slope_mps);
  st.damping = slope.damping + st.radiation_damping;
  if (slope.model == SoilModel::kLinearElastic) return st;

  // SLAMMER eq() / eq_property(): respond with the current properties, take the effective
  // strain of the peak modal displacement, move Vs to the hyperbolic G/Gmax of that strain
  // and the damping to radiation (at the new Vs) + strain-compatible soil damping; stop
  // when both G and the soil damping changed by at most tolerance_pct. The soil damping
  // of the previous iteration is undefined at the first one, which therefore never stops.
  double prev_soil = std::numeric_limits<double>::quiet_NaN();
  for (int it = 1;; ++it) {
    double umax = 0.0;
    equivalent_acceleration(accel_mps2, dt_s, slope.height_m, st.vs_mps, st.damping, opt.scale,
                            &umax);
    const double strain = opt.effective_strain_ratio * kModeStrainFactor * umax / slope.height_m;
    const double g_ratio = hyperbolic_modulus_ratio(strain, slope.ref_strain);
    const double vs_new = slope.vs_slope_mps * std::sqrt(g_ratio);
    const double radiation = radiation_damping(slope.vs_base_mps, vs_new);
    const double soil = hyperbolic_soil_damping(strain, slope.ref_strain);
    const double dg_pct =
        std::abs((st.vs_mps * st.vs_mps - vs_new * vs_new) / (st.vs_mps * st.vs_mps)) * 100.0;
    const double dd_pct = std::isnan(prev_soil) ? std::numeric_limits<double>::infinity()
                                                : std::abs((prev_soil - soil) / prev_soil) * 100.0;
    st.vs_mps = vs_new;
    st.radiation_damping = radiation;
    st.damping = radiation + soil;
    st.effective_strain = strain;
    st.iterations = it;
    prev_soil = soil;
    if (!(dg_pct > opt.tolerance_pct) && !(dd_pct > opt.tolerance_pct)) break;
    if (it >= opt.max_iterations) {
      throw RunError("equivalent-linear iteration did not converge in " +
                     std::to_string(opt.max_iterations) + " iterations (last change of G " +
                     num(dg_pct) + " %, of damping " + num(dd_pct) + " %)");
    }
  }
  return st;
}

FlexibleResult decoupled_block(std::span<const double> accel_mps2, double dt_s,
                               const YieldAcceleration& ky, const FlexibleSlope& slope,
                               const FlexibleOptions& opt) {
  FlexibleResult r;
  r.beam = shear_beam_state(accel_mps2, dt_s, slope, opt);
  const auto hea = equivalent_acceleration(accel_mps2, dt_s, slope.height_m, r.beam.vs_mps,
                                           r.beam.damping, opt.scale);
  double peak = 0.0;
  for (double h : hea) peak = std::max(peak, std::abs(h));
  r.kmax_g = peak / opt.gravity_mps2;
  r.displacement.normal_m = decoupled_sliding(hea, dt_s, ky, opt.gravity_mps2);
  // The response is linear in the record: the inverse polarity is -HEA.
  std::vector<double> neg(hea.size());
  std::transform(hea.begin(), hea.end(), neg.begin(), [](double h) { return -h; });
  r.displacement.inverse_m = decoupled_sliding(neg, dt_s, ky, opt.gravity_mps2);
  return r;
}

FlexibleResult coupled_block(std::span<const double> accel_mps2, double dt_s,
                             const YieldAcceleration& ky, const FlexibleSlope& slope,
                             const FlexibleOptions& opt) {
  FlexibleResult r;
  r.beam = shear_beam_state(accel_mps2, dt_s, slope, opt);
  const auto hea = equivalent_acceleration(accel_mps2, dt_s, slope.height_m, r.beam.vs_mps,
                                           r.beam.damping, opt.scale);
  double peak = 0.0;
  for (double h : hea) peak = std::max(peak, std::abs(h));
  r.kmax_g = peak / opt.gravity_mps2;
  r.displacement.normal_m =
      coupled_sliding(accel_mps2, dt_s, opt.scale, ky, r.beam, slope.height_m, opt.gravity_mps2);
  r.displacement.inverse_m =
      coupled_sliding(accel_mps2, dt_s, -opt.scale, ky, r.beam, slope.height_m, opt.gravity_mps2);
  return r;
}

}  // namespace embank::seismic
