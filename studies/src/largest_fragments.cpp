#include "fragkit/studies/largest_fragments.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "fragkit/error.hpp"

namespace fragkit::sim {

std::vector<LargestPair> largest_per_sample(const FragmentTable& t) {
  std::int64_t n_samples = 0;
  for (auto s : t.sample) n_samples = std::max(n_samples, s + 1);
  std::vector<LargestPair> out(static_cast<std::size_t>(n_samples));
  for (std::size_t i = 0; i < t.size(); ++i) {
    auto& p = out[static_cast<std::size_t>(t.sample[i])];
    const double m = t.mass_rel[i];
    if (m > p.m_max) {
      p.m_2nd = p.m_max;
      p.m_max = m;
    } else if (m > p.m_2nd) {
      p.m_2nd = m;
    }
  }
  return out;
}

namespace {

struct Group {
  double velocity;
  std::vector<LargestPair> impacts;
};

std::vector<Group> group_by_velocity(const FragmentTable& t, const std::vector<double>& velocity) {
  auto pairs = largest_per_sample(t);
  if (velocity.size() < pairs.size())
    throw Error::data("largest fragments",
                      fmt::format("sample id {} has no impact velocity ({} velocities given)",
                                  velocity.size(), velocity.size()));
  std::map<double, std::vector<LargestPair>> by_v;
  for (std::size_t s = 0; s < pairs.size(); ++s) by_v[velocity[s]].push_back(pairs[s]);
  std::vector<Group> out;
  for (auto& [v, list] : by_v) out.push_back({v, list});
  return out;
}

VelocityAverage average(double v, const std::vector<LargestPair>& impacts) {
  VelocityAverage a;
  a.velocity = v;
  a.realizations = static_cast<int>(impacts.size());
  const double n = static_cast<double>(impacts.size());
  for (auto& p : impacts) {
    a.m_max_mean += p.m_max / n;
    a.m_2nd_mean += p.m_2nd / n;
  }
  if (impacts.size() > 1) {
    double s_max = 0, s_2nd = 0;
    for (auto& p : impacts) {
      s_max += (p.m_max - a.m_max_mean) * (p.m_max - a.m_max_mean);
      s_2nd += (p.m_2nd - a.m_2nd_mean) * (p.m_2nd - a.m_2nd_mean);
    }
    a.m_max_err = std::sqrt(s_max / (n - 1) / n);
    a.m_2nd_err = std::sqrt(s_2nd / (n - 1) / n);
  }
  return a;
}

// Vertex of the parabola through the largest <M_2nd> and its neighbours.
std::pair<double, bool> peak(const std::vector<VelocityAverage>& a) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < a.size(); ++i)
    if (a[i].m_2nd_mean > a[k].m_2nd_mean) k = i;
  if (k == 0 || k + 1 == a.size()) return {a[k].velocity, a.size() > 1};
  const double x0 = a[k - 1].velocity, x1 = a[k].velocity, x2 = a[k + 1].velocity;
  const double y0 = a[k - 1].m_2nd_mean, y1 = a[k].m_2nd_mean, y2 = a[k + 1].m_2nd_mean;
  const double d0 = (y1 - y0) / (x1 - x0), d1 = (y2 - y1) / (x2 - x1);
  const double curv = (d1 - d0) / (x2 - x0);  // half the second derivative
  if (!(curv < 0)) return {x1, false};
  const double vertex = 0.5 * (x0 + x1) - d0 / (2 * curv);  // root of the derivative
  return {std::clamp(vertex, x0, x2), false};
}

}  // namespace

std::vector<VelocityAverage> average_by_velocity(const FragmentTable& t,
                                                 const std::vector<double>& velocity) {
  std::vector<VelocityAverage> out;
  for (auto& g : group_by_velocity(t, velocity)) out.push_back(average(g.velocity, g.impacts));
  return out;
}

CriticalVelocity critical_velocity(const FragmentTable& t, const std::vector<double>& velocity,
                                   int bootstrap, std::uint64_t seed) {
  auto groups = group_by_velocity(t, velocity);
  std::vector<VelocityAverage> avg;
  for (auto& g : groups) avg.push_back(average(g.velocity, g.impacts));
  CriticalVelocity c;
  std::tie(c.v_c, c.at_edge) = peak(avg);
  if (bootstrap > 0) {
    std::mt19937_64 rng(seed);
    double s = 0, s2 = 0;
    std::vector<LargestPair> draw;
    for (int b = 0; b < bootstrap; ++b) {
      for (std::size_t gi = 0; gi < groups.size(); ++gi) {
        auto& imp = groups[gi].impacts;
        std::uniform_int_distribution<std::size_t> pick(0, imp.size() - 1);
        draw.clear();
        for (std::size_t r = 0; r < imp.size(); ++r) draw.push_back(imp[pick(rng)]);
        avg[gi] = average(groups[gi].velocity, draw);
      }
      const double v = peak(avg).first;
      s += v;
      s2 += v * v;
    }
    const double mean = s / bootstrap;
    c.v_c_err = std::sqrt(std::max(0.0, s2 / bootstrap - mean * mean));
    c.bootstrap = bootstrap;
  }
  return c;
}

}  // namespace fragkit::sim
