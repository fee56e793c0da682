#include "fracture.h"

#include <cstdint>
#include <vector>

namespace embank::solver {

void Fracture::end_of_step(SolverState& s, StepContext& c) {
  const ParticleSet& ps = s.ps;
  const PlasticState& plastic = s.materials->state();
  bool any = false;
  for (std::size_t i = 0; i < ps.size() && !any; ++i) any = plastic.tensile[i] != 0;
  if (any) {
    std::vector<std::uint8_t> failing(plastic.tensile);
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const auto m = static_cast<std::size_t>(ps.material[i]);
      if (!s.scene.materials[m].cutting) failing[i] = 0;
    }
    const double before = s.op->strain_energy(ps, &plastic);
    const std::size_t cut = s.op->cut_stretched_bonds(
        ps, failing, &s.materials->plastic_hook(), s.contact ? s.contact->contact_distance() : 0.0);
    if (cut > 0) {
      s.bonds_cut += cut;
      if (s.contact) s.contact->invalidate();
      loss_ += before - s.op->strain_energy(ps, &plastic);
    }
  }
  s.times.fracture += c.lap();
}

void Fracture::begin_stage(SolverState&, bool) { loss_ = 0.0; }

void Fracture::add_energy(const SolverState&, EnergyState& e) const { e.fracture_loss = loss_; }

}  // namespace embank::solver
