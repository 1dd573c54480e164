// Packer and Delaunay bonding: wall time versus N and threads (Google Benchmark).
// Counters: spheres/s through one full packing (random gas -> jammed, overlap-free box) and
// Delaunay edges/s. Run: bench_packer --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <random>

#include "fragkit/sim/delaunay_bonds.hpp"
#include "fragkit/sim/packer.hpp"

using namespace fragkit::sim;

static void BM_PackPeriodicBox(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  BoxPackerOptions o;
  o.threads = static_cast<int>(state.range(1));
  o.parallel_threshold = 0;
  double phi = 0;
  std::int64_t iterations = 0;
  for (auto _ : state) {
    const BoxPacking b = pack_periodic_box(n, 0.05, 1, o);
    phi = b.solid_fraction;
    iterations = b.iterations;
    benchmark::DoNotOptimize(b.position.data());
  }
  state.counters["solid_fraction"] = phi;
  state.counters["iterations"] = static_cast<double>(iterations);
  state.counters["spheres/s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PackPeriodicBox)
    ->ArgsProduct({{2000, 8000, 32000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

static void BM_DelaunayEdges(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const BoxPacking b = pack_periodic_box(n, 0.05, 2);
  std::size_t edges = 0;
  for (auto _ : state) {
    edges = delaunay_edges(b.position).size();
    benchmark::DoNotOptimize(edges);
  }
  state.counters["edges_per_point"] = static_cast<double>(edges) / static_cast<double>(n);
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_DelaunayEdges)
    ->Arg(8000)
    ->Arg(32000)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();

BENCHMARK_MAIN();
