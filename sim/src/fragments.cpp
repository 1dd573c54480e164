#include "fragkit/sim/fragments.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fragkit::sim {
std::int32_t cluster_root(std::vector<std::int32_t>& parent, std::int32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];  // path halving
    a = parent[a];
  }
  return a;
}

void link_fragments(std::size_t n, const BeamSet& beams, std::vector<std::int32_t>& parent) {
  link_fragments(n, beams, 0, 0, parent);
}

void link_fragments(std::size_t n, const BeamSet& beams, std::int64_t step, std::int64_t persist,
                    std::vector<std::int32_t>& parent) {
  parent.resize(n);
  std::iota(parent.begin(), parent.end(), 0);
  const bool recent = persist > 0 && beams.broken_step.size() == beams.size();
  for (std::size_t k = 0; k < beams.size(); ++k) {
    if (!beams.intact[k] &&
        !(recent && beams.broken_step[k] >= 0 && step - beams.broken_step[k] < persist))
      continue;
    std::int32_t a = cluster_root(parent, beams.i[k]), b = cluster_root(parent, beams.j[k]);
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    parent[b] = a;  // root = lowest index
  }
}

std::vector<std::int64_t> label_fragments(const ParticleState& s, const BeamSet& beams,
                                          std::size_t* count) {
  const std::size_t n = s.size();
  std::vector<std::int32_t> parent;
  link_fragments(n, beams, parent);
  std::vector<std::int64_t> root_id(n, -1);
  std::vector<std::int32_t> roots;
  std::vector<double> mass;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t r = cluster_root(parent, static_cast<std::int32_t>(i));
    if (root_id[r] < 0) {
      root_id[r] = static_cast<std::int64_t>(roots.size());
      roots.push_back(r);
      mass.push_back(0.0);
    }
    mass[root_id[r]] += s.mass[i];
  }
  std::vector<std::int64_t> order(roots.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::int64_t a, std::int64_t b) { return mass[a] > mass[b]; });
  std::vector<std::int64_t> rank(roots.size());
  for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = static_cast<std::int64_t>(k);
  std::vector<std::int64_t> label(n);
  for (std::size_t i = 0; i < n; ++i)
    label[i] = rank[root_id[cluster_root(parent, static_cast<std::int32_t>(i))]];
  if (count) *count = roots.size();
  return label;
}

FragmentTable fragment_table(const ParticleState& s, const BeamSet& beams, V3 impact_direction,
                             std::vector<std::int64_t>* particle_fragment) {
  std::size_t nf = 0;
  std::vector<std::int64_t> label = label_fragments(s, beams, &nf);
  FragmentTable t;
  t.mass.assign(nf, 0.0);
  t.n_particles.assign(nf, 0);
  std::vector<V3> momentum(nf);
  double m0 = 0.0, m_min = s.size() ? s.mass[0] : 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::int64_t f = label[i];
    t.mass[f] += s.mass[i];
    ++t.n_particles[f];
    momentum[f] += s.mass[i] * s.v[i];
    m0 += s.mass[i];
    m_min = std::min(m_min, s.mass[i]);
  }
  const V3 d = (1.0 / norm(impact_direction)) * impact_direction;
  t.mass_rel.resize(nf);
  t.sample.assign(nf, 0);
  t.velocity.resize(nf);
  t.phi.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    t.mass_rel[f] = t.mass[f] / m0;
    const V3 v = (1.0 / t.mass[f]) * momentum[f];
    t.velocity[f] = {v.x, v.y, v.z};
    t.phi[f] = std::atan2(norm(cross(v, d)), dot(v, d));
  }
  t.source = Source::simulation;
  t.m0 = m0;
  t.detection_limit = m_min;
  t.program = "fragsim";
  if (particle_fragment) *particle_fragment = std::move(label);
  return t;
}

}  // namespace fragkit::sim
