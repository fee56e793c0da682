#pragma once
// DEM contact between particles that are not bonded (never were, or whose bond was cut),
// after Cundall and Strack (1979): a normal spring k_n with a dashpot c_n set by the
// coefficient of restitution, a tangential spring k_t with Coulomb friction, between discs
// of diameter d_c (the contact distance). Walls are particles too, so contact against walls
// needs nothing extra. With `spin` the tangential force acts at the contact point, half the
// distance out: it turns both spins, and the slip is that of the contact points. A rolling
// spring on the relative rotation, capped at mu_r R_r F_n (Ai et al. 2011, their type C
// without its dashpot), then resists rolling. Pairs are found on a Verlet list (contact distance + skin), rebuilt
// when a particle has moved more than half the skin or a bond was cut.
//
// Gather style like the bond kernel: each particle sums its own contacts; the tangential
// spring of a pair is kept on both directed entries and updated by the same odd-symmetric
// formula, so the two copies stay exact mirrors and forces are exactly antisymmetric.

#include <cstdint>
#include <vector>

#include "embank/core/scene.h"
#include "embank/solver/mps_elastic.h"
#include "embank/solver/neighbors.h"
#include "embank/solver/particles.h"
#include "embank/solver/state_io.h"

namespace embank::solver {

class ContactModel {
 public:
  /// `youngs` per material [Pa]; the normal stiffness of a pair is
  /// k_n = stiffness_factor x the harmonic mean of the two particles' E [N/m per m].
  ContactModel(const ContactSpec& spec, const std::vector<double>& youngs, double l0,
               const PeriodicX& periodic, const ParticleSet& ps);

  /// Adds the contact forces at x(n) (dashpot on the rates at n - 1/2) to `force`, and with
  /// spin their moments to `torque`, and advances the tangential and rolling springs by dt,
  /// booking the friction's loss. Call once per step, then book_dashpots after the update.
  void compute(const ParticleSet& ps, const MpsElasticOperator& bonds, double dt, std::vector<Vec2>& force,
               std::vector<double>& torque);
  /// Books the dashpots' loss of the step: minus the power of the dashpot forces of the last
  /// compute at the centred velocities (v(n - 1/2) + v(n + 1/2)) / 2, the rate at which the
  /// leapfrog update lets them work. Call after the update, with the walls' particles moved.
  void book_dashpots(const ParticleSet& ps, double dt);
  /// The dashpots' loss booked by the last book_dashpots [J/m]: half of it belongs after
  /// t_n, like the other losses the energy record centres on t_n.
  double last_dashpot_loss() const;

  /// Forces a rebuild of the pair list at the next compute (after bonds were cut).
  void invalidate() { stale_ = true; }

  /// Energy in the contact springs now, and dissipated so far (dashpots, friction) [J/m].
  double spring_energy() const;
  double dissipated() const;
  /// Contacts in touch at each particle after the last compute.
  const std::vector<std::int32_t>& contact_count() const { return count_; }
  std::size_t rebuilds() const { return rebuilds_; }
  /// Wall time spent so far rebuilding the pair list (neighbour search and merge) [s].
  double rebuild_seconds() const { return rebuild_seconds_; }
  /// Largest overlap (d_c - d) / d_c of a touching pair in the last compute.
  double max_overlap() const;

  /// The largest stable step of the contact springs with their dashpots:
  /// 0.9 (2/w)(sqrt(1 + z^2) - z), w = sqrt(k_n / m_eff) of the stiffest, lightest pair; with
  /// spin also 0.9 (2/w) of the undamped tangential and rolling springs on the spins.
  double stable_dt(const ParticleSet& ps) const;

  double contact_distance() const { return dc_; }

  /// The pair list, its springs and the per-particle sums for a checkpoint; load restores
  /// them into a model built from the same scene.
  void save(StateWriter& w) const;
  void load(StateReader& r);

 private:
  /// The saved state, listed once for save and load (StateWriter::io, StateReader::io).
  template <class Archive, class Self>
  static void fields(Archive& a, Self& self);
  void rebuild(const ParticleSet& ps, const MpsElasticOperator& bonds);
  /// The rolling stiffness of Ai et al. (2011) for a normal stiffness k_n:
  /// k_r = 2.25 k_n mu_r^2 R_r^2 [N m/rad per m].
  double rolling_stiffness(double kn) const { return 2.25 * kn * mu_r_ * mu_r_ * rolling_radius_ * rolling_radius_; }
  /// The pair loop of compute, for contacts through the centres or turning the spins, with
  /// or without the rolling spring.
  template <bool kSpin, bool kRolling>
  void sum_contacts(const ParticleSet& ps, double dt, std::vector<Vec2>& force, std::vector<double>& torque);

  ContactSpec spec_;
  std::vector<double> youngs_;
  PeriodicX periodic_;
  double dc_ = 0.0, skin_ = 0.0, zeta_ = 0.0, mu_ = 0.0, mu_r_ = 0.0;
  double rolling_radius_ = 0.0;  ///< R_r = R_i R_j / (R_i + R_j) of two discs of diameter d_c [m]
  bool stale_ = true;
  std::size_t rebuilds_ = 0;
  double rebuild_seconds_ = 0.0;
  std::vector<Vec2> x_built_;         ///< positions at the last rebuild
  std::vector<std::int64_t> offset_;  ///< candidate rows
  std::vector<std::int32_t> nbr_;
  std::vector<double> xi_;            ///< tangential spring per directed entry [m]
  std::vector<double> roll_;          ///< rolling spring per directed entry, own minus other's rotation [rad] (with rolling friction)
  std::vector<double> energy_;        ///< half the spring energy of each particle's contacts
  std::vector<double> lost_;          ///< dissipated energy attributed to each particle
  std::vector<Vec2> damp_;            ///< dashpot force on each particle at the last compute
  std::vector<double> damp_power_;    ///< its power at the rate of that compute, v(n - 1/2)
  std::vector<double> damp_step_;     ///< each particle's dashpot loss of the last step
  std::vector<std::int32_t> count_;
  std::vector<double> overlap_;       ///< largest overlap of each particle's contacts [m]
};

}  // namespace embank::solver
