#pragma once
// Newmark-family sliding-block screening analyses, with the conventions of USGS SLAMMER v1.1
// (Jibson, Rathje, Jibson and Lee 2013, USGS Techniques and Methods 12-B1; Java source
// slammer/analysis/{RigidBlock,Decoupled,Coupled,DeCoupledCommon}.java):
//
//  - rigid block (Newmark 1965): one-directional (downslope) sliding, trapezoidal integration
//    of the relative acceleration and velocity;
//  - decoupled and coupled flexible blocks (Rathje and Bray 1999, 2000): the sliding mass as
//    the first mode of a shear beam on an elastic base, linear elastic or equivalent linear.
//
// Units: SI throughout (m, s, m/s2); yield accelerations in g (multiplied by `gravity_mps2`,
// 9.80665 like SLAMMER unless a caller asks for another value). Polarity: "normal" applies
// the record as given, "inverse" applies it times -1; for all three methods the normal
// polarity slides when the (equivalent) acceleration of the record as given exceeds ky,
// as SLAMMER v1.1's published results label them. See docs/seismic-screening.md.

#include <span>
#include <vector>

#include "embank/seismic/record.h"

namespace embank::seismic {

/// Yield (critical) acceleration of the sliding mass [g], constant or a function of the
/// displacement it has accumulated. Invalid input throws InputError (key "ky").
class YieldAcceleration {
 public:
  struct Point {
    double displacement_m;  ///< accumulated sliding displacement [m], >= 0
    double ky_g;            ///< yield acceleration at that displacement [g], > 0
  };

  /// Constant ky [g], > 0.
  explicit YieldAcceleration(double ky_g);

  /// ky piecewise linear in displacement through `points`, as SLAMMER's RigidBlock.java
  /// interpolates its displacement/ky table: the first point is at displacement 0,
  /// displacements never decrease, a repeated displacement is a step (the later ky holds
  /// beyond it), and ky is constant beyond the last point.
  explicit YieldAcceleration(std::vector<Point> points);

  /// ky [g] at an accumulated displacement [m].
  double at(double displacement_m) const;
  /// ky [g] before any sliding.
  double initial() const { return points_.front().ky_g; }
  bool is_constant() const { return points_.size() == 1; }
  const std::vector<Point>& points() const { return points_; }

 private:
  std::vector<Point> points_;
};

/// Displacement and yield acceleration of the two polarities of one analysis [m].
struct PolarityDisplacements {
  double normal_m = 0.0;   ///< the record as given
  double inverse_m = 0.0;  ///< the record times -1
};

struct RigidBlockOptions {
  double gravity_mps2 = kStandardGravity;  ///< converts ky [g] to m/s2
  double scale = 1.0;  ///< multiplies the record; a negative factor is the inverse polarity
};

/// Newmark (1965) rigid sliding block exactly as SLAMMER v1.1 RigidBlock.SlammerRigorous
/// (without its dual-slope option): with a = scale * accel and t = ky g, at each sample
/// the relative acceleration is y = a - t while sliding or once a > t (0 otherwise); the
/// relative velocity v and the displacement u are integrated by the trapezoidal rule,
/// v_k = v_{k-1} + dt/2 (y_k + y_{k-1}), u_k = u_{k-1} + dt/2 (v_k + v_{k-1}), and sliding
/// stops (v = y = 0) when v <= 0: the block only moves downslope. ky is updated from the
/// displacement after each sample. SLAMMER skips samples that are exactly 0 in the normal
/// polarity (RigidBlock.java, `a == 0.0 && mult > 0.0`); embank integrates every sample,
/// which is what the closed forms of a pulse followed by rest require.
/// Returns the final displacement [m], >= 0. accel [m/s2], dt > 0 [s].
double rigid_block_displacement(std::span<const double> accel_mps2, double dt_s,
                                const YieldAcceleration& ky, const RigidBlockOptions& opt = {});

/// The same, returning the displacement after every sample [m] (size of accel).
std::vector<double> rigid_block_history(std::span<const double> accel_mps2, double dt_s,
                                        const YieldAcceleration& ky,
                                        const RigidBlockOptions& opt = {});

/// Both polarities: normal with `opt.scale`, inverse with `-opt.scale`.
PolarityDisplacements rigid_block(std::span<const double> accel_mps2, double dt_s,
                                  const YieldAcceleration& ky, const RigidBlockOptions& opt = {});

// ---------------------------------------------------------------------------------------
// Flexible sliding blocks (Rathje and Bray 1999, 2000; SLAMMER v1.1 Decoupled.java,
// Coupled.java, DeCoupledCommon.java).

enum class SoilModel {
  kLinearElastic,     ///< Vs and damping fixed
  kEquivalentLinear,  ///< Vs and damping iterated on the effective shear strain
};

/// The sliding mass: a uniform shear beam of height H on an elastic base.
struct FlexibleSlope {
  double height_m = 0.0;      ///< H [m], > 0
  double vs_slope_mps = 0.0;  ///< small-strain shear-wave velocity of the sliding mass [m/s]
  double vs_base_mps = 0.0;   ///< shear-wave velocity of the base [m/s]
  /// The user's damping ratio. It is ADDED to the radiation damping of the base
  /// (radiation_damping()), as SLAMMER does, so a negative value lowers the total. Linear
  /// elastic: used throughout. Equivalent linear: used for the first iteration only; the
  /// iterations replace it by the strain-compatible soil damping (SLAMMER eq_property).
  double damping = 0.0;
  SoilModel model = SoilModel::kLinearElastic;
  /// Reference shear strain of the hyperbolic G/Gmax curve as a ratio (0.001 = 0.1 %;
  /// SLAMMER's input field is in percent). Equivalent linear only, > 0.
  double ref_strain = 0.0;
};

struct FlexibleOptions {
  double gravity_mps2 = kStandardGravity;  ///< converts ky and kmax between g and m/s2
  double scale = 1.0;  ///< multiplies the record (normal); the inverse polarity uses -scale
  /// Effective shear strain as a fraction of the peak strain of the first mode,
  /// gamma_eff = ratio * 1.57 * max|u| / H (SLAMMER: 0.65, with 1.57 for pi/2).
  double effective_strain_ratio = 0.65;
  /// Equivalent linear: iterate until G and the soil damping both change by at most this
  /// much between iterations [%] (SLAMMER: 5).
  double tolerance_pct = 5.0;
  /// Equivalent linear: a RunError after this many iterations without convergence.
  int max_iterations = 100;
};

/// Properties of the shear beam for the final response.
struct ShearBeamState {
  double vs_mps = 0.0;             ///< shear-wave velocity (the EQL value when iterated)
  double damping = 0.0;            ///< total damping ratio: radiation + user (LE) or soil (EQL)
  double radiation_damping = 0.0;  ///< the radiation part of `damping`
  double effective_strain = 0.0;   ///< EQL: gamma_eff of the last iteration (ratio), else 0
  int iterations = 0;              ///< EQL iterations (0 for linear elastic)
};

struct FlexibleResult {
  PolarityDisplacements displacement;  ///< [m]
  double kmax_g = 0.0;                 ///< max |equivalent acceleration| of the final response / g
  ShearBeamState beam;                 ///< final Vs and damping
};

/// Radiation damping of the base, SLAMMER v1.1 (Decoupled.java, after Rathje and Bray):
/// min(0.2, 0.55016 (vs_base / vs_slope)^-0.9904).
double radiation_damping(double vs_base_mps, double vs_slope_mps);

/// Hyperbolic modulus reduction G/Gmax = 1 / (1 + gamma / gamma_ref) (SLAMMER eq_property).
double hyperbolic_modulus_ratio(double strain, double ref_strain);

/// Strain-compatible soil damping ratio of SLAMMER eq_property (Darendeli-type scaling of
/// the Masing damping of the hyperbolic curve):
/// D = 0.62 (G/Gmax)^0.1 D_Masing + 0.01, with
/// D_Masing = (1/pi) [4 (gamma - gamma_r ln((gamma + gamma_r)/gamma_r)) / (gamma^2/(gamma +
/// gamma_r)) - 2].
double hyperbolic_soil_damping(double strain, double ref_strain);

/// Shear-beam properties for the final response: for linear elastic, Vs = vs_slope and
/// damping = radiation + user; for equivalent linear, the SLAMMER iteration (see
/// docs/seismic-screening.md). The iteration does not depend on the polarity.
ShearBeamState shear_beam_state(std::span<const double> accel_mps2, double dt_s,
                                const FlexibleSlope& slope, const FlexibleOptions& opt = {});

/// Equivalent (average) acceleration of the sliding mass [m/s2] for the record times `scale`:
/// HEA = a + (L / M_tot) u'' with the first shear-beam mode u'' + 2 xi w u' + w^2 u = -(L/M) a,
/// w = pi Vs / (2H), L/M = 4/pi, L/M_tot = 2/pi (Rathje and Bray 2000), integrated by Newmark
/// beta = 1/4, gamma = 1/2 in SLAMMER's incremental form. `peak_u` (optional) receives
/// max |u| [m].
std::vector<double> equivalent_acceleration(std::span<const double> accel_mps2, double dt_s,
                                            double height_m, double vs_mps, double damping,
                                            double scale = 1.0, double* peak_u = nullptr);

/// Decoupled sliding on an equivalent-acceleration history (SLAMMER Decoupled.d_sliding):
/// sliding starts when HEA > ky g, the relative motion is integrated exactly for HEA varying
/// linearly over each step, and it stops, dropping that step's increment, when the relative
/// velocity returns to zero. Returns the final displacement [m].
double decoupled_sliding(std::span<const double> hea_mps2, double dt_s, const YieldAcceleration& ky,
                         double gravity_mps2 = kStandardGravity);

/// Decoupled analysis (Rathje and Bray 2000): both polarities, kmax, final Vs and damping.
FlexibleResult decoupled_block(std::span<const double> accel_mps2, double dt_s,
                               const YieldAcceleration& ky, const FlexibleSlope& slope,
                               const FlexibleOptions& opt = {});

/// Coupled analysis (Rathje and Bray 1999; SLAMMER Coupled.java): the modal response and
/// the sliding are solved together, the sliding mass loading the beam with the yield
/// acceleration while it slides; kmax is that of the decoupled response.
FlexibleResult coupled_block(std::span<const double> accel_mps2, double dt_s,
                             const YieldAcceleration& ky, const FlexibleSlope& slope,
                             const FlexibleOptions& opt = {});

/// Scale factor that brings the record's peak |a| to `target_pga_g` (a * PGA_target / max|a|).
/// Throws InputError when the record is all zeros or the target is not > 0.
double scale_to_pga(std::span<const double> accel_mps2, double target_pga_g,
                    double gravity_mps2 = kStandardGravity);

}  // namespace embank::seismic
