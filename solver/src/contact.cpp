#include "embank/solver/contact.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

namespace embank::solver {

ContactModel::ContactModel(const ContactSpec& spec, const std::vector<double>& youngs, double l0,
                           const PeriodicX& periodic, const ParticleSet& ps)
    : spec_(spec), youngs_(youngs), periodic_(periodic) {
  dc_ = spec.distance_ratio * l0;
  skin_ = 0.3 * dc_;
  // Viscous damping ratio of a linear spring-dashpot with restitution e.
  const double le = std::log(spec.restitution);
  zeta_ = spec.restitution >= 1.0 ? 0.0 : -le / std::sqrt(std::numbers::pi * std::numbers::pi + le * le);
  mu_ = std::tan(spec.friction_angle * std::numbers::pi / 180.0);
  mu_r_ = spec.spin ? spec.rolling_friction : 0.0;
  rolling_radius_ = 0.25 * dc_;
  energy_.assign(ps.size(), 0.0);
  lost_.assign(ps.size(), 0.0);
  damp_.assign(ps.size(), Vec2::Zero());
  damp_power_.assign(ps.size(), 0.0);
  damp_step_.assign(ps.size(), 0.0);
  count_.assign(ps.size(), 0);
  overlap_.assign(ps.size(), 0.0);
}

double ContactModel::max_overlap() const {
  double m = 0.0;
  for (double o : overlap_) m = std::max(m, o);
  return m / dc_;
}

void ContactModel::rebuild(const ParticleSet& ps, const MpsElasticOperator& bonds) {
  const auto t0 = std::chrono::steady_clock::now();
  const NeighborRows near = find_neighbors(ps.x, dc_ + skin_, periodic_);
  const std::size_t n = ps.size();
  std::vector<std::int64_t> offset(n + 1, 0);
  std::vector<std::int32_t> nbr;
  std::vector<double> xi, roll;
  const bool rolling = mu_r_ > 0.0;
  nbr.reserve(near.index.size() / 4);
  const auto& boff = bonds.offset();
  const auto& bl = bonds.bonds();
  for (std::size_t i = 0; i < n; ++i) {
    // Merge the sorted candidate row with the sorted bond row: skip live bonds.
    auto q = boff[i];
    auto old = offset_.empty() ? 0 : offset_[i];
    const auto old_end = offset_.empty() ? 0 : offset_[i + 1];
    for (auto k = near.offset[i]; k < near.offset[i + 1]; ++k) {
      const std::int32_t j = near.index[static_cast<std::size_t>(k)];
      if (!ps.is_soil(i) && !ps.is_soil(static_cast<std::size_t>(j))) continue;  // wall-wall
      while (q < boff[i + 1] && bl[static_cast<std::size_t>(q)].j < j) ++q;
      if (q < boff[i + 1] && bl[static_cast<std::size_t>(q)].j == j && bonds.bond_alive(static_cast<std::size_t>(q))) {
        continue;
      }
      // Keep the springs of a pair that was already a candidate.
      while (old < old_end && nbr_[static_cast<std::size_t>(old)] < j) ++old;
      const bool was = old < old_end && nbr_[static_cast<std::size_t>(old)] == j;
      nbr.push_back(j);
      xi.push_back(was ? xi_[static_cast<std::size_t>(old)] : 0.0);
      if (rolling) roll.push_back(was ? roll_[static_cast<std::size_t>(old)] : 0.0);
    }
    offset[i + 1] = static_cast<std::int64_t>(nbr.size());
  }
  offset_ = std::move(offset);
  nbr_ = std::move(nbr);
  xi_ = std::move(xi);
  roll_ = std::move(roll);
  x_built_ = ps.x;
  stale_ = false;
  ++rebuilds_;
  rebuild_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void ContactModel::compute(const ParticleSet& ps, const MpsElasticOperator& bonds, double dt,
                           std::vector<Vec2>& force, std::vector<double>& torque) {
  const auto n = static_cast<std::int64_t>(ps.size());
  if (!stale_) {
    double worst = 0.0;
    for (std::int64_t i = 0; i < n; ++i) worst = std::max(worst, (ps.x[i] - x_built_[i]).squaredNorm());
    if (4.0 * worst > skin_ * skin_) stale_ = true;
  }
  if (stale_) rebuild(ps, bonds);
  if (!spec_.spin) {
    sum_contacts<false, false>(ps, dt, force, torque);
  } else if (mu_r_ > 0.0) {
    sum_contacts<true, true>(ps, dt, force, torque);
  } else {
    sum_contacts<true, false>(ps, dt, force, torque);
  }
}

template <bool kSpin, bool kRolling>
void ContactModel::sum_contacts(const ParticleSet& ps, double dt, std::vector<Vec2>& force,
                                std::vector<double>& torque) {
  const auto n = static_cast<std::int64_t>(ps.size());
  const double dc = dc_, mu = mu_, zeta = zeta_, mu_r = mu_r_, rr = rolling_radius_;
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    Vec2 f = Vec2::Zero(), fd = Vec2::Zero();
    double tq = 0.0, en = 0.0, lost = 0.0, deepest = 0.0;
    std::int32_t touching = 0;
    for (auto k = offset_[i]; k < offset_[i + 1]; ++k) {
      const std::int32_t j = nbr_[static_cast<std::size_t>(k)];
      double& xi = xi_[static_cast<std::size_t>(k)];
      double rx = ps.x[j].x() - ps.x[i].x();
      rx = periodic_.wrap(rx);
      const double ry = ps.x[j].y() - ps.x[i].y();
      const double d = std::sqrt(rx * rx + ry * ry);
      const bool apart = d >= dc || d <= 0.0;
      // Most candidates are apart with relaxed springs: they need no pair constants.
      if (apart && xi == 0.0 && (!kRolling || roll_[static_cast<std::size_t>(k)] == 0.0)) continue;
      // Pair constants: harmonic mean of E, effective mass (a wall is infinitely heavy).
      const double ei = youngs_[static_cast<std::size_t>(ps.material[i])];
      const double ej = youngs_[static_cast<std::size_t>(ps.material[j])];
      const double kn = spec_.stiffness_factor * 2.0 * ei * ej / (ei + ej);
      const double kt = spec_.tangential_ratio * kn;
      const double kr = kRolling ? rolling_stiffness(kn) : 0.0;
      if (apart) {
        // Out of touch: the springs let go of their energy.
        lost += 0.5 * 0.5 * kt * xi * xi;
        xi = 0.0;
        if constexpr (kRolling) {
          double& th = roll_[static_cast<std::size_t>(k)];
          lost += 0.5 * 0.5 * kr * th * th;
          th = 0.0;
        }
        continue;
      }
      ++touching;
      const double nx = rx / d, ny = ry / d, tx = -ny, ty = nx;
      const double delta = dc - d;
      deepest = std::max(deepest, delta);
      const double vx = ps.v[j].x() - ps.v[i].x(), vy = ps.v[j].y() - ps.v[i].y();
      const double vn = vx * nx + vy * ny;
      // The slip rate of the contact points, d/2 out from each centre along +-n: the spins
      // (counter-clockwise) move i's point by +w_i d/2 t and j's by -w_j d/2 t.
      const double vt = vx * tx + vy * ty - (kSpin ? 0.5 * d * (ps.omega[i] + ps.omega[j]) : 0.0);
      const bool wi = !ps.is_soil(static_cast<std::size_t>(i)), wj = !ps.is_soil(static_cast<std::size_t>(j));
      const double meff = wi ? ps.mass[j] : wj ? ps.mass[i] : ps.mass[i] * ps.mass[j] / (ps.mass[i] + ps.mass[j]);
      const double cn = 2.0 * zeta * std::sqrt(meff * kn);
      // Linear spring-dashpot, not clamped at zero: the dashpot may pull briefly at the end
      // of a rebound, which is what makes the restitution exactly e for a single contact
      // (clamping would raise it). Its dissipation is minus its work, booked after the
      // update (book_dashpots).
      const double fn = kn * delta - cn * vn;
      fd += Vec2(cn * vn * nx, cn * vn * ny);
      const double trial = xi + vt * dt;
      double ft = kt * trial;
      const double limit = mu * std::max(fn, 0.0);
      if (std::abs(ft) > limit) {
        ft = std::copysign(limit, ft);
        const double kept = ft / kt;
        // The slip trial - kept under the mean of the spring force before and after,
        // k_t (xi + kept) / 2: the leapfrog update's work of the spring over the step, so
        // that in steady sliding the loss is the friction force times the slip. (The drop
        // of the spring energy, k_t (trial^2 - kept^2) / 2, adds k_t slip^2 / 2 per step,
        // a loss the motion never pays: first order in dt, measured in a mass that breaks
        // up into sliding grains.) Half on each directed entry.
        lost += 0.5 * 0.5 * kt * (xi + kept) * (trial - kept);
        xi = kept;
      } else {
        xi = trial;
      }
      en += 0.5 * 0.5 * (kn * delta * delta + kt * xi * xi);
      f += Vec2(-fn * nx + ft * tx, -fn * ny + ft * ty);
      // The force ft t at i's contact point, (d/2) n from its centre: moment (d/2) ft. The
      // pair's moments cancel the moment of the pair of forces, so angular momentum is kept.
      if constexpr (kSpin) tq += 0.5 * d * ft;
      if constexpr (kRolling) {
        // Rolling spring on the relative rotation, the same slip rule as the tangential one.
        double& th = roll_[static_cast<std::size_t>(k)];
        const double trial_r = th + (ps.omega[i] - ps.omega[j]) * dt;
        double kept_r = trial_r;
        const double limit_r = mu_r * rr * std::max(fn, 0.0);
        if (kr * std::abs(trial_r) > limit_r) {
          kept_r = std::copysign(limit_r / kr, trial_r);
          lost += 0.5 * 0.5 * kr * (th + kept_r) * (trial_r - kept_r);
        }
        th = kept_r;
        en += 0.5 * 0.5 * kr * th * th;
        tq -= kr * th;
      }
    }
    force[static_cast<std::size_t>(i)] += f;
    if constexpr (kSpin) torque[static_cast<std::size_t>(i)] += tq;
    damp_[static_cast<std::size_t>(i)] = fd;
    damp_power_[static_cast<std::size_t>(i)] = fd.dot(ps.v[static_cast<std::size_t>(i)]);
    energy_[static_cast<std::size_t>(i)] = en;
    lost_[static_cast<std::size_t>(i)] += lost;
    count_[static_cast<std::size_t>(i)] = touching;
    overlap_[static_cast<std::size_t>(i)] = deepest;
  }
}

void ContactModel::book_dashpots(const ParticleSet& ps, double dt) {
  const auto n = static_cast<std::int64_t>(ps.size());
#pragma omp parallel for schedule(static) if (n >= kParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    damp_step_[k] = -0.5 * dt * (damp_power_[k] + damp_[k].dot(ps.v[k]));
    lost_[k] += damp_step_[k];
  }
}

double ContactModel::last_dashpot_loss() const { return deterministic_sum(damp_step_); }

double ContactModel::spring_energy() const { return deterministic_sum(energy_); }
double ContactModel::dissipated() const { return deterministic_sum(lost_); }

double ContactModel::stable_dt(const ParticleSet& ps) const {
  double kmax = 0.0, mmin = 1e300;
  for (double e : youngs_) kmax = std::max(kmax, spec_.stiffness_factor * e);
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.is_soil(i)) mmin = std::min(mmin, ps.mass[i]);
  // Two equal soil particles: m_eff = m/2; against a wall: m. The lighter bound governs.
  const double w = std::sqrt(kmax / (0.5 * mmin));
  double dt = 0.9 * (2.0 / w) * (std::sqrt(1.0 + zeta_ * zeta_) - zeta_);
  if (spec_.spin) {
    // The tangential spring moves both centres and both contact points, d_c/2 out from
    // spins of inertia I: w_t^2 = k_t (2/m + 2 (d_c/2)^2 / I) for two equal particles. The
    // rolling spring on the two spins: w_r^2 = k_r 2 / I. Both undamped; their sum bounds
    // the coupled mode.
    double imin = 1e300;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.is_soil(i)) imin = std::min(imin, ps.inertia[i]);
    const double kt = spec_.tangential_ratio * kmax;
    const double kr = rolling_stiffness(kmax);
    const double w2 = kt * (2.0 / mmin + 0.5 * dc_ * dc_ / imin) + 2.0 * kr / imin;
    dt = std::min(dt, 0.9 * 2.0 / std::sqrt(w2));
  }
  return dt;
}

template <class Archive, class Self>
void ContactModel::fields(Archive& a, Self& self) {
  a.io(self.stale_);
  a.io(self.rebuilds_);
  a.io(self.x_built_);
  a.io(self.offset_);
  a.io(self.nbr_);
  a.io(self.xi_);
  a.io(self.roll_);
  a.io(self.energy_);
  a.io(self.lost_);
  a.io(self.damp_);
  a.io(self.damp_power_);
  a.io(self.damp_step_);
  a.io(self.count_);
  a.io(self.overlap_);
}

void ContactModel::save(StateWriter& w) const { fields(w, *this); }

void ContactModel::load(StateReader& r) { fields(r, *this); }

}  // namespace embank::solver
