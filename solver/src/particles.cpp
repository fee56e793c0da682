#include "embank/solver/particles.h"

namespace embank::solver {

void ParticleSet::add(const Vec2& pos, ParticleKind k, std::int32_t mat, std::int32_t zn,
                      std::int32_t wall_index, double vol, double m, double inert) {
  x0.push_back(pos);
  kind.push_back(k);
  material.push_back(mat);
  zone.push_back(zn);
  wall.push_back(wall_index);
  volume.push_back(vol);
  mass.push_back(m);
  inertia.push_back(inert);
  x.push_back(pos);
  v.push_back(Vec2::Zero());
  theta.push_back(0.0);
  omega.push_back(0.0);
  x_ref.push_back(pos);
}

}  // namespace embank::solver
