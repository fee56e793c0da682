// The bond force kernel (MpsElasticOperator::compute) on hexagonal blocks, re = 2.9 l0.
// Reports particle-evaluations per second and bond evaluations per second.
#include <omp.h>

#include <benchmark/benchmark.h>

#include "embank/geometry/lattice.h"
#include "embank/solver/mps_elastic.h"

namespace {

using namespace embank;
using namespace embank::solver;

struct Setup {
  ParticleSet ps;
  std::unique_ptr<MpsElasticOperator> op;
};

Setup make(int side) {
  Setup s;
  const double l0 = 1.0, re = 2.9;
  const auto type = LatticeType::kHexagonal;
  const double dy = geometry::row_spacing(type, l0);
  const double vol = geometry::site_area(type, l0);
  for (const auto& st : geometry::sites_in_rectangle(type, l0, 0, side * l0, 0, side * dy)) {
    s.ps.add(Vec2(st.x, st.y), ParticleKind::kSoil, 0, 0, -1, vol, vol, vol / 6);
  }
  for (std::size_t i = 0; i < s.ps.size(); ++i) {
    s.ps.x[i] += Vec2(1e-3 * std::sin(0.1 * s.ps.x0[i].y()), 1e-3 * std::cos(0.07 * s.ps.x0[i].x()));
    s.ps.v[i] = Vec2(1e-3, -2e-3);
  }
  const double n0 = geometry::interior_number_density(type, l0, re);
  s.op = std::make_unique<MpsElasticOperator>(s.ps, std::vector<ElasticConstants>{{1.0, 1.0}}, re, n0,
                                              PeriodicX{}, OperatorForm::kCorrected, NumberDensity::kParticle);
  return s;
}

void run(benchmark::State& state, double beta) {
  omp_set_num_threads(static_cast<int>(state.range(1)));
  Setup s = make(static_cast<int>(state.range(0)));
  ForceField f;
  for (auto _ : state) {
    s.op->compute(s.ps, beta, f);
    benchmark::DoNotOptimize(f.force.data());
    benchmark::ClobberMemory();
  }
  const auto n = static_cast<double>(s.ps.size());
  state.counters["particles"] = n;
  state.counters["bonds_per_particle"] = static_cast<double>(s.op->bond_count()) / n;
  state.counters["particle_evals_per_s"] =
      benchmark::Counter(n * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_ElasticForces(benchmark::State& state) { run(state, 0.0); }
void BM_ElasticForcesDamped(benchmark::State& state) { run(state, 1e-3); }

// side x side sites: 22 -> 484, 45 -> 2k, 100 -> 10k, 200 -> 40k, 400 -> 160k particles; 1 and 2 threads.
BENCHMARK(BM_ElasticForces)->ArgsProduct({{22, 45, 100, 200, 400}, {1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ElasticForcesDamped)->ArgsProduct({{200}, {1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
