#pragma once
// The soil column on a rigid base (validation.md item 3) shared by the `column`,
// `damping` (verify_cases.cpp) and `column_record` (verify_seismic.cpp) cases: the scene
// and the transfer-function estimator.

#include <cmath>
#include <complex>
#include <numbers>
#include <utility>
#include <vector>

#include "embank/core/scene.h"
#include "verify_util.h"

namespace embank::verify {

// ---------------------------------------------------------------------------------------
// Soil column on a rigid base, laterally periodic: rows of hexagonal lattice, H = rows dy.
struct ColumnSetup {
  double height = 10.0, vs = 100.0, density = 2000.0, nu = 0.3;
  int rows = 20;
  int width_cells = 8;
};

inline Scene column_scene(const ColumnSetup& c) {
  Scene s;
  s.title = "shear column";
  const double dy = c.height / c.rows;
  s.lattice.l0 = dy * 2.0 / std::sqrt(3.0);
  s.lattice.type = LatticeType::kHexagonal;
  const double l0 = s.lattice.l0;
  const double mu = c.density * c.vs * c.vs;
  s.materials.push_back(material("soil", 2.0 * mu * (1.0 + c.nu), c.nu, c.density));
  s.domain = {0.0, c.width_cells * l0, -6.0 * dy, c.height * 3.0, true};
  BodySpec body;
  body.name = "column";
  body.material = "soil";
  body.x_min = 0.0;
  body.x_max = c.width_cells * l0;
  body.y_min = 0.0;
  body.y_max = c.height;
  s.bodies.push_back(body);
  WallSpec base;
  base.name = "base";
  base.material = "soil";
  base.x_min = 0.0;
  base.x_max = c.width_cells * l0;
  base.y_min = -4.0 * dy;  // 4 rows: 3.46 l0 > re
  base.y_max = 0.0;
  s.walls.push_back(base);
  MonitorSpec top;
  top.name = "surface";
  top.position = {0.5 * c.width_cells * l0, c.height};
  s.monitors.push_back(top);
  s.physics.gravity = {0.0, 0.0};
  return s;
}

/// |DFT| of a uniformly sampled signal at frequency f.
inline double dft_amplitude(const std::vector<double>& a, double dt, double f) {
  std::complex<double> sum = 0.0;
  const std::complex<double> step = std::polar(1.0, -2.0 * std::numbers::pi * f * dt);
  std::complex<double> ph = 1.0;
  for (double v : a) {
    sum += v * ph;
    ph *= step;
  }
  return std::abs(sum) * dt;
}

/// Peak of the ratio |S(f)| / |B(f)| in [f_lo, f_hi] on a grid, refined by a parabola.
inline std::pair<double, double> transfer_peak(const std::vector<double>& s, const std::vector<double>& b,
                                        double dt, double f_lo, double f_hi) {
  const double df = 0.005;
  std::vector<double> f, r;
  for (double x = f_lo; x <= f_hi; x += df) {
    f.push_back(x);
    r.push_back(dft_amplitude(s, dt, x) / dft_amplitude(b, dt, x));
  }
  std::size_t k = 0;
  for (std::size_t i = 1; i < r.size(); ++i)
    if (r[i] > r[k]) k = i;
  if (k == 0 || k + 1 == r.size()) return {f[k], r[k]};
  const double y0 = r[k - 1], y1 = r[k], y2 = r[k + 1];
  const double d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
  return {f[k] + d * df, y1 - 0.25 * (y0 - y2) * d};
}


}  // namespace embank::verify
