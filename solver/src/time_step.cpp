#include "time_step.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "embank/geometry/lattice.h"

namespace embank::solver {

double max_frequency(LatticeType type, double l0, double re, double n0, const ElasticConstants& m,
                     double density) {
  ParticleSet ps;
  const int cells = static_cast<int>(std::ceil(6.0 * re / l0)) + 4;
  const double dy = geometry::row_spacing(type, l0);
  const auto sites = geometry::sites_in_rectangle(type, l0, 0.0, cells * l0, 0.0, cells * dy);
  const double vol = geometry::site_area(type, l0);
  for (const auto& s : sites) {
    ps.add(Vec2(s.x, s.y), ParticleKind::kSoil, 0, 0, -1, vol, density * vol,
           density * vol * l0 * l0 / 6.0);
  }
  // The full network (s = 1): a network share s < 1 replaces part of the network's energy
  // by the particle-strain energy it bounds from above (U_net >= 1/2 sum V eps_i : C eps_i,
  // Plasticity.NetworkEnergyBoundsParticleStrainEnergy), so this frequency is an upper bound.
  const MpsElasticOperator op(ps, {ElasticConstants{m.lambda, m.mu, 1.0}}, re, n0, PeriodicX{});
  const std::size_t n = ps.size();
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::vector<double> q(3 * n);
  for (auto& e : q) e = uni(rng);
  ForceField f;
  double lambda = 0.0;
  const double eps = 1e-9 * l0;
  for (int it = 0; it < 300; ++it) {
    double norm = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      norm =
          std::max({norm, std::abs(q[3 * i]), std::abs(q[3 * i + 1]), std::abs(q[3 * i + 2] * l0)});
    }
    for (auto& e : q) e /= norm;
    for (std::size_t i = 0; i < n; ++i) {
      ps.x[i] = ps.x0[i] + eps * Vec2(q[3 * i], q[3 * i + 1]);
      ps.theta[i] = eps * q[3 * i + 2];
    }
    op.compute(ps, 0.0, f);
    // Rayleigh quotient q.Kq / q.Mq and the next iterate M^-1 K q.
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double kx = -f.force[i].x() / eps, ky = -f.force[i].y() / eps, kt = -f.torque[i] / eps;
      num += q[3 * i] * kx + q[3 * i + 1] * ky + q[3 * i + 2] * kt;
      den += ps.mass[i] * (q[3 * i] * q[3 * i] + q[3 * i + 1] * q[3 * i + 1]) +
             ps.inertia[i] * q[3 * i + 2] * q[3 * i + 2];
      q[3 * i] = kx / ps.mass[i];
      q[3 * i + 1] = ky / ps.mass[i];
      q[3 * i + 2] = kt / ps.inertia[i];
    }
    lambda = num / den;
  }
  return std::sqrt(std::max(lambda, 0.0));
}

TimeStepChoice choose_time_step(const SolverState& s,
                                const std::vector<std::unique_ptr<Component>>& components) {
  const Scene& scene = s.scene;
  const double l0 = scene.lattice.l0;
  const double re = scene.lattice.re_ratio * l0;
  const double n0 = s.op->n0();
  double cp_max = 0.0, omega_max = 0.0;
  for (std::size_t k = 0; k < s.elastic.size(); ++k) {
    const double rho = scene.materials[k].density;
    cp_max = std::max(cp_max, std::sqrt((s.elastic[k].lambda + 2.0 * s.elastic[k].mu) / rho));
    omega_max =
        std::max(omega_max, max_frequency(scene.lattice.type, l0, re, n0, s.elastic[k], rho));
  }
  TimeStepChoice c;
  c.omega_max = omega_max;
  c.dt_courant = scene.time.courant * l0 / cp_max;
  // The leapfrog's limit 2 / omega_max with a margin; Damping replaces it by the damped one.
  c.dt_stability = 0.9 * (2.0 / omega_max);
  c.courant_critical = 2.0 / omega_max * cp_max / l0;
  c.dt_contact = 0.0;
  for (const auto& k : components) k->limit_time_step(s, c);
  if (scene.time.dt) {
    c.dt = *scene.time.dt;
    c.limit = "fixed";
  } else {
    c.dt = c.dt_courant;
    c.limit = "courant";
    if (c.dt_stability < c.dt) {
      c.dt = c.dt_stability;
      c.limit = "stability";
    }
    if (c.dt_contact > 0.0 && c.dt_contact < c.dt) {
      c.dt = c.dt_contact;
      c.limit = "contact";
    }
  }
  return c;
}

}  // namespace embank::solver
