// Engine step throughput: particle-steps/s and beam updates/s for N = 1e3 ... 1e5 on 1
// and 2 threads, and the engine's memory per particle; the stop rule's per-step costs
// (BM_StopRule*: the largest fragment's refresh, the partition comparison of quiet_counts =
// fragments, the wall test) beside it. The sample is an FCC lattice ball
// with 3 % jitter (12 neighbours, ~6 beams per particle, like a Delaunay-bonded dense
// packing), at rest with small random velocities so contacts and the neighbour list do
// real work. On a shared machine compare CPU time as well as real time.
//
// Separate mode, run once (minutes): bench_sim_step --full-impact [N] [threads] [max_time] packs
// the default scene's sample with sample.target_particles = N (default 24 000) and runs one default
// impact to its stop rule; prints the packing time, the run's wall time, steps, particle-steps/s,
// fragments and energy error.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>

#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/sim/simulation.hpp"
#include "fragkit/sim/stop_rule.hpp"

using namespace fragkit::sim;

namespace {

// FCC ball of about n particles, nearest-neighbour distance a, radius 0.5 a, bonds < 1.2 a.
Packing lattice_ball(std::int64_t n_target, double a, std::uint64_t seed) {
  const double c = a * std::sqrt(2.0);
  const double diameter = std::cbrt(6.0 * n_target * c * c * c / (4.0 * M_PI));
  const int m = static_cast<int>(diameter / c) + 2;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  Packing p;
  std::map<std::tuple<int, int, int, int>, int> index;
  for (int ix = -m; ix <= m; ++ix)
    for (int iy = -m; iy <= m; ++iy)
      for (int iz = -m; iz <= m; ++iz)
        for (int b = 0; b < 4; ++b) {
          const double x = (ix + basis[b][0]) * c, y = (iy + basis[b][1]) * c,
                       z = (iz + basis[b][2]) * c;
          if (x * x + y * y + z * z > 0.25 * diameter * diameter) continue;
          index[{ix, iy, iz, b}] = static_cast<int>(p.size());
          p.position.push_back(
              {x + 0.03 * a * u(rng), y + 0.03 * a * u(rng), 0.01 + z + 0.03 * a * u(rng)});
          p.radius.push_back(0.5 * a);
        }
  // neighbours: search the 27 surrounding cells' sites
  for (const auto& [key, i] : index) {
    const auto [ix, iy, iz, b] = key;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          for (int bb = 0; bb < 4; ++bb) {
            auto it = index.find({ix + dx, iy + dy, iz + dz, bb});
            if (it == index.end() || it->second <= i) continue;
            const int j = it->second;
            const double ddx = p.position[j][0] - p.position[i][0],
                         ddy = p.position[j][1] - p.position[i][1],
                         ddz = p.position[j][2] - p.position[i][2];
            if (ddx * ddx + ddy * ddy + ddz * ddz < 1.44 * a * a) p.bonds.push_back({i, j});
          }
  }
  return p;
}

const Packing& cached_ball(std::int64_t n) {
  static std::map<std::int64_t, Packing> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, lattice_ball(n, 1.2e-4, 1)).first;
  return it->second;
}

void BM_Step(benchmark::State& st) {
  const std::int64_t n = st.range(0);
  Scene sc;
  sc.integration.threads = static_cast<int>(st.range(1));
  sc.integration.integrator = st.range(2) ? Integrator::gear5 : Integrator::velocity_verlet;
  Engine e(sc, cached_ball(n));
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 0.05);
  for (auto& v : e.mutable_state().v) v = {g(rng), g(rng), g(rng)};
  e.refresh();
  for (int k = 0; k < 5; ++k) e.step();  // warm-up
  for (auto _ : st) e.step();
  const double steps = static_cast<double>(st.iterations());
  st.counters["particles"] = static_cast<double>(e.state().size());
  st.counters["beams"] = static_cast<double>(e.beams().size());
  st.counters["bytes/particle"] = static_cast<double>(e.memory_bytes()) / e.state().size();
  st.counters["particle_steps/s"] =
      benchmark::Counter(steps * e.state().size(), benchmark::Counter::kIsRate);
  st.counters["beam_updates/s"] =
      benchmark::Counter(steps * e.beams().size(), benchmark::Counter::kIsRate);
}

// The stop rule's two per-step costs (stop_rule.hpp) on the same ball, to compare with BM_Step
// in one sitting: the largest fragment's refresh (union-find over all beams; at most every
// kMembershipRefreshSteps steps, only after breaks or heals, only while something touches the
// wall) and the test of its members against the wall (every step something touches it; here
// the worst case: the whole ball, none touching, so every member is read).
void BM_StopRuleRefresh(benchmark::State& st) {
  const Packing& p = cached_ball(st.range(0));
  Scene sc;
  sc.integration.threads = 1;
  Engine e(sc, p);
  LargestFragment lf;
  for (auto _ : st) {
    lf.refresh(e.state(), e.beams());
    benchmark::DoNotOptimize(lf.members().data());
  }
  st.counters["members"] = static_cast<double>(lf.members().size());
}

// quiet_counts = fragments: one comparison of the partition (healing on, so broken beams
// still link for D steps; here every beam is intact)
void BM_StopRulePartition(benchmark::State& st) {
  const Packing& p = cached_ball(st.range(0));
  Scene sc;
  sc.integration.threads = 1;
  sc.healing.healing_time = 0.0;
  Engine e(sc, p);
  FragmentPartition part;
  std::int64_t step = 0;
  for (auto _ : st) {
    const bool changed = part.update(e.state().size(), e.beams(), ++step, 224);
    benchmark::DoNotOptimize(changed);
  }
}

void BM_StopRuleOnWall(benchmark::State& st) {
  const Packing& p = cached_ball(st.range(0));
  Scene sc;
  sc.integration.threads = 1;
  Engine e(sc, p);
  LargestFragment lf;
  lf.refresh(e.state(), e.beams());
  bool on = false;
  for (auto _ : st) {
    on = lf.on_wall(e.state());
    benchmark::DoNotOptimize(on);
  }
  if (on) st.SkipWithError("the ball touches the wall");
}

// One neighbour-list build (contact.hpp) on the ball as packed (spread 0) and with a tenth
// of its particles thrown out to 5x the ball's radius, as debris late in an impact (spread 1):
// the grid's cost must not grow with the box the debris span.
void BM_NeighbourBuild(benchmark::State& st) {
  ParticleState s;
  const Packing& p = cached_ball(st.range(0));
  for (std::size_t i = 0; i < p.size(); ++i)
    s.add({p.position[i][0], p.position[i][1], p.position[i][2]}, p.radius[i], 1000.0);
  if (st.range(1)) {
    for (std::size_t i = 0; i < s.size(); i += 10) s.x[i] = 5.0 * s.x[i];
  }
  NeighbourList nl(0.4 * 0.6e-4);
  const int threads = static_cast<int>(st.range(2));
  for (auto _ : st) nl.build(s, threads);
  st.counters["pairs/particle"] = static_cast<double>(nl.size()) / s.size();
  st.counters["bytes/particle"] = static_cast<double>(nl.memory_bytes()) / s.size();
}

}  // namespace

BENCHMARK(BM_NeighbourBuild)
    ->ArgNames({"N", "spread", "threads"})
    ->ArgsProduct({{24000}, {0, 1}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_StopRuleRefresh)
    ->ArgNames({"N"})
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(24000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StopRulePartition)
    ->ArgNames({"N"})
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(24000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StopRuleOnWall)
    ->ArgNames({"N"})
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(24000)
    ->Unit(benchmark::kMicrosecond);

BENCHMARK(BM_Step)
    ->ArgNames({"N", "threads", "gear"})
    ->ArgsProduct({{1000, 10000, 24000, 100000}, {1, 2}, {0}})
    ->Args({24000, 2, 1})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->MinTime(1.0)
    ->MeasureProcessCPUTime();

namespace {

int full_impact(int argc, char** argv) {
  Scene sc = default_scene();
  sc.sample.target_particles = argc > 2 ? std::atoll(argv[2]) : 24000;
  sc.integration.threads = argc > 3 ? std::atoi(argv[3]) : 0;
  if (argc > 4) sc.integration.max_time = std::atof(argv[4]);  // shorter runs for A/B timing [s]
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  PackReport pack;
  const Packing p = load_sample(sc.sample, &pack, sc.integration.threads);
  const double pack_s = std::chrono::duration<double>(clock::now() - t0).count();
  const RunResult r = run_impact(sc, p);
  const RunSummary& m = r.summary;
  std::printf(
      "full default impact: N = %lld particles, %lld beams, threads %d, %s\n"
      "  packing %.1f s (box %zu spheres, bonding %.1f s)\n"
      "  run %.1f s wall: %lld steps of %.3g s (%.3g s simulated, stop: %s), %.3g "
      "particle-steps/s\n"
      "  %lld beams broken, %lld healed, %lld neighbour-list builds, %zu fragments, energy error "
      "%.2e\n",
      static_cast<long long>(m.particles), static_cast<long long>(m.beams_initial), m.threads,
      m.integrator.c_str(), pack_s, pack.box_particles, pack.bond_seconds, m.wall_time,
      static_cast<long long>(m.steps), m.time_step, m.simulated_time, to_string(m.stop_reason),
      m.particle_steps_per_second, static_cast<long long>(m.broken),
      static_cast<long long>(m.healed), static_cast<long long>(m.neighbour_builds),
      r.fragments.mass.size(), m.energy_error);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--full-impact") {
    try {
      return full_impact(argc, argv);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
