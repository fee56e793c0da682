#include "embank/postproc/failure_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <ceres/ceres.h>

namespace embank::postproc {
namespace {

struct CircleResidual {
  CircleResidual(double x, double y) : x_(x), y_(y) {}
  template <typename T>
  bool operator()(const T* const c, T* r) const {
    const T dx = T(x_) - c[0], dy = T(y_) - c[1];
    r[0] = ceres::sqrt(dx * dx + dy * dy) - c[2];
    return true;
  }
  double x_, y_;
};

/// Kasa (1976) fit: least squares of x^2 + y^2 + D x + E y + F = 0 (normal equations,
/// centred on the mean for conditioning). False when the points are collinear.
bool kasa(const std::vector<Vec2d>& p, double& xc, double& yc, double& r) {
  const double n = static_cast<double>(p.size());
  double mx = 0.0, my = 0.0;
  for (const Vec2d& q : p) mx += q[0] / n, my += q[1] / n;
  double suu = 0, svv = 0, suv = 0, suuu = 0, svvv = 0, suvv = 0, svuu = 0;
  for (const Vec2d& q : p) {
    const double u = q[0] - mx, v = q[1] - my;
    suu += u * u, svv += v * v, suv += u * v;
    suuu += u * u * u, svvv += v * v * v, suvv += u * v * v, svuu += v * u * u;
  }
  const double det = suu * svv - suv * suv;
  if (!(std::abs(det) > 1e-12 * (suu * svv + 1e-300))) return false;
  const double bu = 0.5 * (suuu + suvv), bv = 0.5 * (svvv + svuu);
  const double uc = (bu * svv - bv * suv) / det, vc = (suu * bv - suv * bu) / det;
  xc = uc + mx;
  yc = vc + my;
  r = std::sqrt(uc * uc + vc * vc + (suu + svv) / n);
  return std::isfinite(r);
}

}  // namespace

CircleFit fit_circle(const std::vector<Vec2d>& points) {
  CircleFit fit;
  fit.points = static_cast<int>(points.size());
  if (points.size() < 3) {
    fit.message = "fewer than 3 points";
    return fit;
  }
  double c[3];
  if (!kasa(points, c[0], c[1], c[2])) {
    fit.message = "the points are collinear: no circle";
    return fit;
  }
  ceres::Problem problem;
  for (const Vec2d& q : points) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CircleResidual, 1, 3>(new CircleResidual(q[0], q[1])),
                             nullptr, c);
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.max_num_iterations = 200;
  opt.function_tolerance = 1e-14;
  opt.parameter_tolerance = 1e-14;
  opt.gradient_tolerance = 1e-16;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  fit.message = summary.BriefReport();
  if (!summary.IsSolutionUsable() || !(c[2] > 0.0)) return fit;
  fit.valid = true;
  fit.xc = c[0];
  fit.yc = c[1];
  fit.r = c[2];
  double ss = 0.0;
  for (const Vec2d& q : points) {
    const double e = std::hypot(q[0] - c[0], q[1] - c[1]) - c[2];
    ss += e * e;
    fit.max_residual = std::max(fit.max_residual, std::abs(e));
  }
  fit.rms_residual = std::sqrt(ss / static_cast<double>(points.size()));
  return fit;
}

FailureSurface failure_surface(const ParticleState& s, const FailureOptions& opt) {
  FailureSurface out;
  const std::size_t n = s.x0.size();
  out.moving.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != 0 || s.displacement.empty()) continue;
    if (std::hypot(s.displacement[i][0], s.displacement[i][1]) > opt.moving_threshold) {
      out.moving[i] = 1;
      ++out.moving_count;
      out.moving_area += s.volume[i];
    }
  }
  // Particle spacing from the median particle area (hexagonal: sqrt(3)/2 l0^2, square: l0^2).
  std::vector<double> vols;
  for (std::size_t i = 0; i < n; ++i)
    if (s.kind[i] == 0) vols.push_back(s.volume[i]);
  if (vols.empty()) {
    out.circle.message = "no soil particles";
    return out;
  }
  std::nth_element(vols.begin(), vols.begin() + static_cast<std::ptrdiff_t>(vols.size() / 2), vols.end());
  const double spacing = std::sqrt(vols[vols.size() / 2]);
  const double w = opt.strip_width > 0.0 ? opt.strip_width : 2.0 * spacing;
  out.strip_width = w;
  // Ground: the top of the soil in each strip (initial configuration).
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != 0) continue;
    xmin = std::min(xmin, s.x0[i][0]);
    xmax = std::max(xmax, s.x0[i][0]);
  }
  auto strip = [&](double x) { return static_cast<long>(std::floor((x - xmin) / w)); };
  const long strips = strip(xmax) + 1;
  std::vector<double> ground(static_cast<std::size_t>(strips), -std::numeric_limits<double>::infinity());
  std::vector<double> bottom(static_cast<std::size_t>(strips), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != 0) continue;
    const auto k = static_cast<std::size_t>(strip(s.x0[i][0]));
    ground[k] = std::max(ground[k], s.x0[i][1]);
    bottom[k] = std::min(bottom[k], s.x0[i][1]);
  }
  out.has_plastic_strain = !s.plastic_strain.empty();
  if (!out.has_plastic_strain) {
    out.circle.message = "the results hold no plastic_strain field: no slip surface";
    return out;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (s.kind[i] == 0) out.max_plastic_strain = std::max(out.max_plastic_strain, s.plastic_strain[i]);
  const double cut = std::max(opt.min_plastic_strain, opt.band_fraction * out.max_plastic_strain);
  if (out.max_plastic_strain < opt.min_plastic_strain) {
    out.circle.message = "no plastic strain above the minimum: no shear band";
    return out;
  }
  // strip -> (sum e, sum e y, lowest y, highest y) of its band particles
  std::map<long, std::array<double, 4>> acc;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != 0 || s.plastic_strain[i] < cut) continue;
    auto [it, fresh] = acc.try_emplace(strip(s.x0[i][0]), std::array<double, 4>{0.0, 0.0, s.x0[i][1], s.x0[i][1]});
    auto& a = it->second;
    a[0] += s.plastic_strain[i];
    a[1] += s.plastic_strain[i] * s.x0[i][1];
    a[2] = std::min(a[2], s.x0[i][1]);
    a[3] = std::max(a[3], s.x0[i][1]);
  }
  // A strip whose band reaches the ground or the bottom of the soil holds a truncated
  // band, whose centre is biased: it is left out (where the band meets the surface).
  for (const auto& [k, a] : acc) {
    const auto ks = static_cast<std::size_t>(k);
    if (a[3] >= ground[ks] - 1.5 * spacing || a[2] <= bottom[ks] + 1.5 * spacing) continue;
    out.slip_polyline.push_back({xmin + (static_cast<double>(k) + 0.5) * w, a[1] / a[0]});
  }
  if (static_cast<int>(out.slip_polyline.size()) < opt.min_points) {
    out.circle.message = "too few polyline points for a circle fit";
    return out;
  }
  out.circle = fit_circle(out.slip_polyline);
  CircleFit& c = out.circle;
  if (!c.valid) return out;
  // Entry and exit: sign changes of ground - arc along the strip centres around the band.
  auto arc = [&](double x) {
    const double d = x - c.xc;
    return d * d <= c.r * c.r ? c.yc - std::sqrt(c.r * c.r - d * d) : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<std::pair<double, double>> gd;  // (x, ground - arc)
  for (long k = 0; k < strips; ++k) {
    const double x = xmin + (static_cast<double>(k) + 0.5) * w;
    const double g = ground[static_cast<std::size_t>(k)];
    const double a = arc(x);
    if (std::isfinite(g) && std::isfinite(a)) gd.push_back({x, g - a});
  }
  // The run of positive (ground above arc) around the polyline's middle.
  const double xmid = out.slip_polyline[out.slip_polyline.size() / 2][0];
  std::size_t m = 0;
  for (std::size_t k = 0; k < gd.size(); ++k)
    if (std::abs(gd[k].first - xmid) < std::abs(gd[m].first - xmid)) m = k;
  if (!gd.empty() && gd[m].second > 0.0) {
    std::size_t lo = m, hi = m;
    while (lo > 0 && gd[lo - 1].second > 0.0) --lo;
    while (hi + 1 < gd.size() && gd[hi + 1].second > 0.0) ++hi;
    auto cross = [&](std::size_t a, std::size_t b) {  // between strip centres a (<= 0) and b (> 0)
      const double t = gd[a].second / (gd[a].second - gd[b].second);
      return gd[a].first + t * (gd[b].first - gd[a].first);
    };
    double x_lo = gd[lo].first, x_hi = gd[hi].first;
    if (lo > 0) x_lo = cross(lo - 1, lo);
    if (hi + 1 < gd.size()) x_hi = cross(hi + 1, hi);
    auto ground_at = [&](double x) {  // linear between strip centres
      const double f = (x - xmin) / w - 0.5;
      const long k0 = std::clamp(static_cast<long>(std::floor(f)), 0L, strips - 1);
      const long k1 = std::min(k0 + 1, strips - 1);
      const double g0 = ground[static_cast<std::size_t>(k0)], g1 = ground[static_cast<std::size_t>(k1)];
      const double t = std::clamp(f - static_cast<double>(k0), 0.0, 1.0);
      if (!std::isfinite(g0)) return g1;
      if (!std::isfinite(g1)) return g0;
      return g0 + t * (g1 - g0);
    };
    Vec2d a{x_lo, ground_at(x_lo)}, b{x_hi, ground_at(x_hi)};
    if (a[1] < b[1]) std::swap(a, b);
    c.has_entry_exit = true;
    c.entry = a;
    c.exit = b;
    for (std::size_t k = lo; k <= hi; ++k) c.depth = std::max(c.depth, gd[k].second);
    const double x0 = std::min(x_lo, x_hi), x1 = std::max(x_lo, x_hi);
    for (std::size_t i = 0; i < n; ++i) {
      if (s.kind[i] != 0) continue;
      const double x = s.x0[i][0];
      if (x < x0 || x > x1) continue;
      const double y = arc(x);
      if (std::isfinite(y) && s.x0[i][1] > y) c.sliding_area += s.volume[i];
    }
  }
  return out;
}

}  // namespace embank::postproc
