#include "embank/postproc/liquefaction.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "embank/core/error.h"

namespace embank::postproc {
namespace {
constexpr double kFsCap = 5.0;
}  // namespace

double stress_reduction_rd(double z, double m) {
  const double alpha = -1.012 - 1.126 * std::sin(z / 11.73 + 5.133);
  const double beta = 0.106 + 0.118 * std::sin(z / 11.28 + 5.142);
  return std::exp(alpha + beta * m);
}

double magnitude_scaling(double m) { return std::min(1.8, 6.9 * std::exp(-m / 4.0) - 0.058); }

double max_shear_strain(double fs, double dr) {
  if (fs >= 2.0) return 0.0;
  const double d = std::max(dr, 0.4);
  const double f_a = 0.032 + 4.7 * d - 6.0 * d * d;
  const double limit = std::max(0.0, 1.859 * std::pow(1.1 - dr, 3));
  if (fs <= f_a) return limit;
  return std::min(limit, 0.035 * (2.0 - fs) * (1.0 - f_a) / (fs - f_a));
}

double reconsolidation_strain_of_run(double plastic_strain_eq, double fs, double dr) {
  const double gamma = std::sqrt(3.0) * plastic_strain_eq;
  return reconsolidation_strain(fs > 0.0 ? std::max(gamma, max_shear_strain(fs, dr)) : gamma, dr);
}

double reconsolidation_strain(double gamma_max, double dr) {
  return 1.5 * std::exp(-2.5 * dr) * std::min(0.08, gamma_max);
}

LiquefactionProfile liquefaction_profile(const Scene& scene, const StabilityModel& model,
                                         const std::string& name, double x, double a_max_g,
                                         double magnitude, double dz) {
  LiquefactionProfile out;
  out.name = name;
  out.x = x;
  out.ground = ground_height(model, x);
  if (!std::isfinite(out.ground)) {
    throw InputError(scene.source.string(), 0, "liquefaction",
                     "no ground at x = " + std::to_string(x) + " m");
  }
  // Step down the column in sub-steps of dz / 10, summing the unit weight of the zone at
  // each (saturated where u > 0).
  double sigma_v = 0.0, depth = 0.0;
  const int sub = 10;
  const double h = dz / sub;
  out.min_fs = 0.0;
  bool any = false;
  while (true) {
    const double y_mid = out.ground - depth - 0.5 * dz;
    const StabilityZone* zone = zone_containing(model, x, y_mid);
    if (zone == nullptr || zone->rigid) break;
    double sv_mid = sigma_v;
    for (int k = 0; k < sub; ++k) {
      const double y = out.ground - depth - (k + 0.5) * h;
      const StabilityZone* zk = zone_containing(model, x, y);
      if (zk == nullptr) break;
      const double gamma = model.pore.value(x, y) > 0.0 ? zk->unit_weight_saturated : zk->unit_weight;
      sigma_v += gamma * h;
      if (k == sub / 2 - 1) sv_mid = sigma_v;
    }
    const int mi = scene.material_index(zone->material);
    const MaterialSpec& mat = scene.materials.at(static_cast<std::size_t>(mi));
    // The free water above the ground adds to the total stress and to u alike, so it
    // leaves sigma'_v as it is; it carries no shear, so the CSR's sigma_v is the soil's.
    const double water_above = model.pore.value(x, out.ground);
    const double u = model.pore.value(x, y_mid);
    if (mat.liquefiable && u > 0.0) {
      LiquefactionPoint p;
      p.depth = depth + 0.5 * dz;
      p.y = y_mid;
      p.zone = zone->name;
      p.sigma_v = sv_mid;
      p.u = u;
      p.sigma_v_eff = sv_mid + water_above - u;
      p.n160cs = clean_sand_n160(mat.n1_60, mat.fines_content);
      p.rd = stress_reduction_rd(p.depth, magnitude);
      p.csr = 0.65 * (p.sigma_v / p.sigma_v_eff) * a_max_g * p.rd;
      p.msf = magnitude_scaling(magnitude);
      p.k_sigma = overburden_k_sigma(p.sigma_v_eff, p.n160cs);
      p.crr = cyclic_resistance_ratio(p.n160cs);
      p.fs = std::min(kFsCap, p.crr * p.msf * p.k_sigma / p.csr);
      const double dr = relative_density_spt(p.n160cs);
      p.gamma_max = max_shear_strain(p.fs, dr);
      p.eps_v = reconsolidation_strain(p.gamma_max, dr);
      out.settlement += p.eps_v * dz;
      if (p.fs <= 1.0) out.liquefied_thickness += dz;
      out.min_fs = any ? std::min(out.min_fs, p.fs) : p.fs;
      any = true;
      out.points.push_back(p);
    }
    depth += dz;
  }
  return out;
}

}  // namespace embank::postproc
