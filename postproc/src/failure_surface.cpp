#include "embank/postproc/failure_surface.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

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

namespace {

/// Union-find over the band particles.
struct Components {
  std::vector<std::size_t> parent;
  explicit Components(std::size_t n) : parent(n) {
    for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

/// The soil's top per vertical strip (initial configuration), with interpolation between
/// strip centres.
struct Ground {
  double xmin = 0.0, w = 1.0;
  std::vector<double> top, bottom;  ///< highest and lowest soil particle of each strip
  long strip(double x) const { return static_cast<long>(std::floor((x - xmin) / w)); }
  double centre(long k) const { return xmin + (static_cast<double>(k) + 0.5) * w; }
  double at(double x) const {
    const long n = static_cast<long>(top.size());
    const double f = (x - xmin) / w - 0.5;
    const long k0 = std::clamp(static_cast<long>(std::floor(f)), 0L, n - 1);
    const long k1 = std::min(k0 + 1, n - 1);
    const double g0 = top[static_cast<std::size_t>(k0)], g1 = top[static_cast<std::size_t>(k1)];
    const double t = std::clamp(f - static_cast<double>(k0), 0.0, 1.0);
    if (!std::isfinite(g0)) return g1;
    if (!std::isfinite(g1)) return g0;
    return g0 + t * (g1 - g0);
  }
};

/// Entry and exit of circle c's lower arc through the ground around x = xmid, its depth
/// and sliding area; false when the arc does not meet the ground on both sides of xmid.
bool entry_exit(const ParticleState& s, const Ground& g, double xmid, CircleFit& c) {
  auto arc = [&](double x) {
    const double d = x - c.xc;
    return d * d <= c.r * c.r ? c.yc - std::sqrt(c.r * c.r - d * d) : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<std::pair<double, double>> gd;  // (x, ground - arc) at strip centres
  for (long k = 0; k < static_cast<long>(g.top.size()); ++k) {
    const double x = g.centre(k), top = g.top[static_cast<std::size_t>(k)], a = arc(x);
    if (std::isfinite(top) && std::isfinite(a)) gd.push_back({x, top - a});
  }
  if (gd.empty()) return false;
  std::size_t m = 0;
  for (std::size_t k = 0; k < gd.size(); ++k)
    if (std::abs(gd[k].first - xmid) < std::abs(gd[m].first - xmid)) m = k;
  if (!(gd[m].second > 0.0)) return false;
  std::size_t lo = m, hi = m;
  while (lo > 0 && gd[lo - 1].second > 0.0) --lo;
  while (hi + 1 < gd.size() && gd[hi + 1].second > 0.0) ++hi;
  // The arc must come out of the ground inside the section on both sides.
  if (lo == 0 || hi + 1 == gd.size()) return false;
  auto cross = [&](std::size_t a, std::size_t b) {  // between strip centres a (<= 0) and b (> 0)
    const double t = gd[a].second / (gd[a].second - gd[b].second);
    return gd[a].first + t * (gd[b].first - gd[a].first);
  };
  const double x_lo = cross(lo - 1, lo), x_hi = cross(hi + 1, hi);
  Vec2d a{x_lo, g.at(x_lo)}, b{x_hi, g.at(x_hi)};
  if (a[1] < b[1]) std::swap(a, b);
  c.has_entry_exit = true;
  c.entry = a;
  c.exit = b;
  c.depth = 0.0;
  for (std::size_t k = lo; k <= hi; ++k) c.depth = std::max(c.depth, gd[k].second);
  c.sliding_area = 0.0;
  for (std::size_t i = 0; i < s.x0.size(); ++i) {
    if (s.kind[i] != 0 || s.x0[i][0] < x_lo || s.x0[i][0] > x_hi) continue;
    const double y = arc(s.x0[i][0]);
    if (std::isfinite(y) && s.x0[i][1] > y) c.sliding_area += s.volume[i];
  }
  return true;
}

std::string fixed(double v, int digits) {
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

/// Centre line, length, thickness, band test and circle of one zone.
void describe_zone(const ParticleState& s, const Ground& g, const FailureOptions& opt, double spacing,
                   double bin, PlasticZone& z) {
  double sw = 0.0, mx = 0.0, my = 0.0;
  for (std::size_t i : z.particles) {
    const double e = s.plastic_strain[i];
    sw += e, mx += e * s.x0[i][0], my += e * s.x0[i][1];
  }
  mx /= sw, my /= sw;
  double cxx = 0.0, cxy = 0.0, cyy = 0.0;
  for (std::size_t i : z.particles) {
    const double e = s.plastic_strain[i], dx = s.x0[i][0] - mx, dy = s.x0[i][1] - my;
    cxx += e * dx * dx, cxy += e * dx * dy, cyy += e * dy * dy;
  }
  // Major axis of the 2x2 covariance.
  const double th = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
  const double ex = std::cos(th), ey = std::sin(th);
  // bin -> (sum e, sum e x, sum e y, 1 when the bin's band is cut off by the ground or the
  // bottom of the soil: there its centre is biased, and the circle fit leaves it out)
  std::map<long, std::array<double, 4>> bins;
  for (std::size_t i : z.particles) {
    const double x = s.x0[i][0], y = s.x0[i][1];
    auto& b = bins[static_cast<long>(std::floor(((x - mx) * ex + (y - my) * ey) / bin))];
    const double e = s.plastic_strain[i];
    b[0] += e, b[1] += e * x, b[2] += e * y;
    const auto k = static_cast<std::size_t>(std::clamp(g.strip(x), 0L, static_cast<long>(g.top.size()) - 1));
    if (y >= g.top[k] - 1.5 * spacing || y <= g.bottom[k] + 1.5 * spacing) b[3] = 1.0;
  }
  std::vector<Vec2d> interior;
  for (const auto& [k, b] : bins) {
    z.centre_line.push_back({b[1] / b[0], b[2] / b[0]});
    if (b[3] == 0.0) interior.push_back(z.centre_line.back());
  }
  if (z.centre_line.size() > 1 && z.centre_line.front()[0] > z.centre_line.back()[0])
    std::reverse(z.centre_line.begin(), z.centre_line.end());
  z.length = bin;
  for (std::size_t k = 1; k < z.centre_line.size(); ++k)
    z.length += std::hypot(z.centre_line[k][0] - z.centre_line[k - 1][0], z.centre_line[k][1] - z.centre_line[k - 1][1]);
  z.thickness = z.area / z.length;
  z.band = z.length >= opt.min_aspect * z.thickness && z.length >= 4.0 * spacing;
  const std::string shape = fixed(z.length, 2) + " m long, " + fixed(z.thickness, 2) + " m thick";
  if (!z.band) {
    z.description = "not a shear band (" + shape + "): distributed yielding, no slip surface";
    z.circle.message = "not a shear band";
    return;
  }
  if (static_cast<int>(interior.size()) < opt.min_points) {
    z.circle.message = "fewer than " + std::to_string(opt.min_points) +
                       " centre-line points away from the ground and the bottom of the soil";
    z.description = "a shear band (" + shape + "), no slip circle: " + z.circle.message;
    return;
  }
  CircleFit c = fit_circle(interior);
  auto reject = [&](const std::string& why) {
    z.description = "a shear band (" + shape + "), no slip circle: " + why;
    c.valid = false;
    c.message = why;
    z.circle = c;
  };
  if (!c.valid) return reject(c.message);
  if (!(c.yc > my)) return reject("the fitted circle is concave downwards (its centre is below the band)");
  if (c.rms_residual > std::max(z.thickness, spacing))
    return reject("the band is not an arc (fit residual " + fixed(c.rms_residual, 2) + " m, thicker than the band)");
  const double xmid = z.centre_line[z.centre_line.size() / 2][0];
  if (!entry_exit(s, g, xmid, c)) return reject("the arc does not come out of the ground on both sides of the band");
  // Angles about the centre from straight down: the band's span against the arc's.
  auto angle = [&](double x, double y) { return std::atan2(x - c.xc, c.yc - y); };
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i : z.particles) {
    const double a = angle(s.x0[i][0], s.x0[i][1]);
    lo = std::min(lo, a), hi = std::max(hi, a);
  }
  const double a0 = std::min(angle(c.entry[0], c.entry[1]), angle(c.exit[0], c.exit[1]));
  const double a1 = std::max(angle(c.entry[0], c.entry[1]), angle(c.exit[0], c.exit[1]));
  z.arc_coverage = a1 > a0 ? std::max(0.0, std::min(hi, a1) - std::max(lo, a0)) / (a1 - a0) : 0.0;
  if (z.arc_coverage < opt.min_coverage) {
    c.has_entry_exit = false;
    return reject("the band covers " + fixed(100.0 * z.arc_coverage, 0) +
                  " % of the arc between the circle's entry and exit (a circle through it is an extrapolation)");
  }
  z.circle = c;
  z.description = "a slip circle (" + shape + "): R = " + fixed(c.r, 2) + " m, entry (" + fixed(c.entry[0], 2) +
                  ", " + fixed(c.entry[1], 2) + ") m, exit (" + fixed(c.exit[0], 2) + ", " + fixed(c.exit[1], 2) +
                  ") m, depth " + fixed(c.depth, 2) + " m";
}

}  // namespace

const PlasticZone* FailureSurface::circle_mechanism(int direction) const {
  const PlasticZone* best = nullptr;
  for (const PlasticZone& z : zones) {
    if (!z.circle.valid) continue;
    const int dir = z.circle.exit[0] > z.circle.entry[0] ? 1 : -1;
    if (direction != 0 && dir != direction) continue;
    if (!best || z.circle.sliding_area > best->circle.sliding_area) best = &z;
  }
  return best;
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
  // Particle spacing from the median particle area.
  std::vector<double> vols;
  for (std::size_t i = 0; i < n; ++i)
    if (s.kind[i] == 0) vols.push_back(s.volume[i]);
  if (vols.empty()) {
    out.summary = "no soil particles: no slip mechanism";
    return out;
  }
  std::nth_element(vols.begin(), vols.begin() + static_cast<std::ptrdiff_t>(vols.size() / 2), vols.end());
  const double spacing = std::sqrt(vols[vols.size() / 2]);
  const double bin = opt.bin_width > 0.0 ? opt.bin_width : 2.0 * spacing;
  const double link = opt.link_distance > 0.0 ? opt.link_distance : 2.0 * spacing;
  out.spacing = spacing;
  out.bin_width = bin;
  Ground g;
  g.w = bin;
  g.xmin = std::numeric_limits<double>::infinity();
  double xmax = -g.xmin;
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != 0) continue;
    g.xmin = std::min(g.xmin, s.x0[i][0]);
    xmax = std::max(xmax, s.x0[i][0]);
  }
  g.top.assign(static_cast<std::size_t>(g.strip(xmax) + 1), -std::numeric_limits<double>::infinity());
  g.bottom.assign(g.top.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    if (s.kind[i] != 0) continue;
    const auto k = static_cast<std::size_t>(g.strip(s.x0[i][0]));
    g.top[k] = std::max(g.top[k], s.x0[i][1]);
    g.bottom[k] = std::min(g.bottom[k], s.x0[i][1]);
  }
  {
    const double highest = *std::max_element(g.top.begin(), g.top.end());
    long first = -1, last = -1;
    for (long k = 0; k < static_cast<long>(g.top.size()); ++k) {
      if (g.top[static_cast<std::size_t>(k)] < highest - spacing) continue;
      if (first < 0) first = k;
      last = k;
    }
    out.crest_x = 0.5 * (g.centre(first) + g.centre(last));
  }
  out.has_plastic_strain = !s.plastic_strain.empty();
  if (!out.has_plastic_strain) {
    out.summary = "the results hold no plastic_strain field: no slip mechanism";
    return out;
  }
  for (std::size_t i = 0; i < n; ++i)
    if (s.kind[i] == 0) out.max_plastic_strain = std::max(out.max_plastic_strain, s.plastic_strain[i]);
  if (out.max_plastic_strain < opt.min_plastic_strain) {
    out.summary = "no plastic strain above " + fixed(opt.min_plastic_strain, 4) + ": no slip mechanism";
    return out;
  }
  const double cut = std::max(opt.min_plastic_strain, opt.band_fraction * out.max_plastic_strain);
  std::vector<std::size_t> band;
  for (std::size_t i = 0; i < n; ++i)
    if (s.kind[i] == 0 && s.plastic_strain[i] >= cut) band.push_back(i);
  // Connected sets: a cell grid of the link distance, each particle against the 3 x 3 cells.
  Components comp(band.size());
  {
    std::map<std::pair<long, long>, std::vector<std::size_t>> cells;
    auto cell = [&](const Vec2d& p) {
      return std::pair<long, long>{static_cast<long>(std::floor(p[0] / link)), static_cast<long>(std::floor(p[1] / link))};
    };
    for (std::size_t k = 0; k < band.size(); ++k) cells[cell(s.x0[band[k]])].push_back(k);
    for (std::size_t k = 0; k < band.size(); ++k) {
      const auto [cx, cy] = cell(s.x0[band[k]]);
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy) {
          const auto it = cells.find({cx + dx, cy + dy});
          if (it == cells.end()) continue;
          for (std::size_t m : it->second) {
            if (m <= k) continue;
            const Vec2d& a = s.x0[band[k]];
            const Vec2d& b = s.x0[band[m]];
            if (std::hypot(a[0] - b[0], a[1] - b[1]) <= link) comp.join(k, m);
          }
        }
    }
  }
  std::map<std::size_t, PlasticZone> by_root;
  std::size_t isolated = 0;
  for (std::size_t k = 0; k < band.size(); ++k) by_root[comp.find(k)].particles.push_back(band[k]);
  for (auto& [root, z] : by_root) {
    if (z.particles.size() < opt.min_zone_particles) {
      isolated += z.particles.size();
      continue;
    }
    z.x_min = std::numeric_limits<double>::infinity();
    z.x_max = -z.x_min;
    for (std::size_t i : z.particles) {
      z.area += s.volume[i];
      z.max_plastic_strain = std::max(z.max_plastic_strain, s.plastic_strain[i]);
      z.x_min = std::min(z.x_min, s.x0[i][0]);
      z.x_max = std::max(z.x_max, s.x0[i][0]);
    }
    z.side = z.x_max < out.crest_x ? "left" : z.x_min > out.crest_x ? "right" : "crest";
    describe_zone(s, g, opt, spacing, bin, z);
    out.zones.push_back(std::move(z));
  }
  std::stable_sort(out.zones.begin(), out.zones.end(),
                   [](const PlasticZone& a, const PlasticZone& b) { return a.area > b.area; });
  std::string list;
  for (const PlasticZone& z : out.zones) {
    if (!z.band) continue;
    ++out.mechanisms;
    list += (list.empty() ? "" : "; ") + z.side + ": " + z.description;
  }
  const std::string strain = "plastic strain >= " + fixed(cut, 4) + " (half the largest, " +
                             fixed(out.max_plastic_strain, 4) + ")";
  if (out.mechanisms > 0) {
    out.summary = std::to_string(out.mechanisms) + (out.mechanisms == 1 ? " slip mechanism" : " slip mechanisms") +
                  " (zones of " + strain + "): " + list;
  } else if (out.zones.empty()) {
    out.summary = "no slip mechanism: the " + std::to_string(isolated) + " particles of " + strain +
                  " are isolated points (no connected zone of " + std::to_string(opt.min_zone_particles) + ")";
  } else {
    const PlasticZone& z = out.zones.front();
    out.summary = "no slip mechanism: " + std::to_string(out.zones.size()) + " zone(s) of " + strain +
                  ", none a shear band (the largest " + fixed(z.length, 2) + " m long, " + fixed(z.thickness, 2) +
                  " m thick)";
  }
  return out;
}

}  // namespace embank::postproc
