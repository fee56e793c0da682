// Record processing kernels of seismic/ (Google Benchmark). The target: a 100-period
// response spectrum (Nigam-Jennings, 5 % damping) on a 20,000-sample record under 50 ms.
// The record is a synthetic one (synth.h, seed 1) of 20,000 samples at 0.005 s.
#include <benchmark/benchmark.h>

#include "embank/seismic/intensity.h"
#include "embank/seismic/processing.h"
#include "embank/seismic/spectrum.h"
#include "embank/seismic/synth.h"

namespace {

using namespace embank::seismic;

const Record& record_20k() {
  static const Record rec = [] {
    SynthOptions o;
    o.dt_s = 0.005;
    o.duration_s = 0.005 * 19999;
    return synthesize(o);
  }();
  return rec;
}

void BM_ResponseSpectrum100Periods(benchmark::State& state) {
  const Record& rec = record_20k();
  const SpectrumOptions opt;  // 5 %, the 100 default periods
  for (auto _ : state) {
    auto s = response_spectrum(rec, opt);
    benchmark::DoNotOptimize(s.sa_mps2.data());
  }
  state.counters["samples"] = static_cast<double>(rec.size());
  state.counters["oscillator_steps_per_s"] = benchmark::Counter(
      static_cast<double>(rec.size()) * 100.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ResponseSpectrum100Periods)->Unit(benchmark::kMillisecond);

void BM_IntensityMeasures(benchmark::State& state) {
  const Record& rec = record_20k();
  for (auto _ : state) {
    auto m = intensity_measures(rec);
    benchmark::DoNotOptimize(m.tm_s);
  }
}
BENCHMARK(BM_IntensityMeasures)->Unit(benchmark::kMillisecond);

void BM_Bandpass(benchmark::State& state) {
  const Record& rec = record_20k();
  for (auto _ : state) {
    auto r = bandpass(rec, 0.1, 25.0, 4);
    benchmark::DoNotOptimize(r.accel.data());
  }
}
BENCHMARK(BM_Bandpass)->Unit(benchmark::kMillisecond);

void BM_Synthesize20k(benchmark::State& state) {
  SynthOptions o;
  o.dt_s = 0.005;
  o.duration_s = 0.005 * 19999;
  for (auto _ : state) {
    auto r = synthesize(o);
    benchmark::DoNotOptimize(r.accel.data());
  }
}
BENCHMARK(BM_Synthesize20k)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
