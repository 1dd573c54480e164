// A fake impact engine for the sweep tests: known fragments from (velocity, seed), so that
// every aggregate has an exact answer. 100 equal particles of radius r(seed) = 1 mm x
// (1 + 0.01 seed), density 900 kg/m^3; fragments (in particles):
//   v0 = 40: largest 80, second 10 + (seed odd); v0 = 50: 50, 30 + odd; v0 = 60: 30, 10 + odd
//   (other v0: 100, 0), the rest single particles. Phi: largest 0, second pi, the i-th
//   single (i + 0.5) x 10 degrees modulo 180.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "fragkit/studies/sweep.hpp"

namespace series_fake {

using namespace fragkit::sim;

inline double particle_mass(const Packing& p) {
  return 4.0 / 3.0 * std::numbers::pi * std::pow(p.radius.at(0), 3) * 900.0;
}

inline Packing packing(std::uint64_t seed) {
  Packing p;
  const double r = 1e-3 * (1.0 + 0.01 * static_cast<double>(seed));
  for (int i = 0; i < 100; ++i) {
    p.position.push_back({2.0 * r * i, 0.0, 0.0});
    p.radius.push_back(r);
  }
  p.seed = seed;
  return p;
}

struct Counters {
  std::atomic<int> impacts{0};
  std::atomic<int> packings{0};
};

inline PackingFunction packing_function(Counters& c) {
  return [&c](const SampleParams& s, int) {
    ++c.packings;
    return packing(s.seed);
  };
}

inline std::pair<int, int> largest_two(double v, std::uint64_t seed) {
  const int odd = static_cast<int>(seed % 2);
  if (v == 40) return {80, 10 + odd};
  if (v == 50) return {50, 30 + odd};
  if (v == 60) return {30, 10 + odd};
  return {100, 0};
}

/// The fake engine; `fail_at` > 0 makes impacts at that velocity throw.
inline ImpactFunction impact_function(Counters& c, double fail_at = -1) {
  return [&c, fail_at](const Scene& s, const Packing& p) {
    const auto t0 = std::chrono::steady_clock::now();
    ++c.impacts;
    const double v = s.impact.velocity;
    if (v == fail_at) throw std::runtime_error("fake engine: blow-up at v0 = " + std::to_string(v));
    const double mp = particle_mass(p);
    RunResult r;
    auto& f = r.fragments;
    f.source = fragkit::Source::simulation;
    f.m0 = 100 * mp;
    f.detection_limit = mp;
    auto add = [&](int n, double phi) {
      f.mass.push_back(n * mp);
      f.mass_rel.push_back(n * mp / f.m0);
      f.sample.push_back(0);
      f.n_particles.push_back(n);
      f.velocity.push_back({v * std::sin(phi), 0.0, -v * std::cos(phi)});
      f.phi.push_back(phi);
    };
    auto [big, second] = largest_two(v, s.sample.seed);
    add(big, 0.0);
    if (second > 0) add(second, std::numbers::pi);
    for (int i = 0; i < 100 - big - second; ++i)
      add(1, std::fmod((i + 0.5) * 10.0, 180.0) * std::numbers::pi / 180);
    if (s.output.final_state) {  // a chain of the 100 particles, bonds broken between fragments
      auto& st = r.final_state;
      std::int64_t frag = 0;
      for (std::size_t i = 0; i < f.size(); ++i) {
        for (std::int64_t k = 0; k < f.n_particles[i]; ++k) {
          const auto j = st.x.size();
          st.x.push_back(p.position[j][0]);
          st.y.push_back(0);
          st.z.push_back(0);
          st.vx.push_back(f.velocity[i][0]);
          st.vy.push_back(0);
          st.vz.push_back(f.velocity[i][2]);
          st.radius.push_back(p.radius[j]);
          st.mass.push_back(mp);
          st.fragment.push_back(frag);
          if (j > 0) {
            st.beam_i.push_back(static_cast<std::int32_t>(j - 1));
            st.beam_j.push_back(static_cast<std::int32_t>(j));
            st.beam_intact.push_back(k > 0);
            st.beam_heal_count.push_back(j == 1 ? 1 : 0);
          }
        }
        ++frag;
      }
    }
    r.summary.steps =
        1000 + static_cast<std::int64_t>(v) + static_cast<std::int64_t>(s.sample.seed);
    r.summary.stop_reason = StopReason::quiet;
    r.summary.energy_error = 1e-4 * v;
    r.summary.particles = 100;
    r.summary.broken = 100 - big;
    r.summary.healed = s.integration.threads;  // lets tests see the impact thread count
    r.summary.wall_time =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
}

}  // namespace series_fake
