#pragma once
// Scene pieces shared by the solver tests: a material, a soil layer on a base wall, a
// named stage (the name the scene loader would give it), a block, and a block over a floor.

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

/// A block of soil (E = 10 MPa, nu = 0.3, 1800 kg/m3) `width` x `height` at spacing l0 with
/// its corner at the origin, in a domain ten times its size, without gravity.
inline Scene block_scene(double width, double height, double l0) {
  Scene s;
  s.lattice.l0 = l0;
  MaterialSpec m;
  m.name = "soil";
  m.youngs_modulus = 1e7;
  m.poisson_ratio = 0.3;
  m.density = 1800.0;
  s.materials.push_back(m);
  s.domain = {-10 * width, 10 * width, -10 * height, 10 * height, false};
  BodySpec b;
  b.name = "block";
  b.material = "soil";
  b.x_min = 0.0;
  b.x_max = width;
  b.y_min = 0.0;
  b.y_max = height;
  s.bodies.push_back(b);
  s.physics.gravity = {0.0, 0.0};
  s.time.duration = 1.0;
  return s;
}

/// A block of `width` x `height` at l0 = 0.05 m with its base at y0 above a floor wall
/// (x from -0.5 m to floor_end) of the same material, contact on with restitution e,
/// friction 30 deg, without gravity.
inline Scene block_over_floor(double e, double width, double height, double y0, double floor_end, LatticeType type) {
  Scene s = block_scene(width, height, 0.05);
  s.lattice.type = type;
  s.bodies[0].y_min = y0;
  s.bodies[0].y_max = y0 + height;
  s.contact.mode = ContactMode::kOn;
  s.contact.restitution = e;
  s.contact.stiffness_factor = 0.02;
  s.contact.friction_angle = 30.0;
  WallSpec floor;
  floor.name = "floor";
  floor.material = "soil";
  floor.x_min = -0.5;
  floor.x_max = floor_end;
  floor.y_min = -0.2;
  floor.y_max = 0.0;
  s.walls.push_back(floor);
  return s;
}

}  // namespace embank::solver::testing
