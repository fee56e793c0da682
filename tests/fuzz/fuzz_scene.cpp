// Fuzz target: the scene parser. Any bytes as a scene file: parse_scene either returns a
// valid Scene or throws InputError. A valid scene must print as TOML that parses back to
// the same scene (scene.h: scene_to_toml), and a small rectangles scene must build and run
// a few steps (a RunError, an instability, is an answer too). Any other exception, a crash
// or a sanitizer report is a bug. Built for libFuzzer by scripts/fuzz.sh, and with
// replay_main.cpp for the corpus smoke test in ctest (tests/fuzz/CMakeLists.txt).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "embank/core/error.h"
#include "embank/core/scene.h"
#include "embank/geometry/build.h"
#include "embank/seismic/base_motion.h"
#include "embank/solver/simulation.h"
#include "embank/solver/water.h"

namespace {

/// Sites the domain could hold: small enough to build and step in a fuzz iteration.
bool small(const embank::Scene& s) {
  const double area = (s.domain.x_max - s.domain.x_min) * (s.domain.y_max - s.domain.y_min);
  return s.geometry.source == embank::GeometrySource::kRectangles && area / (0.866 * s.lattice.l0 * s.lattice.l0) < 3000.0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  embank::Scene scene;
  try {
    scene = embank::parse_scene(text, "fuzz.toml", "/nonexistent-fuzz-dir");
  } catch (const embank::InputError&) {
    return 0;  // the expected answer to a bad scene
  }
  const std::string toml = embank::scene_to_toml(scene);
  const embank::Scene again = embank::parse_scene(toml, "fuzz-roundtrip.toml", "/nonexistent-fuzz-dir");
  if (embank::scene_to_json(again) != embank::scene_to_json(scene)) std::abort();  // the round trip lost something
  if (!small(scene)) return 0;
  try {
    embank::geometry::BuiltScene built = embank::geometry::build_scene(scene);
    embank::water::resolve_water(built.scene);
    embank::seismic::resolve_motions(built.scene);
    embank::solver::Simulation sim(built.scene, built.lattice);
    for (int k = 0; k < 5; ++k) sim.step(false, true);
  } catch (const embank::InputError&) {
  } catch (const embank::RunError&) {
  }
  return 0;
}
