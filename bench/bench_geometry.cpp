// Building section lattices (target: a million particles in under 5 s).
//  BM_BuildSection/N: build_scene() of the levee of scenes/levee (crest 6 m, H 5 m, slopes
//    1:2, 10 m margins, 5 m foundation, base wall) with l0 chosen for about N soil
//    particles: gmsh session, model built through the API and read back, checks, zone
//    filling, walls, Morton order, monitors. What `embank section` and the run path pay.
//  BM_FillSection/N: fill_section() alone on the same outline, without gmsh.
// Counters: particles (soil and wall) and particles_per_s.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "embank/core/scene.h"
#include "embank/geometry/build.h"
#include "embank/geometry/fill.h"
#include "embank/geometry/lattice.h"
#include "embank/geometry/section.h"

namespace {

using namespace embank;
using namespace embank::geometry;

constexpr double kSectionArea = 80.0 + 230.0;  // embankment + foundation [m2]

/// l0 of the hexagonal lattice that puts about n sites in the section.
double l0_for(double n) { return std::sqrt(kSectionArea / n / (std::sqrt(3.0) / 2.0)); }

Scene levee(double l0) {
  const std::string text = R"(format_version = 1
lattice = { l0 = )" + std::to_string(l0) +
                           R"( }
domain = { x_min = -30, x_max = 30, y_min = -10, y_max = 10 }
time = { duration = 0 }
[[materials]]
name = "fill"
E = 2e7
nu = 0.3
density = 1800
[[materials]]
name = "foundation"
E = 5e7
nu = 0.3
density = 1900
[geometry]
source = "section"
base = { material = "foundation" }
[geometry.section]
crest_width = 6
height = 5
slope_left = 2
slope_right = 2
margin_left = 10
margin_right = 10
material = "fill"
[[geometry.section.foundation]]
name = "foundation"
material = "foundation"
thickness = 5
)";
  return parse_scene(text, "bench_levee.toml", ".");
}

void BM_BuildSection(benchmark::State& state) {
  const Scene scene = levee(l0_for(static_cast<double>(state.range(0))));
  std::size_t n = 0;
  for (auto _ : state) {
    const BuiltScene b = build_scene(scene);
    n = b.lattice.size();
    benchmark::DoNotOptimize(b.lattice.position.data());
  }
  state.counters["particles"] = static_cast<double>(n);
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_FillSection(benchmark::State& state) {
  const Scene scene = levee(l0_for(static_cast<double>(state.range(0))));
  const SectionModel model =
      section_model(section_outline(scene.geometry.section), "bench", "geometry.section");
  FillSpec spec;
  spec.type = scene.lattice.type;
  spec.l0 = scene.lattice.l0;
  spec.wall_thickness = scene.lattice.re_ratio * scene.lattice.l0;
  spec.zone_material = {0, 1};
  spec.wall_zone_names = {"base"};
  spec.curve_walls = {{"base", 0, 2, 1}};
  spec.monitors = model.points;
  std::size_t n = 0;
  for (auto _ : state) {
    const SectionLattice s = fill_section(model, spec);
    n = s.lattice.size();
    benchmark::DoNotOptimize(s.lattice.position.data());
  }
  state.counters["particles"] = static_cast<double>(n);
  state.counters["particles_per_s"] =
      benchmark::Counter(static_cast<double>(n) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

BENCHMARK(BM_BuildSection)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FillSection)->Arg(1000000)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
