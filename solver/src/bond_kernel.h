#pragma once
// The two bond passes of MpsElasticOperator::compute as plain loops over raw arrays, so
// that a vectorised variant (bond_kernel_avx2.cpp, chosen at run time) can sit beside the
// portable one without sharing any inline code compiled for another instruction set.
//
// Each pass fills per-particle sums; MpsElasticOperator finishes them (normalisation, the
// material phase, volumes). The sums of a particle are formed from its own bonds only, so
// the results do not depend on the number of threads. The vectorised variant adds the
// bonds of a row four at a time and uses fused multiply-adds: its sums differ from the
// portable ones by round-off.

#include <cstdint>

namespace embank::solver::kernel {

/// Bond arrays carry this many entries past the last bond, so that a vector load of a
/// row's last bonds stays inside the arrays.
constexpr std::int64_t kPad = 4;

/// Sums of pass 1, per particle: th = sum a (u.e), thd = sum a (du.e) (damped),
/// A = sum a u (x) e as xx, xy, yx, yy (plastic), and with `energy` the deviatoric energy
/// sum b (|u|^2 + (u.e)^2).
constexpr int kSums1 = 7;
/// Sums of pass 2, per particle: f (2), torque, damping force (2), damping torque, and
/// with `energy` the bonded-pair core's energy sum k_core/4 (d_core - |r|)^2 (plastic).
constexpr int kSums2 = 7;

struct Args {
  // Bonds, structure of arrays (CSR rows, kPad entries of padding).
  const std::int64_t* offset = nullptr;
  const double* r0x = nullptr;
  const double* r0y = nullptr;
  const double* a = nullptr;  ///< w / |r0|
  const double* b = nullptr;  ///< k 2 mu d/n0 w / |r0|^2
  const std::int32_t* j = nullptr;
  double* inv = nullptr;  ///< 1 / |r_ij| per bond: written by pass 1, read by pass 2
  // Particles, 4 doubles each (kPad particles of padding).
  const double* state = nullptr;   ///< x, y, cos(theta/2), sin(theta/2)
  const double* rates = nullptr;   ///< damped: v_x, v_y, omega, 0 (the damped field)
  const double* scalars = nullptr;  ///< pass 2: P_i, damping P_i, network share, core stiffness
  const double* divergence = nullptr;  ///< plastic, pass 2: M_i (xx, xy, yx, yy)
  const double* volume = nullptr;
  double period = 0.0;  ///< periodic length in x (periodic variants)
  double beta = 0.0;    ///< damping factor
  double core_distance = 0.0;
  double plastic_dn = 0.0;  ///< d / n0 (interior) of the plastic branch
  bool energy = false;      ///< also sum the strain energy's bond terms
  double* sums1 = nullptr;  ///< kSums1 per particle
  double* sums2 = nullptr;  ///< kSums2 per particle
};

/// Whether this CPU runs the vectorised variant (AVX2 and FMA).
bool vectorised_available();

/// The vectorised passes over the particles [begin, end); the flags select the variant.
void pass1_avx2(const Args& args, bool periodic, bool damped, bool plastic, std::int64_t begin,
                std::int64_t end);
void pass2_avx2(const Args& args, bool periodic, bool damped, bool plastic, std::int64_t begin,
                std::int64_t end);

}  // namespace embank::solver::kernel
