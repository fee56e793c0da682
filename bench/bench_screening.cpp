// Sliding-block screening (seismic/newmark.h, apps/screening_commands.h). Targets: the
// rigid block on a 20,000-sample record under 1 ms; 18 records x 5 ky x 2 polarities in one
// batch under 0.5 s for the whole process.
//
//   BM_RigidBlock            one polarity, 20,000 samples
//   BM_RigidBlockBoth        both polarities (what `embank newmark --method rigid` computes)
//   BM_Decoupled/BM_Coupled  linear elastic, both polarities, 20,000 samples
//   BM_DecoupledEql          equivalent linear (iterations included)
//   BM_BatchSlammer18        newmark_batch_command on a CSV of the 18 SLAMMER records x 5 ky
//                            (rigid; 90 rows, each both polarities), records read from
//                            $EMBANK_SHARED/data/records/slammer18 with read_record
//   BM_BatchSlammer18Compute the same rows with the records already in memory
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "embank/seismic/io.h"
#include "embank/seismic/newmark.h"
#include "screening_commands.h"

namespace {

using namespace embank::seismic;
using namespace embank::app;
namespace fs = std::filesystem;

/// 20,000 samples at 0.005 s of deterministic band-limited noise under an envelope, peak
/// about 0.5 g: enough sliding episodes at ky = 0.1 g to exercise every branch.
std::vector<double> synthetic_record(std::size_t n = 20000) {
  std::vector<double> a(n);
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  double x1 = 0.0, x2 = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    const double white = static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5;
    // Second-order resonant filter near 2.5 Hz (dt = 0.005 s).
    const double y = white + 1.85 * x1 - 0.90 * x2;
    x2 = x1;
    x1 = y;
    const double t = static_cast<double>(k) / static_cast<double>(n);
    a[k] = 0.6 * y * std::sin(std::numbers::pi * t);
  }
  return a;
}

constexpr double kDt = 0.005;

void BM_RigidBlock(benchmark::State& state) {
  const auto a = synthetic_record(static_cast<std::size_t>(state.range(0)));
  const YieldAcceleration ky(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(rigid_block_displacement(a, kDt, ky));
  state.counters["samples_per_s"] = benchmark::Counter(
      static_cast<double>(a.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RigidBlock)->Arg(20000)->Unit(benchmark::kMicrosecond);

void BM_RigidBlockBoth(benchmark::State& state) {
  const auto a = synthetic_record();
  const YieldAcceleration ky(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(rigid_block(a, kDt, ky));
}
BENCHMARK(BM_RigidBlockBoth)->Unit(benchmark::kMicrosecond);

FlexibleSlope slope(bool eql) {
  FlexibleSlope s;
  s.height_m = 30.0;
  s.vs_slope_mps = 300.0;
  s.vs_base_mps = 900.0;
  s.damping = 0.05;
  if (eql) {
    s.model = SoilModel::kEquivalentLinear;
    s.ref_strain = 5e-4;
  }
  return s;
}

void BM_Decoupled(benchmark::State& state) {
  const auto a = synthetic_record();
  const YieldAcceleration ky(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(decoupled_block(a, kDt, ky, slope(false)));
}
BENCHMARK(BM_Decoupled)->Unit(benchmark::kMicrosecond);

void BM_Coupled(benchmark::State& state) {
  const auto a = synthetic_record();
  const YieldAcceleration ky(0.1);
  for (auto _ : state) benchmark::DoNotOptimize(coupled_block(a, kDt, ky, slope(false)));
}
BENCHMARK(BM_Coupled)->Unit(benchmark::kMicrosecond);

void BM_DecoupledEql(benchmark::State& state) {
  const auto a = synthetic_record();
  const YieldAcceleration ky(0.1);
  int iterations = 0;
  for (auto _ : state) {
    const auto r = decoupled_block(a, kDt, ky, slope(true));
    iterations = r.beam.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["eql_iterations"] = iterations;
}
BENCHMARK(BM_DecoupledEql)->Unit(benchmark::kMicrosecond);

fs::path slammer_dir() {
  const char* env = std::getenv("EMBANK_SHARED");
  const fs::path shared = env && *env ? fs::path(env) : fs::path(EMBANK_SHARED_DIR);
  return shared / "data" / "records" / "slammer18";
}

/// The batch file: every SLAMMER record x ky 0.05..0.25 g, scaled to 0.4 g.
fs::path write_batch() {
  const fs::path csv = fs::temp_directory_path() / "embank_bench_screening_cases.csv";
  std::ofstream out(csv);
  out << "file,method,ky,scale_pga,height,vs_slope,vs_base,damping,eql,ref_strain\n";
  for (const auto& e : fs::directory_iterator(slammer_dir())) {
    if (e.path().extension() != ".csv") continue;
    for (double ky : {0.05, 0.1, 0.15, 0.2, 0.25}) {
      out << e.path().string() << ",rigid," << ky << ",0.4,,,,,,\n";
    }
  }
  return csv;
}

void BM_BatchSlammer18(benchmark::State& state) {
  if (!fs::is_directory(slammer_dir())) {
    state.SkipWithError("SLAMMER records not found (set EMBANK_SHARED)");
    return;
  }
  const fs::path csv = write_batch();
  std::size_t rows = 0;
  for (auto _ : state) {
    const auto j = newmark_batch_command(csv);
    rows = j["results"].size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["rows"] = static_cast<double>(rows);
  fs::remove(csv);
}
BENCHMARK(BM_BatchSlammer18)->Unit(benchmark::kMillisecond);

void BM_BatchSlammer18Compute(benchmark::State& state) {
  if (!fs::is_directory(slammer_dir())) {
    state.SkipWithError("SLAMMER records not found (set EMBANK_SHARED)");
    return;
  }
  const fs::path csv = write_batch();
  std::map<std::string, Record> cache;
  const RecordLoader memory = [&cache](const fs::path& p) {
    auto it = cache.find(p.string());
    if (it == cache.end()) it = cache.emplace(p.string(), read_record(p)).first;
    return it->second;
  };
  newmark_batch_command(csv, memory);  // fill the cache
  for (auto _ : state) benchmark::DoNotOptimize(newmark_batch_command(csv, memory));
  fs::remove(csv);
}
BENCHMARK(BM_BatchSlammer18Compute)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
