#pragma once
// Internal to seismic/: the yield acceleration of a sliding block followed along its
// (never decreasing) displacement, and the argument checks the sliding blocks share.

#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "embank/core/error.h"
#include "embank/seismic/newmark.h"

namespace embank::seismic::detail {

/// ky [m/s2] at the current displacement. The displacement of a one-directional block only
/// grows, so the table position only moves forward (as `pos` in SLAMMER RigidBlock.java):
/// an update is O(1) amortised.
class KyTracker {
 public:
  KyTracker(const YieldAcceleration& ky, double gravity_mps2)
      : points_(ky.points()), g_(gravity_mps2), value_(ky.initial() * gravity_mps2) {}

  double value() const { return value_; }

  /// Moves to the ky of displacement `u` [m] (u never smaller than at the last call).
  void update(double u) {
    const std::size_t n = points_.size();
    if (pos_ + 1 >= n) return;  // at or beyond the last point: constant
    while (pos_ + 1 < n && u > points_[pos_ + 1].displacement_m) ++pos_;
    if (pos_ + 1 >= n) {
      value_ = points_.back().ky_g * g_;
      return;
    }
    const auto& p0 = points_[pos_];
    const auto& p1 = points_[pos_ + 1];
    if (u <= p0.displacement_m) {
      value_ = p0.ky_g * g_;
      return;
    }
    const double prop = (u - p0.displacement_m) / (p1.displacement_m - p0.displacement_m);
    value_ = (p0.ky_g + (p1.ky_g - p0.ky_g) * prop) * g_;
  }

 private:
  const std::vector<YieldAcceleration::Point>& points_;
  double g_;
  double value_;
  std::size_t pos_ = 0;
};

inline void check_series(std::span<const double> accel, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw InputError("", 0, "dt", "expected a time step > 0 s, got " + std::to_string(dt_s));
  }
  if (accel.empty()) throw InputError("", 0, "accel", "the record has no samples");
}

inline void check_gravity(double g) {
  if (!(g > 0.0) || !std::isfinite(g)) {
    throw InputError("", 0, "gravity", "expected g > 0 m/s2, got " + std::to_string(g));
  }
}

}  // namespace embank::seismic::detail
