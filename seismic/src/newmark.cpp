// Rigid sliding block (Newmark 1965) with the conventions of USGS SLAMMER v1.1
// (RigidBlock.SlammerRigorous), and the yield-acceleration table it follows.

#include "embank/seismic/newmark.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "embank/core/error.h"
#include "sliding_ky.h"

namespace embank::seismic {
namespace {

std::string num(double x) { return std::to_string(x); }

void check_ky_value(double ky_g, const std::string& where) {
  if (!(ky_g > 0.0) || !std::isfinite(ky_g)) {
    throw InputError("", 0, "ky", where + "expected a yield acceleration > 0 g, got " + num(ky_g));
  }
}

/// The SLAMMER rigid-block recurrence over every sample; `history`, when given, receives
/// the displacement after each sample.
double integrate_rigid(std::span<const double> accel, double dt, const YieldAcceleration& ky,
                       const RigidBlockOptions& opt, std::vector<double>* history) {
  detail::check_series(accel, dt);
  detail::check_gravity(opt.gravity_mps2);
  if (!std::isfinite(opt.scale)) throw InputError("", 0, "scale", "expected a finite scale factor");
  detail::KyTracker t(ky, opt.gravity_mps2);
  const double half_dt = 0.5 * dt;
  double u = 0.0;  // displacement [m]
  double v = 0.0;  // relative velocity [m/s]
  double y = 0.0;  // relative acceleration [m/s2]
  const bool table = !ky.is_constant();
  if (history) history->assign(accel.size(), 0.0);
  for (std::size_t k = 0; k < accel.size(); ++k) {
    const double a = accel[k] * opt.scale;
    const double tk = t.value();
    // Direction of the resisting acceleration (SLAMMER: n = sign(v) while moving; at rest
    // n = sign(a) beyond the yield level, a / t below it, so that y = 0 there). Below it y
    // is set to zero exactly: a - (a / tk) tk is not, and its round-off would creep the
    // block on by about 1e-17 m/s2 per step.
    const bool stuck = std::abs(v) < 1e-15 && std::abs(a) <= tk;
    const double n = std::abs(v) < 1e-15 ? std::copysign(1.0, a) : std::copysign(1.0, v);
    double y_new = stuck ? 0.0 : a - n * tk;
    double v_new = v + half_dt * (y_new + y);
    if (v_new <= 0.0) {  // one-directional: the block never moves upslope
      v_new = 0.0;
      y_new = 0.0;
    }
    u += half_dt * (v_new + v);
    v = v_new;
    y = y_new;
    if (table) t.update(u);
    if (history) (*history)[k] = u;
  }
  return u;
}

}  // namespace

YieldAcceleration::YieldAcceleration(double ky_g) {
  check_ky_value(ky_g, "");
  points_.push_back({0.0, ky_g});
}

YieldAcceleration::YieldAcceleration(std::vector<Point> points) : points_(std::move(points)) {
  if (points_.empty()) throw InputError("", 0, "ky", "the displacement/ky table is empty");
  if (points_.front().displacement_m != 0.0) {
    throw InputError("", 0, "ky",
                     "the displacement/ky table must start at displacement 0, got " +
                         num(points_.front().displacement_m) + " m");
  }
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::string where = "table row " + std::to_string(i + 1) + ": ";
    check_ky_value(points_[i].ky_g, where);
    if (!std::isfinite(points_[i].displacement_m)) {
      throw InputError("", 0, "ky", where + "displacement is not finite");
    }
    if (i > 0 && points_[i].displacement_m < points_[i - 1].displacement_m) {
      throw InputError("", 0, "ky", where + "displacements must not decrease");
    }
  }
}

double YieldAcceleration::at(double displacement_m) const {
  if (points_.size() == 1 || displacement_m <= points_.front().displacement_m) {
    return points_.front().ky_g;
  }
  // Last point with displacement < d (strict, so that a step takes the later ky beyond it).
  const auto it = std::lower_bound(points_.begin(), points_.end(), displacement_m,
                                   [](const Point& p, double d) { return p.displacement_m < d; });
  const std::size_t k = static_cast<std::size_t>(it - points_.begin()) - 1;
  if (k + 1 >= points_.size()) return points_.back().ky_g;
  const Point& p0 = points_[k];
  const Point& p1 = points_[k + 1];
  const double prop =
      (displacement_m - p0.displacement_m) / (p1.displacement_m - p0.displacement_m);
  return p0.ky_g + (p1.ky_g - p0.ky_g) * prop;
}

double rigid_block_displacement(std::span<const double> accel_mps2, double dt_s,
                                const YieldAcceleration& ky, const RigidBlockOptions& opt) {
  return integrate_rigid(accel_mps2, dt_s, ky, opt, nullptr);
}

std::vector<double> rigid_block_history(std::span<const double> accel_mps2, double dt_s,
                                        const YieldAcceleration& ky, const RigidBlockOptions& opt) {
  std::vector<double> h;
  integrate_rigid(accel_mps2, dt_s, ky, opt, &h);
  return h;
}

PolarityDisplacements rigid_block(std::span<const double> accel_mps2, double dt_s,
                                  const YieldAcceleration& ky, const RigidBlockOptions& opt) {
  RigidBlockOptions inv = opt;
  inv.scale = -opt.scale;
  return {integrate_rigid(accel_mps2, dt_s, ky, opt, nullptr),
          integrate_rigid(accel_mps2, dt_s, ky, inv, nullptr)};
}

double scale_to_pga(std::span<const double> accel_mps2, double target_pga_g, double gravity_mps2) {
  detail::check_gravity(gravity_mps2);
  if (!(target_pga_g > 0.0) || !std::isfinite(target_pga_g)) {
    throw InputError("", 0, "scale_pga", "expected a target PGA > 0 g, got " + num(target_pga_g));
  }
  double peak = 0.0;
  for (double a : accel_mps2) peak = std::max(peak, std::abs(a));
  if (!(peak > 0.0)) {
    throw InputError("", 0, "scale_pga", "the record is all zeros: it cannot be scaled to a PGA");
  }
  return target_pga_g * gravity_mps2 / peak;
}

}  // namespace embank::seismic
