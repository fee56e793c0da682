#pragma once
// Scene pieces shared by the solver tests: a material, a soil layer on a base wall, a
// named stage (the name the scene loader would give it).

#include <string>

#include "embank/core/scene.h"

namespace embank::solver::testing {

/// A material with the scene defaults besides these.
inline MaterialSpec make_material(const std::string& name, const std::string& model, double e,
                                  double nu, double rho, double c = 0.0, double phi = 0.0) {
  MaterialSpec m;
  m.name = name;
  m.model = model;
  m.youngs_modulus = e;
  m.poisson_ratio = nu;
  m.density = rho;
  m.cohesion = c;
  m.friction_angle = phi;
  return m;
}

/// A soil layer 6 m x 3 m of `material` (its name must be "soil") at spacing l0 on a base
/// wall 4 l0 thick of the same material driven by `motion`, in a 40 m x 20 m domain,
/// without gravity, damping, sides or monitors.
inline Scene soil_layer(double l0, const MaterialSpec& material, const MotionSpec& motion) {
  Scene s;
  s.lattice.l0 = l0;
  s.materials.push_back(material);
  s.domain = {-20.0, 20.0, -10.0, 10.0, false};
  BodySpec b;
  b.name = "layer";
  b.material = "soil";
  b.x_min = -3.0;
  b.x_max = 3.0;
  b.y_min = 0.0;
  b.y_max = 3.0;
  s.bodies.push_back(b);
  WallSpec w;
  w.name = "base";
  w.material = "soil";
  w.x_min = -3.0;
  w.x_max = 3.0;
  w.y_min = -4.0 * l0;
  w.y_max = 0.0;
  w.motion = motion;
  s.walls.push_back(w);
  s.physics.gravity = {0.0, 0.0};
  return s;
}

/// A stage of `type` with the scene defaults, named "geostatic", "dynamic" or "settle".
inline StageSpec stage(StageType type, double duration) {
  StageSpec st;
  st.type = type;
  st.name = type == StageType::kDynamic  ? "dynamic"
            : type == StageType::kSettle ? "settle"
                                         : "geostatic";
  st.duration = duration;
  return st;
}

}  // namespace embank::solver::testing
