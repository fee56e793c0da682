#include "embank/solver/material.h"

#include <cmath>
#include <stdexcept>

namespace embank::solver {
namespace {

class LinearElastic final : public MaterialModel {
 public:
  std::string name() const override { return "linear_elastic"; }
  std::vector<std::string> state_variables() const override { return {}; }
  bool elastic() const override { return true; }
  void update(const MaterialBatch& b, PlasticState&) const override {
    for (std::int64_t i = b.begin; i < b.end; ++i) {
      if (b.particle_material[i] != b.material) continue;
      for (int c = 0; c < 3; ++c) b.plastic_stress[3 * i + c] = 0.0;
    }
  }
};

/// Drucker-Prager, perfectly plastic, with the closed-form return of drucker_prager.h.
/// Strain: eps^e = R^T eps R - eps^p in the particle's reference frame (R = R(theta_i)),
/// plane strain (total eps_zz = 0, so eps^e_zz = -eps^p_zz).
class DruckerPragerModel final : public MaterialModel {
 public:
  explicit DruckerPragerModel(const MaterialParameters& p)
      : lambda_(p.youngs_modulus * p.poisson_ratio / ((1 + p.poisson_ratio) * (1 - 2 * p.poisson_ratio))),
        mu_(p.youngs_modulus / (2 * (1 + p.poisson_ratio))),
        bulk_(lambda_ + 2.0 * mu_ / 3.0),
        dp_(drucker_prager_fit(p.cohesion, p.friction_angle, p.dilatancy_angle, p.fit)) {}

  std::string name() const override { return "drucker_prager"; }
  std::vector<std::string> state_variables() const override {
    return {"plastic_strain", "equivalent", "dissipation", "tensile"};
  }
  bool elastic() const override { return false; }

  void update(const MaterialBatch& b, PlasticState& st) const override {
    for (std::int64_t i = b.begin; i < b.end; ++i) {
      if (b.particle_material[i] != b.material) continue;
      const double c = b.rotation != nullptr ? b.rotation[2 * i] : std::cos(b.theta[i]);
      const double s = b.rotation != nullptr ? b.rotation[2 * i + 1] : std::sin(b.theta[i]);
      // Total strain to the reference frame: R^T eps R.
      const double exx = b.strain[3 * i], eyy = b.strain[3 * i + 1], exy = b.strain[3 * i + 2];
      const double rxx = c * c * exx + 2 * c * s * exy + s * s * eyy;
      const double ryy = s * s * exx - 2 * c * s * exy + c * c * eyy;
      const double rxy = (c * c - s * s) * exy + c * s * (eyy - exx);
      double* ep = &st.plastic_strain[4 * static_cast<std::size_t>(i)];
      const double e_xx = rxx - ep[0], e_yy = ryy - ep[1], e_xy = rxy - ep[2], e_zz = -ep[3];
      const double tr = e_xx + e_yy + e_zz;
      const Stress4<double> trial{lambda_ * tr + 2 * mu_ * e_xx, lambda_ * tr + 2 * mu_ * e_yy, 2 * mu_ * e_xy,
                                  lambda_ * tr + 2 * mu_ * e_zz};
      // Excess pore pressure: the return on the effective stress sigma + du I, then back;
      // a liquefied particle keeps at least its residual strength (a cylinder).
      const double du = st.excess.empty() ? 0.0 : st.excess[i];
      DpReturn<double> r;
      const DruckerPragerParameters* used = &dp_;
      DruckerPragerParameters cylinder;
      if (du == 0.0) {
        r = dp_return_map(trial, bulk_, mu_, dp_);
      } else {
        const Stress4<double> eff{trial.xx + du, trial.yy + du, trial.xy, trial.zz + du};
        if (dp_.kappa - dp_.alpha * (eff.xx + eff.yy + eff.zz) < st.residual[i]) {
          cylinder.kappa = st.residual[i];
          used = &cylinder;
        }
        r = dp_return_map(eff, bulk_, mu_, *used);
      }
      st.tensile[i] = r.apex ? 1 : 0;
      st.yielding[i] = r.plastic ? 1 : 0;
      {
        const auto& q = r.stress;  // effective
        const double i1 = q.xx + q.yy + q.zz;
        const double f = dp_yield_function(q, *used);
        const double sj2 = f + used->kappa - used->alpha * i1;  // sqrt(J2)
        st.yield_ratio[i] = f / (used->kappa + used->alpha * std::abs(i1) + sj2 + 1e-300);
      }
      if (du != 0.0) {
        r.stress.xx -= du;
        r.stress.yy -= du;
        r.stress.zz -= du;
      }
      if (r.plastic) {
        // d eps^p = C^-1 (sigma_trial - sigma): exact consistency with the returned stress.
        const double dxx = trial.xx - r.stress.xx, dyy = trial.yy - r.stress.yy, dxy = trial.xy - r.stress.xy,
                     dzz = trial.zz - r.stress.zz;
        const double dmean = (dxx + dyy + dzz) / 3.0;
        const double pxx = (dxx - dmean) / (2 * mu_) + dmean / (3 * bulk_);
        const double pyy = (dyy - dmean) / (2 * mu_) + dmean / (3 * bulk_);
        const double pzz = (dzz - dmean) / (2 * mu_) + dmean / (3 * bulk_);
        const double pxy = dxy / (2 * mu_);
        ep[0] += pxx;
        ep[1] += pyy;
        ep[2] += pxy;
        ep[3] += pzz;
        const double pm = (pxx + pyy + pzz) / 3.0;
        const double dev2 = (pxx - pm) * (pxx - pm) + (pyy - pm) * (pyy - pm) + (pzz - pm) * (pzz - pm) + 2 * pxy * pxy;
        st.equivalent[i] += std::sqrt(2.0 / 3.0 * dev2);
        st.dissipation[i] += b.volume[i] * (r.stress.xx * pxx + r.stress.yy * pyy + 2 * r.stress.xy * pxy +
                                            r.stress.zz * pzz);
      }
      if (!st.shear.empty()) {
        const auto& q = r.stress;
        st.shear[3 * i] = (c * c - s * s) * q.xy + c * s * (q.xx - q.yy);
        st.shear[3 * i + 1] = s * s * q.xx + 2 * c * s * q.xy + c * c * q.yy;
        st.shear[3 * i + 2] = (q.xx + q.yy + q.zz) / 3.0;
      }
      // Plastic stress C : eps^p, back to the current frame: R sigma^p R^T.
      const double trp = ep[0] + ep[1] + ep[3];
      const double sxx = lambda_ * trp + 2 * mu_ * ep[0], syy = lambda_ * trp + 2 * mu_ * ep[1], sxy = 2 * mu_ * ep[2];
      b.plastic_stress[3 * i + 0] = c * c * sxx - 2 * c * s * sxy + s * s * syy;
      b.plastic_stress[3 * i + 1] = s * s * sxx + 2 * c * s * sxy + c * c * syy;
      b.plastic_stress[3 * i + 2] = (c * c - s * s) * sxy + c * s * (sxx - syy);
    }
  }

 private:
  double lambda_, mu_, bulk_;
  DruckerPragerParameters dp_;
};

}  // namespace

std::vector<std::string> material_model_names() { return {"linear_elastic", "drucker_prager"}; }

std::unique_ptr<MaterialModel> make_material_model(const MaterialParameters& p) {
  if (p.model == "linear_elastic") return std::make_unique<LinearElastic>();
  if (p.model == "drucker_prager") return std::make_unique<DruckerPragerModel>(p);
  throw std::invalid_argument("unknown material model '" + p.model + "'");
}

}  // namespace embank::solver
