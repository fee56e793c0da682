#include "embank/solver/mps_elastic.h"

#include <cmath>
#include <stdexcept>

namespace embank::solver {
namespace {

constexpr double kDim = 2.0;

/// The pair quantities shared by every pass: the current pair vector, its unit vector,
/// and the rotation-free relative displacement u = r - R(theta_ij) r0.
struct PairKinematics {
  double rx, ry, ex, ey, ux, uy, rr0x, rr0y;
};

template <bool kPeriodic>
inline PairKinematics pair_kinematics(const Vec2& xi, const Vec2& xj, double ci, double si,
                                      double cj, double sj, const Bond& b,
                                      const PeriodicX& periodic) {
  PairKinematics k;
  k.rx = xj.x() - xi.x();
  if constexpr (kPeriodic) k.rx = periodic.wrap(k.rx);
  k.ry = xj.y() - xi.y();
  // cos and sin of theta_ij = theta_i/2 + theta_j/2 from the stored half angles.
  const double c = ci * cj - si * sj;
  const double s = si * cj + ci * sj;
  k.rr0x = c * b.r0x - s * b.r0y;
  k.rr0y = s * b.r0x + c * b.r0y;
  k.ux = k.rx - k.rr0x;
  k.uy = k.ry - k.rr0y;
  const double inv = 1.0 / std::sqrt(k.rx * k.rx + k.ry * k.ry);
  k.ex = k.rx * inv;
  k.ey = k.ry * inv;
  return k;
}

}  // namespace

double deterministic_sum(const std::vector<double>& values) {
  constexpr std::size_t kBlock = 4096;
  const std::size_t n = values.size();
  const std::size_t nb = (n + kBlock - 1) / kBlock;
  std::vector<double> partial(nb, 0.0);
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::size_t b = 0; b < nb; ++b) {
    double s = 0.0;
    const std::size_t end = std::min(n, (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) s += values[i];
    partial[b] = s;
  }
  double total = 0.0;
  for (double p : partial) total += p;
  return total;
}

MpsElasticOperator::MpsElasticOperator(const ParticleSet& ps,
                                       const std::vector<ElasticConstants>& materials,
                                       double re, double n0, const PeriodicX& periodic,
                                       OperatorForm form, NumberDensity density)
    : periodic_(periodic), re_(re), n0_(n0) {
  const std::size_t n = ps.size();
  if (n0 <= 0.0) throw std::invalid_argument("MpsElasticOperator: n0 must be positive");
  const double k = form == OperatorForm::kCorrected ? 4.0 / 3.0 : 1.0;
  lambda_vol_.resize(n);
  lambda_.resize(n);
  mu_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const ElasticConstants& m = materials.at(static_cast<std::size_t>(ps.material[i]));
    lambda_[i] = m.lambda;
    mu_[i] = m.mu;
    lambda_vol_[i] = form == OperatorForm::kCorrected ? m.lambda - m.mu / 3.0 : m.lambda;
  }
  const NeighborRows rows = find_neighbors(ps.x0, re, periodic);
  offset_ = rows.offset;
  bonds_.resize(rows.index.size());
  n0_i_.assign(n, n0);
  if (density == NumberDensity::kParticle) {
    for (std::size_t i = 0; i < n; ++i) {
      double s = 0.0;
      for (auto q = offset_[i]; q < offset_[i + 1]; ++q) {
        const std::int32_t j = rows.index[static_cast<std::size_t>(q)];
        s += mps_weight(std::hypot(periodic.wrap(ps.x0[j].x() - ps.x0[i].x()), ps.x0[j].y() - ps.x0[i].y()), re);
      }
      n0_i_[i] = s > 0.0 ? s : n0;
    }
  }
  d_over_n0_.resize(n);
  for (std::size_t i = 0; i < n; ++i) d_over_n0_[i] = kDim / n0_i_[i];
  for (std::size_t i = 0; i < n; ++i) {
    for (auto q = offset_[i]; q < offset_[i + 1]; ++q) {
      const std::int32_t j = rows.index[static_cast<std::size_t>(q)];
      Bond& b = bonds_[static_cast<std::size_t>(q)];
      b.j = j;
      b.r0x = periodic.wrap(ps.x0[j].x() - ps.x0[i].x());
      b.r0y = ps.x0[j].y() - ps.x0[i].y();
      const double r0 = std::hypot(b.r0x, b.r0y);
      const double w = mps_weight(r0, re);
      const double mu_ij = (mu_[i] > 0.0 && mu_[j] > 0.0)
                               ? 2.0 * mu_[i] * mu_[j] / (mu_[i] + mu_[j])
                               : 0.0;
      // The deviatoric pair term keeps the interior n0 in both modes: it is a pair
      // potential whose missing pairs at a free surface are the surface's physics, and
      // normalising it per particle over-stiffens surfaces (docs/formulation.md).
      const double d_over_n0_ij = kDim / n0;
      b.a = w / r0;
      b.b = k * 2.0 * mu_ij * d_over_n0_ij * w / (r0 * r0);
    }
  }
  half_cos_.resize(n);
  half_sin_.resize(n);
}

void MpsElasticOperator::compute(const ParticleSet& ps, double beta, ForceField& out) const {
  const bool damped = beta > 0.0;
  if (periodic_.enabled) {
    damped ? compute_impl<true, true>(ps, beta, out) : compute_impl<true, false>(ps, beta, out);
  } else {
    damped ? compute_impl<false, true>(ps, beta, out) : compute_impl<false, false>(ps, beta, out);
  }
}

template <bool kPeriodic, bool kDamped>
void MpsElasticOperator::compute_impl(const ParticleSet& ps, double beta, ForceField& out) const {
  const auto n = static_cast<std::int64_t>(ps.size());
  out.force.resize(ps.size());
  out.torque.resize(ps.size());
  out.vol_strain.resize(ps.size());
  out.pressure.resize(ps.size());
  if constexpr (kDamped) {
    out.force_damp.resize(ps.size());
    out.torque_damp.resize(ps.size());
    out.pressure_damp.resize(ps.size());
  } else {
    out.force_damp.clear();
    out.torque_damp.clear();
    out.pressure_damp.clear();
  }
  const Vec2* x = ps.x.data();
  const Vec2* v = ps.v.data();
  const double* om = ps.omega.data();
  const Bond* bonds = bonds_.data();
  const std::int64_t* off = offset_.data();
  double* hc = half_cos_.data();
  double* hs = half_sin_.data();

#pragma omp parallel if (n >= kParallelMin)
  {
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      hc[i] = std::cos(0.5 * ps.theta[i]);
      hs[i] = std::sin(0.5 * ps.theta[i]);
    }

    // Pass 1: smoothed volumetric strain (4), and its rate when damped.
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      double th = 0.0, thd = 0.0;
      for (std::int64_t q = off[i]; q < off[i + 1]; ++q) {
        const Bond& b = bonds[q];
        const std::int32_t j = b.j;
        const PairKinematics k =
            pair_kinematics<kPeriodic>(x[i], x[j], hc[i], hs[i], hc[j], hs[j], b, periodic_);
        th += b.a * (k.ux * k.ex + k.uy * k.ey);
        if constexpr (kDamped) {
          // d/dt u_ij = v_ij - omega_ij z x R r0_ij
          const double wij = 0.5 * (om[i] + om[j]);
          const double udx = v[j].x() - v[i].x() + wij * k.rr0y;
          const double udy = v[j].y() - v[i].y() - wij * k.rr0x;
          thd += b.a * (udx * k.ex + udy * k.ey);
        }
      }
      const double dn = d_over_n0_[i];
      out.vol_strain[i] = dn * th;
      out.pressure[i] = dn * lambda_vol_[i] * dn * th;
      if constexpr (kDamped) out.pressure_damp[i] = beta * dn * lambda_vol_[i] * dn * thd;
    }

    // Pass 2: forces (5)(6) and the spin torque (9)-(12).
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) {
      double fx = 0.0, fy = 0.0, tq = 0.0;
      double gx = 0.0, gy = 0.0, tg = 0.0;
      const double pi = out.pressure[i];
      double pdi = 0.0;
      if constexpr (kDamped) pdi = out.pressure_damp[i];
      for (std::int64_t q = off[i]; q < off[i + 1]; ++q) {
        const Bond& b = bonds[q];
        const std::int32_t j = b.j;
        const PairKinematics k =
            pair_kinematics<kPeriodic>(x[i], x[j], hc[i], hs[i], hc[j], hs[j], b, periodic_);
        // Volumetric part (5), along e_ij.
        const double fv = b.a * (pi + out.pressure[j]);
        // Deviatoric part (6): b (u + e (e . u)).
        const double ue = k.ux * k.ex + k.uy * k.ey;
        const double dx = b.b * (k.ux + k.ex * ue);
        const double dy = b.b * (k.uy + k.ey * ue);
        fx += fv * k.ex + dx;
        fy += fv * k.ey + dy;
        tq += k.rx * dy - k.ry * dx;  // r x F (only the deviatoric part has a moment)
        if constexpr (kDamped) {
          const double wij = 0.5 * (om[i] + om[j]);
          const double udx = beta * (v[j].x() - v[i].x() + wij * k.rr0y);
          const double udy = beta * (v[j].y() - v[i].y() - wij * k.rr0x);
          const double gv = b.a * (pdi + out.pressure_damp[j]);
          const double ude = udx * k.ex + udy * k.ey;
          const double hx = b.b * (udx + k.ex * ude);
          const double hy = b.b * (udy + k.ey * ude);
          gx += gv * k.ex + hx;
          gy += gv * k.ey + hy;
          tg += k.rx * hy - k.ry * hx;
        }
      }
      const double vol = ps.volume[i];
      out.force[i] = Vec2(vol * fx, vol * fy);
      out.torque[i] = 0.5 * vol * tq;
      if constexpr (kDamped) {
        out.force_damp[i] = Vec2(vol * gx, vol * gy);
        out.torque_damp[i] = 0.5 * vol * tg;
      }
    }
  }
}

void MpsElasticOperator::strain_stress(const ParticleSet& ps, std::vector<double>& strain,
                                       std::vector<double>& stress) const {
  const auto n = static_cast<std::int64_t>(ps.size());
  strain.assign(3 * ps.size(), 0.0);
  stress.assign(4 * ps.size(), 0.0);
  for (std::int64_t i = 0; i < n; ++i) {
    half_cos_[i] = std::cos(0.5 * ps.theta[i]);
    half_sin_[i] = std::sin(0.5 * ps.theta[i]);
  }
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    double exx = 0.0, eyy = 0.0, exy = 0.0;
    for (std::int64_t q = offset_[i]; q < offset_[i + 1]; ++q) {
      const Bond& b = bonds_[q];
      const std::int32_t j = b.j;
      const PairKinematics k =
          periodic_.enabled
              ? pair_kinematics<true>(ps.x[i], ps.x[j], half_cos_[i], half_sin_[i], half_cos_[j],
                                      half_sin_[j], b, periodic_)
              : pair_kinematics<false>(ps.x[i], ps.x[j], half_cos_[i], half_sin_[i],
                                       half_cos_[j], half_sin_[j], b, periodic_);
      // d/n0 w eps_ij = a (u (x) e + e (x) u) / 2
      exx += b.a * k.ux * k.ex;
      eyy += b.a * k.uy * k.ey;
      exy += 0.5 * b.a * (k.ux * k.ey + k.uy * k.ex);
    }
    const double dn = d_over_n0_[i];
    exx *= dn;
    eyy *= dn;
    exy *= dn;
    const double tr = exx + eyy;
    strain[3 * i + 0] = exx;
    strain[3 * i + 1] = eyy;
    strain[3 * i + 2] = exy;
    stress[4 * i + 0] = lambda_[i] * tr + 2.0 * mu_[i] * exx;
    stress[4 * i + 1] = lambda_[i] * tr + 2.0 * mu_[i] * eyy;
    stress[4 * i + 2] = 2.0 * mu_[i] * exy;
    stress[4 * i + 3] = lambda_[i] * tr;
  }
}

double MpsElasticOperator::strain_energy(const ParticleSet& ps) const {
  std::vector<double> e;
  particle_strain_energy(ps, e);
  return deterministic_sum(e);
}

void MpsElasticOperator::particle_strain_energy(const ParticleSet& ps,
                                                std::vector<double>& e) const {
  const auto n = static_cast<std::int64_t>(ps.size());
  e.resize(ps.size());
  for (std::int64_t i = 0; i < n; ++i) {
    half_cos_[i] = std::cos(0.5 * ps.theta[i]);
    half_sin_[i] = std::sin(0.5 * ps.theta[i]);
  }
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    double th = 0.0, dev = 0.0;
    for (std::int64_t q = offset_[i]; q < offset_[i + 1]; ++q) {
      const Bond& b = bonds_[q];
      const std::int32_t j = b.j;
      const PairKinematics k =
          periodic_.enabled
              ? pair_kinematics<true>(ps.x[i], ps.x[j], half_cos_[i], half_sin_[i], half_cos_[j],
                                      half_sin_[j], b, periodic_)
              : pair_kinematics<false>(ps.x[i], ps.x[j], half_cos_[i], half_sin_[i],
                                       half_cos_[j], half_sin_[j], b, periodic_);
      const double ue = k.ux * k.ex + k.uy * k.ey;
      th += b.a * ue;
      dev += b.b * (k.ux * k.ux + k.uy * k.uy + ue * ue);
    }
    th *= d_over_n0_[i];
    e[i] = ps.volume[i] * (0.5 * lambda_vol_[i] * th * th + 0.25 * dev);
  }
}

}  // namespace embank::solver
