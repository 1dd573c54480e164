#include "fragkit/sim/render/damage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "fragkit/error.hpp"

namespace fragkit::sim {

std::vector<double> broken_beam_share(const FinalState& s, std::int64_t initial_beams) {
  const std::size_t m = s.beam_i.size(), n = s.x.size();
  if (s.beam_j.size() != m || s.beam_intact.size() != m)
    throw Error::data("render", fmt::format("beam columns of {} (i), {} (j), {} (intact) entries",
                                            m, s.beam_j.size(), s.beam_intact.size()));
  if (initial_beams > static_cast<std::int64_t>(m))
    throw Error::data(
        "render", fmt::format("{} initial beams, but the state lists {} beams", initial_beams, m));
  const std::size_t m0 = initial_beams < 0 ? m : static_cast<std::size_t>(initial_beams);
  std::vector<std::int64_t> beams(n, 0), broken(n, 0);
  for (std::size_t b = 0; b < m0; ++b) {
    const std::int32_t i = s.beam_i[b], j = s.beam_j[b];
    if (i < 0 || j < 0 || static_cast<std::size_t>(i) >= n || static_cast<std::size_t>(j) >= n)
      throw Error::data("render",
                        fmt::format("beam {} joins particles {} and {} of {}", b, i, j, n));
    ++beams[i], ++beams[j];
    if (!s.beam_intact[b]) ++broken[i], ++broken[j];
  }
  std::vector<double> share(n, -1.0);
  for (std::size_t i = 0; i < n; ++i)
    if (beams[i] > 0) share[i] = static_cast<double>(broken[i]) / static_cast<double>(beams[i]);
  return share;
}

Rgb damage_colour(double share) {
  if (share < 0) return kNoBeamColour;
  struct Stop {
    double at;
    std::array<double, 3> c;
  };
  static constexpr std::array<Stop, 5> kStops = {{{0.0, {200, 200, 200}},
                                                  {0.15, {253, 208, 120}},
                                                  {0.35, {245, 140, 50}},
                                                  {0.6, {210, 30, 30}},
                                                  {1.0, {80, 0, 30}}}};
  const double x = std::min(share, 1.0);
  std::size_t k = 1;
  while (k + 1 < kStops.size() && x > kStops[k].at) ++k;
  const Stop &a = kStops[k - 1], &b = kStops[k];
  const double t = (x - a.at) / (b.at - a.at);
  Rgb out;
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<std::uint8_t>(std::lround(a.c[c] + t * (b.c[c] - a.c[c])));
  return out;
}

std::vector<Rgb> damage_colours(const std::vector<double>& share) {
  std::vector<Rgb> out(share.size());
  std::transform(share.begin(), share.end(), out.begin(), damage_colour);
  return out;
}

double cut_plane_y(const FinalState& s) {
  check_render_input(s);
  const bool masses = s.mass.size() == s.x.size();
  double wy = 0, w = 0;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const double m = masses ? s.mass[i] : s.radius[i] * s.radius[i] * s.radius[i];
    wy += m * s.y[i];
    w += m;
  }
  return w > 0 ? wy / w : 0.0;
}

double default_cut_slab(const FinalState& s) {
  check_render_input(s);
  double r = 0;
  for (const double ri : s.radius) r += ri;
  return 4.0 * r / static_cast<double>(s.radius.size());  // 2 diameters
}

std::vector<std::uint8_t> cut_slab_mask(const FinalState& s, double y_c, double slab) {
  std::vector<std::uint8_t> in(s.y.size());
  for (std::size_t i = 0; i < s.y.size(); ++i) in[i] = std::abs(s.y[i] - y_c) < 0.5 * slab;
  return in;
}

}  // namespace fragkit::sim
