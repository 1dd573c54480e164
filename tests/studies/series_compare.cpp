// Compares two sweep files column by column (everything but the wall times): exit 0 when
// identical. Used to check that a sweep under mpirun equals the single-process sweep.
#include <cstdio>

#include "fragkit/studies/sweep_file.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s A.h5 B.h5\n", argv[0]);
    return 2;
  }
  try {
    const auto a = fragkit::sim::read_sweep_file(argv[1]),
               b = fragkit::sim::read_sweep_file(argv[2]);
    int bad = 0;
    auto same = [&](bool ok, const char* what) {
      if (!ok) {
        std::fprintf(stderr, "%s differs\n", what);
        ++bad;
      }
    };
    same(a.fragments.mass == b.fragments.mass, "/fragments/mass");
    same(a.fragments.mass_rel == b.fragments.mass_rel, "/fragments/mass_rel");
    same(a.fragments.sample == b.fragments.sample, "/fragments/sample");
    same(a.fragments.n_particles == b.fragments.n_particles, "/fragments/n_particles");
    same(a.fragments.velocity == b.fragments.velocity, "/fragments/velocity");
    same(a.fragments.phi == b.fragments.phi, "/fragments/phi");
    same(a.fragments.sample_names == b.fragments.sample_names, "/fragments/sample_names");
    same(a.velocity == b.velocity, "/impacts/velocity");
    same(a.seed == b.seed, "/impacts/seed");
    same(a.steps == b.steps, "/impacts/steps");
    same(a.stop_reason == b.stop_reason, "/impacts/stop_reason");
    same(a.energy_error == b.energy_error, "/impacts/energy_error");
    same(a.m0 == b.m0, "/impacts/m0");
    same(a.broken == b.broken, "/impacts/broken");
    same(a.healed == b.healed, "/impacts/healed");
    same(a.scene_text == b.scene_text, "/scene");
    same(a.critical.v_c == b.critical.v_c && a.critical.v_c_err == b.critical.v_c_err,
         "/aggregates v_c");
    if (bad) return 1;
    std::printf("identical: %zu impacts, %zu fragments\n", a.impacts(), a.fragments.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
