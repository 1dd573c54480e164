// MPI smoke test (run under mpirun -np 2 by ctest): the fake sweep distributed over the
// ranks and gathered on rank 0 equals the same sweep run in one process.
#include <cstdio>
#include <filesystem>

#include "fragkit/error.hpp"
#include "fragkit/studies/sweep.hpp"
#include "fragkit/studies/sweep_file.hpp"
#include "series_fake.hpp"

using namespace fragkit::sim;

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  try {
    SweepParams p;
    p.velocities = {40, 50, 60};
    p.realizations = 3;
    p.jobs = 1;
    series_fake::Counters c, c_single;
    auto all = run_sweep_mpi(mpi, Scene{}, "S", p, series_fake::impact_function(c),
                             series_fake::packing_function(c));
    std::printf("rank %d of %d ran %d impacts, built %d packings\n", mpi.rank(), mpi.size(),
                c.impacts.load(), c.packings.load());
    if (mpi.size() < 2) {
      std::fprintf(stderr, "expected at least 2 ranks\n");
      return 1;
    }
    if (c.impacts.load() == 9) {  // every rank must have done only its share
      std::fprintf(stderr, "rank %d ran all impacts\n", mpi.rank());
      return 1;
    }
    // blocks of the realization-major order: 2 ranks x (at most) 2 of the 3 packing seeds
    if (mpi.size() == 2 && c.packings.load() > 2) {
      std::fprintf(stderr, "rank %d built %d packings, expected <= 2\n", mpi.rank(),
                   c.packings.load());
      return 1;
    }
    if (mpi.rank() != 0) return all.complete ? 1 : 0;
    auto single = run_sweep(Scene{}, "S", p, series_fake::impact_function(c_single),
                            series_fake::packing_function(c_single));
    if (!all.complete || all.ran != 9 || all.impacts.size() != single.impacts.size()) {
      std::fprintf(stderr, "gathered %zu impacts (ran %zu), expected 9\n", all.impacts.size(),
                   all.ran);
      return 1;
    }
    const auto a = merge_fragments(all.impacts, "S"), b = merge_fragments(single.impacts, "S");
    if (a.mass != b.mass || a.sample != b.sample || a.phi != b.phi ||
        a.sample_names != b.sample_names || a.m0 != b.m0) {
      std::fprintf(stderr, "gathered table differs from the single-process table\n");
      return 1;
    }
    for (std::size_t i = 0; i < a.size(); ++i)
      if (all.impacts[i % 9].steps != single.impacts[i % 9].steps) return 1;
    std::printf("MPI sweep identical to single-process sweep (%zu fragments)\n", a.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rank %d: %s\n", mpi.rank(), e.what());
    return 1;
  }
}
