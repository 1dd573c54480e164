// Block contact kernel (contact_block.hpp) against the scalar reference pair_loads: the
// same loads, powers and touching flags on random pairs (apart, touching, deep), with and
// without damping and friction, a pair without slip, and lane independence.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/contact_block.hpp"
#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/state.hpp"

using namespace fragkit::sim;

namespace {

constexpr double kR = 1e-4;  // particle radius [m]

double rel(V3 a, V3 b, double floor) { return norm(a - b) / std::max({norm(a), norm(b), floor}); }

// n pairs (2k, 2k+1) at centre distances 1.6 r ... 2.4 r (about half touching), random
// radii, velocities and spins
ParticleState random_pairs(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ParticleState s;
  for (int k = 0; k < n; ++k) {
    const V3 x{u(rng) * 1e-3, u(rng) * 1e-3, u(rng) * 1e-3};
    V3 d{u(rng), u(rng), u(rng)};
    d = ((2.0 + 0.4 * u(rng)) * kR / norm(d)) * d;
    s.add(x, kR * (1.0 + 0.2 * u(rng)), 2500.0);
    s.add(x + d, kR * (1.0 + 0.2 * u(rng)), 2500.0);
  }
  for (auto& v : s.v) v = {u(rng), u(rng), u(rng)};
  for (auto& w : s.w) w = {1e4 * u(rng), 1e4 * u(rng), 1e4 * u(rng)};
  return s;
}

ContactLaw law_with(double damping, double friction) {
  ContactParams c;
  c.normal_damping = damping;
  c.friction_coefficient = friction;
  c.tangential_damping = 1e4;
  ContactLaw law = ContactLaw::from_scene(c, WallParams{});
  return law;
}

// worst relative difference of the block loads from pair_loads over all pairs, in blocks
// of consecutive pairs (the last padded); counts touching-flag mismatches
double max_rel_difference(const ParticleState& s, const ContactLaw& law, bool friction,
                          int* flag_mismatches, int* touching_pairs) {
  const int n = static_cast<int>(s.size() / 2);
  double worst = 0.0;
  for (int p0 = 0; p0 < n; p0 += kPairLanes) {
    std::int32_t i[kPairLanes], j[kPairLanes];
    for (int l = 0; l < kPairLanes; ++l) {
      const int p = p0 + l < n ? p0 + l : p0;
      i[l] = 2 * p;
      j[l] = 2 * p + 1;
    }
    PairBlock blk;
    pair_block_loads(s, law, friction, i, j, blk);
    for (int l = 0; l < kPairLanes; ++l) {
      const PairLoads ref = pair_loads(s, law, friction, i[l], j[l]);
      if (ref.touching != blk.touching[l]) ++*flag_mismatches;
      if (!ref.touching) continue;
      ++*touching_pairs;
      const double f_scale = 1e-12 * hertz_force(law.e_star_pair, kR, kR);  // floor [N]
      worst = std::max(worst, rel(blk.f_j(l), ref.f_j, f_scale));
      worst = std::max(worst, rel(blk.m_i(l), ref.m_i, f_scale * kR));
      worst = std::max(worst, rel(blk.m_j(l), ref.m_j, f_scale * kR));
      worst = std::max(worst,
                       std::abs(blk.power[l] - ref.power) / std::max(std::abs(ref.power), 1e-300));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE(
    "Contact block: loads equal pair_loads to rounding, with and without damping and friction",
    "[sim][contact]") {
  const double damping = GENERATE(0.0, 1e3);
  const double friction = GENERATE(0.0, 0.5);
  const ParticleState s = random_pairs(401, 9);
  int flags = 0, touching = 0;
  INFO("damping " << damping << " 1/s, friction " << friction);
  CHECK(max_rel_difference(s, law_with(damping, friction), friction > 0.0, &flags, &touching) <
        1e-14);
  CHECK(flags == 0);
  CHECK(touching > 100);  // about half of the pairs touch: both lanes kinds are exercised
  CHECK(touching < 300);
}

TEST_CASE("Contact block: no slip (v_t = 0) gives no friction load, as pair_loads",
          "[sim][contact]") {
  ParticleState s;
  s.add({0, 0, 0}, kR, 2500.0);
  s.add({1.9 * kR, 0, 0}, kR, 2500.0);
  s.v[1] = {-1.0, 0, 0};  // normal approach only
  const ContactLaw law = law_with(1e3, 0.5);
  const std::int32_t i[kPairLanes] = {0, 0, 0, 0}, j[kPairLanes] = {1, 1, 1, 1};
  PairBlock blk;
  pair_block_loads(s, law, true, i, j, blk);
  const PairLoads ref = pair_loads(s, law, true, 0, 1);
  REQUIRE(ref.touching);
  CHECK(blk.touching[0]);
  CHECK(norm(blk.m_i(0)) == 0.0);
  CHECK(norm(blk.m_j(0)) == 0.0);
  CHECK(rel(blk.f_j(0), ref.f_j, 0.0) < 1e-14);
  CHECK(blk.f_j(0).x > 0.0);  // repulsive: pushes j along +x
  CHECK(blk.power[0] == Approx(ref.power).epsilon(1e-14));
}

TEST_CASE("Contact block: a lane's loads do not depend on the other lanes (bit for bit)",
          "[sim][contact]") {
  const ParticleState s = random_pairs(8, 4);
  const ContactLaw law = law_with(1e3, 0.5);
  // find a touching pair, evaluate it in lane 0 and in lane 3 among others
  int p = 0;
  while (p < 8 && !pair_loads(s, law, true, 2 * p, 2 * p + 1).touching) ++p;
  REQUIRE(p < 8);
  const std::int32_t i1[kPairLanes] = {2 * p, 0, 2, 4}, j1[kPairLanes] = {2 * p + 1, 1, 3, 5};
  const std::int32_t i2[kPairLanes] = {6, 8, 10, 2 * p}, j2[kPairLanes] = {7, 9, 11, 2 * p + 1};
  PairBlock a, b;
  pair_block_loads(s, law, true, i1, j1, a);
  pair_block_loads(s, law, true, i2, j2, b);
  CHECK(a.fx[0] == b.fx[3]);
  CHECK(a.fy[0] == b.fy[3]);
  CHECK(a.fz[0] == b.fz[3]);
  CHECK(a.mix[0] == b.mix[3]);
  CHECK(a.mjy[0] == b.mjy[3]);
  CHECK(a.power[0] == b.power[3]);
}

TEST_CASE("Contact block: the touching pre-filter flags exactly the lanes the full kernel flags",
          "[sim][contact]") {
  const ParticleState s = random_pairs(2003, 17);
  const ContactLaw law = law_with(1e3, 0.5);
  int touching = 0, mismatches = 0;
  for (int p0 = 0; p0 < 2003; p0 += kPairLanes) {
    std::int32_t i[kPairLanes], j[kPairLanes];
    for (int l = 0; l < kPairLanes; ++l) {
      const int p = p0 + l < 2003 ? p0 + l : p0;
      i[l] = 2 * p, j[l] = 2 * p + 1;
    }
    PairBlock blk;
    pair_block_loads(s, law, true, i, j, blk);
    const int mask = pair_block_touching(s, i, j);
    for (int l = 0; l < kPairLanes; ++l) {
      if (((mask >> l & 1) != 0) != blk.touching[l]) ++mismatches;
      touching += blk.touching[l];
    }
  }
  CHECK(mismatches == 0);
  CHECK(touching > 500);  // both kinds of lanes occur
  CHECK(touching < 1500);
}
