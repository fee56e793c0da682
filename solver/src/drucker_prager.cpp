#include "embank/solver/drucker_prager.h"

#include <numbers>

namespace embank::solver {

DruckerPragerParameters drucker_prager_fit(double c, double phi_deg, double psi_deg, DpFit fit) {
  const double deg = std::numbers::pi / 180.0;
  const double sp = std::sin(phi_deg * deg), cp = std::cos(phi_deg * deg);
  const double ss = std::sin(psi_deg * deg);
  const double s3 = std::sqrt(3.0);
  DruckerPragerParameters p;
  switch (fit) {
    case DpFit::kOuter:
      p.alpha = 2.0 * sp / (s3 * (3.0 - sp));
      p.kappa = 6.0 * c * cp / (s3 * (3.0 - sp));
      p.beta = 2.0 * ss / (s3 * (3.0 - ss));
      break;
    case DpFit::kInner:
      p.alpha = 2.0 * sp / (s3 * (3.0 + sp));
      p.kappa = 6.0 * c * cp / (s3 * (3.0 + sp));
      p.beta = 2.0 * ss / (s3 * (3.0 + ss));
      break;
    case DpFit::kPlaneStrain: {
      const double tp = std::tan(psi_deg * deg);
      p.beta = tp / std::sqrt(9.0 + 12.0 * tp * tp);
      const double root = std::sqrt(1.0 - 3.0 * p.beta * p.beta);
      p.alpha = sp / (3.0 * (root + p.beta * sp));
      p.kappa = c * cp * (1.0 - 3.0 * p.alpha * p.beta) / root;
      break;
    }
  }
  return p;
}

}  // namespace embank::solver
