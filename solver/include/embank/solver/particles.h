#pragma once
// Particle state as a struct of arrays, owned by ParticleSet. Index = particle id.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace embank::solver {

using Vec2 = Eigen::Vector2d;

enum class ParticleKind : std::int32_t { kSoil = 0, kWall = 1 };

/// Time levels follow the leapfrog form of the paper's position Verlet (13)-(16): positions
/// and rotations at step n, velocities and spins at n - 1/2 (the backward difference (14)).
struct ParticleSet {
  // Static.
  std::vector<Vec2> x0;               ///< initial (lattice) position [m]
  std::vector<ParticleKind> kind;
  std::vector<std::int32_t> material;  ///< index into the model's materials
  std::vector<std::int32_t> zone;      ///< body index, or bodies + wall index for walls
  std::vector<std::int32_t> wall;      ///< wall index for wall particles, -1 for soil
  std::vector<double> volume;          ///< [m2] (per metre out of plane)
  std::vector<double> mass;            ///< [kg/m]
  std::vector<double> inertia;         ///< rotational inertia m l0^2 / 6 [kg m2/m]

  // Kinematics.
  std::vector<Vec2> x;       ///< position at n [m]
  std::vector<Vec2> v;       ///< velocity at n - 1/2 [m/s]
  std::vector<double> theta; ///< rotation angle at n [rad], counter-clockwise
  std::vector<double> omega; ///< spin at n - 1/2 [rad/s]
  std::vector<Vec2> x_ref;   ///< reference for reported displacement (x0, or the geostatic end)

  std::size_t size() const { return x.size(); }
  bool is_soil(std::size_t i) const { return kind[i] == ParticleKind::kSoil; }

  /// Appends a particle at rest at its lattice position.
  void add(const Vec2& pos, ParticleKind k, std::int32_t mat, std::int32_t zn,
           std::int32_t wall_index, double vol, double m, double inert);
};

}  // namespace embank::solver
