#pragma once
// Drucker-Prager plasticity, tension positive (formulation (17)-(20)):
//   yield      f = sqrt(J2) + alpha I1 - kappa
//   potential  g = sqrt(J2) + beta I1      (beta from the dilatancy angle psi; beta = alpha is associated)
// with alpha, kappa, beta from c, phi, psi by one of the fits of validation.md item 6, and
// an exact closed-form return map onto the cone (and its apex), templated on the scalar
// type so that it can be differentiated (Ceres Jets) at the single-point level.

#include <cmath>

namespace embank::solver {

enum class DpFit { kPlaneStrain, kOuter, kInner };

struct DruckerPragerParameters {
  double alpha = 0.0;  ///< friction coefficient of the yield function
  double kappa = 0.0;  ///< [Pa] cohesion term
  double beta = 0.0;   ///< dilatancy coefficient of the plastic potential
};

/// alpha, kappa (from c [Pa], phi [deg]) and beta (from psi [deg], 0 <= psi <= phi) for a fit:
///  outer (compression) cone  alpha = 2 sin phi / (sqrt3 (3 - sin phi)), kappa = 6 c cos phi / (sqrt3 (3 - sin phi))
///  inner (extension) cone    alpha = 2 sin phi / (sqrt3 (3 + sin phi)), kappa = 6 c cos phi / (sqrt3 (3 + sin phi))
///  plane strain              beta  = tan psi / sqrt(9 + 12 tan^2 psi),
///                            alpha = sin phi / (3 (sqrt(1 - 3 beta^2) + beta sin phi)),
///                            kappa = c cos phi (1 - 3 alpha beta) / sqrt(1 - 3 beta^2)
/// The plane-strain match makes the DP limit equal Mohr-Coulomb's in plane-strain plastic
/// flow for the given dilatancy; it reduces to tan phi / sqrt(9 + 12 tan^2 phi) (associated)
/// and sin phi / 3, c cos phi (psi = 0). For the cones beta uses the same formula with psi.
DruckerPragerParameters drucker_prager_fit(double c, double phi_deg, double psi_deg, DpFit fit);

/// In-plane stress plus the out-of-plane normal component (plane strain), tension positive.
template <typename T>
struct Stress4 {
  T xx{}, yy{}, xy{}, zz{};
};

template <typename T>
struct DpReturn {
  Stress4<T> stress;   ///< on or inside the yield surface
  T dlambda{};         ///< plastic multiplier (0 if elastic)
  bool plastic = false;
  bool apex = false;   ///< returned to the apex (tensile failure)
};

/// Elastic predictor / plastic corrector for linear DP with bulk modulus k and shear modulus
/// g. Cone return: dlambda = f_trial / (g + 9 k alpha beta), s = s_trial (1 - g dlambda /
/// sqrt(J2_trial)), I1 = I1_trial - 9 k beta dlambda. When that would overshoot the axis
/// (g dlambda > sqrt(J2_trial)) the stress returns to the apex I1 = kappa / alpha (only
/// for alpha > 0: with phi = 0 the cone is a cylinder and has no apex).
template <typename T>
DpReturn<T> dp_return_map(const Stress4<T>& trial, double k, double g, const DruckerPragerParameters& p) {
  using std::sqrt;
  DpReturn<T> r;
  const T i1 = trial.xx + trial.yy + trial.zz;
  const T mean = i1 / 3.0;
  const T sxx = trial.xx - mean, syy = trial.yy - mean, szz = trial.zz - mean, sxy = trial.xy;
  const T j2 = 0.5 * (sxx * sxx + syy * syy + szz * szz) + sxy * sxy;
  const T q = sqrt(j2 + 1e-300);
  const T f = q + p.alpha * i1 - p.kappa;
  if (!(f > 0.0)) {
    r.stress = trial;
    return r;
  }
  r.plastic = true;
  const T dl = f / (g + 9.0 * k * p.alpha * p.beta);
  if (p.alpha > 0.0 && g * dl >= q) {
    // Apex: the deviator vanishes, I1 = kappa / alpha.
    const T m = p.kappa / (3.0 * p.alpha);
    r.stress = Stress4<T>{m, m, T(0.0), m};
    r.apex = true;
    // Multiplier of the volumetric part, for the dissipation bookkeeping.
    r.dlambda = (i1 - p.kappa / p.alpha) / (9.0 * k * (p.beta > 0.0 ? p.beta : 1.0));
    return r;
  }
  const T scale = 1.0 - g * dl / q;
  const T m = (i1 - 9.0 * k * p.beta * dl) / 3.0;
  r.stress = Stress4<T>{m + scale * sxx, m + scale * syy, scale * sxy, m + scale * szz};
  r.dlambda = dl;
  return r;
}

/// f of a stress state, for checks.
template <typename T>
T dp_yield_function(const Stress4<T>& s, const DruckerPragerParameters& p) {
  using std::sqrt;
  const T i1 = s.xx + s.yy + s.zz;
  const T mean = i1 / 3.0;
  const T sxx = s.xx - mean, syy = s.yy - mean, szz = s.zz - mean;
  const T j2 = 0.5 * (sxx * sxx + syy * syy + szz * szz) + s.xy * s.xy;
  return sqrt(j2) + p.alpha * i1 - p.kappa;
}

}  // namespace embank::solver
