// Like-for-like case of tests/bench/peers (ESyS-Particle / YADE): the same 24 186
// spheres and 55 558 touching bonds, E = 30 GPa, density 2500 kg/m^3, no damping,
// v0 = 100 m/s onto the wall, dt = 5e-8 s, fixed step count; reports wall and CPU time
// per step and particle-steps/s. Usage: bench_sim_peer XYZR BONDS|delaunay [steps] [threads]
// ("delaunay": bonds along all Delaunay edges up to 1.5x the touching distance instead).
// (xyzr: "id x y z r" in mm; bonds: "id id tag"). Friction is off here (the peers use 0.6).
// The file order is random; particles are sorted by grid cell first (SORT=0 keeps the file
// order) so neighbours are near in memory, as the packer's output already is.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <numeric>
#include <string>
#include <unordered_map>

#include "fragkit/error.hpp"
#include "fragkit/sim/delaunay_bonds.hpp"
#include "fragkit/sim/engine.hpp"
#include "fragkit/sim/simulation.hpp"

using namespace fragkit::sim;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s XYZR BONDS [steps] [threads]\n", argv[0]);
    return 2;
  }
  const long steps = argc > 3 ? std::stol(argv[3]) : 1000;
  const int threads = argc > 4 ? std::stoi(argv[4]) : 1;
  try {
    Packing p;
    std::unordered_map<long, std::int32_t> index;
    {
      std::ifstream in(argv[1]);
      if (!in) throw fragkit::Error::missing_file("bench_sim_peer", argv[1], "xyzr file");
      long id;
      double x, y, z, r;
      while (in >> id >> x >> y >> z >> r) {
        index[id] = static_cast<std::int32_t>(p.size());
        p.position.push_back({x * 1e-3, y * 1e-3, z * 1e-3});
        p.radius.push_back(r * 1e-3);
      }
    }
    if (std::string(argv[2]) == "delaunay") {
      p.bonds = delaunay_bonds(p.position, p.radius, 1.5);
    } else {
      std::ifstream in(argv[2]);
      if (!in) throw fragkit::Error::missing_file("bench_sim_peer", argv[2], "bond file");
      long a, b, tag;
      while (in >> a >> b >> tag) p.bonds.push_back({index.at(a), index.at(b)});
    }
    const char* sort_env = std::getenv("SORT");
    if (!sort_env || std::string(sort_env) != "0") {
      const double h = 2.0 * *std::max_element(p.radius.begin(), p.radius.end());
      std::vector<std::int64_t> key(p.size());
      for (std::size_t i = 0; i < p.size(); ++i) {
        const auto c = [&](int d) {
          return static_cast<std::int64_t>(std::floor(p.position[i][d] / h)) + 1024;
        };
        key[i] = (c(2) * 2048 + c(1)) * 2048 + c(0);
      }
      std::vector<std::int32_t> order(p.size()), where(p.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
      Packing q;
      for (std::size_t k = 0; k < order.size(); ++k) {
        where[order[k]] = static_cast<std::int32_t>(k);
        q.position.push_back(p.position[order[k]]);
        q.radius.push_back(p.radius[order[k]]);
      }
      for (const auto& b : p.bonds)
        q.bonds.push_back({std::min(where[b.i], where[b.j]), std::max(where[b.i], where[b.j])});
      std::sort(q.bonds.begin(), q.bonds.end(), [](const BondPair& a, const BondPair& b) {
        return a.i != b.i ? a.i < b.i : a.j < b.j;
      });
      p = std::move(q);
    }
    Scene sc;
    sc.sample.density = 2500;
    sc.beam.youngs_modulus = 30e9;
    sc.beam.shear_modulus = 30e9 / (2 * 1.25);
    sc.contact.youngs_modulus = 30e9;
    sc.contact.poisson_ratio = 0.25;
    sc.impact.velocity = 100;
    sc.breaking.threshold_strain = 1e3;  // timing only: no breaking
    sc.breaking.threshold_bending_deg = 1e6;
    sc.integration.threads = threads;
    sc.integration.time_step = 5e-8;
    Packing placed = place_on_wall(p);
    Engine e(sc, placed, /*check_time_step=*/false);
    for (auto& v : e.mutable_state().v) v = {0, 0, -100.0};
    e.refresh();
    std::printf("N=%zu bonds=%zu dt=%.3g s (our stable bound %.3g s) steps=%ld threads=%d\n",
                e.state().size(), e.beams().size(), e.time_step(), e.stable_step().bound, steps,
                e.threads());
    const double e_start = e.energies().total();
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    for (long k = 0; k < steps; ++k) e.step();
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    const Energies en = e.energies();
    double vz = 0, mass = 0, zmin = 1e300;
    for (std::size_t i = 0; i < e.state().size(); ++i) {
      vz += e.state().mass[i] * e.state().v[i].z;
      mass += e.state().mass[i];
      zmin = std::min(zmin, e.state().x[i].z - e.state().radius[i]);
    }
    std::printf("centre-of-mass vz %.4g m/s, lowest point z %.4g m, wall force %.4g N\n", vz / mass,
                zmin, e.wall_force());
    std::printf("wall %.4f s/step  cpu %.4f s/step  %.3g particle-steps/s (wall)\n", wall / steps,
                cpu / steps, e.state().size() * steps / wall);
    std::printf(
        "energy: start %.6g J, end %.6g J (kinetic %.4g J, beams %.4g J, contacts %.4g J)\n",
        e_start, en.total(), en.kinetic_translational + en.kinetic_rotational, en.beam_elastic,
        en.contact_elastic);
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "%s\n", ex.what());
    return 1;
  }
  return 0;
}
