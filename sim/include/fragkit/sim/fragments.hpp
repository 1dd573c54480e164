// Fragments: connected components of the particles over intact beams (union-find), and
// the fragment table the fit reads (docs/file-formats.md §1, docs/model.md §7).
#pragma once

#include <cstdint>
#include <vector>

#include "fragkit/fragment_table.hpp"
#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/state.hpp"

namespace fragkit::sim {

/// Union-find over the intact beams of `n` particles into `parent` (resized; reused as a
/// workspace): afterwards cluster_root(parent, i) is the lowest particle index of i's fragment.
void link_fragments(std::size_t n, const BeamSet& beams, std::vector<std::int32_t>& parent);
/// As above, but a broken beam still links its ends while step - broken_step < persist [steps]
/// (BeamSet::broken_step, kept with healing; persist 0: the intact beams only).
void link_fragments(std::size_t n, const BeamSet& beams, std::int64_t step, std::int64_t persist,
                    std::vector<std::int32_t>& parent);
/// The root of particle i in a forest made by link_fragments (path halving).
std::int32_t cluster_root(std::vector<std::int32_t>& parent, std::int32_t i);

/// Fragment id of every particle; fragments numbered by decreasing mass (ties: lowest
/// particle index first). Returns the number of fragments in *count.
std::vector<std::int64_t> label_fragments(const ParticleState& s, const BeamSet& beams,
                                          std::size_t* count);

/// The fragment table: per fragment mass [kg] (sum of particle masses), mass_rel = mass/m0,
/// sample 0, n_particles, centre-of-mass velocity [m/s] and phi = angle of that velocity to
/// impact_direction [rad] (0 when the velocity is zero). source = simulation, m0 = total
/// mass, detection_limit = the smallest particle mass. Rows in the order of label_fragments;
/// particle_fragment (if not null) receives the per-particle ids.
FragmentTable fragment_table(const ParticleState& s, const BeamSet& beams, V3 impact_direction,
                             std::vector<std::int64_t>* particle_fragment = nullptr);

}  // namespace fragkit::sim
