// Hertz contacts between overlapping particles (bonded or not, as in Carmona et al. 2008)
// and between a particle and the wall z = 0, with small normal damping and optional
// Coulomb friction; and the neighbour list that finds the candidate pairs.
//
// Effective modulus convention (textbook Hertz, Johnson "Contact Mechanics" §4):
//   1/E* = (1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2, 1/R = 1/R_1 + 1/R_2 (wall: R = R_i),
//   F_n = (4/3) E* sqrt(R) xi^(3/2), U = (8/15) E* sqrt(R) xi^(5/2), xi = overlap [m].
// For two identical particles E* = E/(2(1 - nu^2)) (half of Carmona's printed prefactor).
#pragma once

#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "fragkit/sim/scene.hpp"
#include "fragkit/sim/state.hpp"
#include "fragkit/sim/vector3.hpp"

namespace fragkit::sim {

/// Contact law parameters derived from a scene.
struct ContactLaw {
  double e_star_pair = 0.0;         ///< E* particle-particle [Pa]
  double e_star_wall = 0.0;         ///< E* particle-wall [Pa]
  double normal_damping = 0.0;      ///< gamma_n [1/s]: F_d = -gamma_n m_eff v_n
  double friction = 0.0;            ///< Coulomb mu [1]; 0 = no friction
  double tangential_damping = 0.0;  ///< gamma_t [1/s]: F_t = -min(mu F_n, gamma_t m_eff |v_t|) v_t^

  static ContactLaw from_scene(const ContactParams& c, const WallParams& w);
};

/// Hertz normal force magnitude (4/3) E* sqrt(R) xi^(3/2) [N] for overlap xi > 0 [m].
inline double hertz_force(double e_star, double r_eff, double xi) {
  return (4.0 / 3.0) * e_star * std::sqrt(r_eff * xi) * xi;
}
/// Hertz elastic energy (8/15) E* sqrt(R) xi^(5/2) [J].
inline double hertz_energy(double e_star, double r_eff, double xi) {
  return (8.0 / 15.0) * e_star * std::sqrt(r_eff * xi) * xi * xi;
}
/// Hertz contact stiffness dF/dxi = 2 E* sqrt(R xi) [N/m].
inline double hertz_stiffness(double e_star, double r_eff, double xi) {
  return 2.0 * e_star * std::sqrt(r_eff * xi);
}
/// Maximum overlap of a Hertz impact at relative speed v [m/s] with reduced mass m [kg]:
/// (15 m v^2 / (16 sqrt(R) E*))^(2/5) [m] (Johnson §11.4).
inline double hertz_max_overlap(double e_star, double r_eff, double m_eff, double v) {
  return std::pow(15.0 * m_eff * v * v / (16.0 * std::sqrt(r_eff) * e_star), 0.4);
}

/// The neighbour list's validity rule for one particle: its displacement since the build
/// less the common translation, e [m], is beyond its margin m [m] (NeighbourList::margin),
/// so the list must be rebuilt.
inline bool beyond_margin(V3 e, double m) { return norm2(e) > m * m; }

/// Verlet list of particle pairs closer than r_i + r_j + skin, built with a cell grid of
/// edge 2 r_max + skin whose occupied cells only are stored (fragments flying apart do not
/// coarsen it).
/// Each particle gets a margin m_i >= skin/2 at the build with m_i + m_j <= the gap
/// d_ij - r_i - r_j of every pair not listed. The list stays valid (every touching pair is
/// listed) while each particle moved less than its margin relative to a common translation c
/// (any c: it changes no pair distance; needs_rebuild takes the mean displacement, the engine
/// the predicted one in its drift pass): |d_i - d_j| <= |d_i - c| + |d_j - c| < gap. A lone
/// splinter gets up to about r_max + skin (nearest particle found in the 5 x 5 x 5 cells),
/// so it does not force a rebuild every skin/2 of its flight; a sphere flying at v0 none.
class NeighbourList {
 public:
  /// skin [m]: extra search distance beyond touching.
  explicit NeighbourList(double skin = 0.0) : skin_(skin) {}
  void set_skin(double skin) { skin_ = skin; }
  double skin() const { return skin_; }

  /// Builds the list for the current positions (reuses its buffers). Pairs (i, j) have
  /// i < j and come in ascending order of i (the engine's work split relies on it). With
  /// threads > 1 the pair search runs on contiguous ranges of i in parallel; the list and
  /// the margins are the same (same pairs, same order) for every thread count.
  void build(const ParticleState& s, int threads = 1);
  /// True when some particle moved more than its margin relative to the mean displacement.
  bool needs_rebuild(const ParticleState& s) const;
  /// Particle i's margin at the last build [m]: >= skin/2, and m_i + m_j <= d_ij - r_i - r_j
  /// for every pair not listed. Between builds no distance |x_i - x_j| changed by more than
  /// m_i + m_j.
  double margin(std::size_t i) const { return margin_[i]; }
  const double* margins() const { return margin_.data(); }
  /// Listed pairs (i, j > i) of particle i that touched at the last build (d < r_i + r_j).
  std::int32_t touching(std::size_t i) const { return touching_[i]; }

  const std::vector<std::int32_t>& first() const { return pi_; }
  const std::vector<std::int32_t>& second() const { return pj_; }
  std::size_t size() const { return pi_.size(); }
  std::int64_t builds() const { return builds_; }
  /// Positions at the last build [m] (checkpoints).
  const std::vector<V3>& reference_positions() const { return x_ref_; }
  /// Replaces the list by the one built at the saved reference positions x_ref [m] for
  /// particles of these radii [m] (checkpoints): its pairs are rebuilt and must equal the
  /// saved `first`, `second` (else Error::data: another scene or version); with the build
  /// count, a restored run rebuilds exactly when the uninterrupted one does.
  void restore(const std::vector<std::int32_t>& first, const std::vector<std::int32_t>& second,
               std::vector<V3> x_ref, std::int64_t builds, const std::vector<double>& radius);
  /// Heap memory of the list and its grid [bytes].
  std::size_t memory_bytes() const {
    std::size_t m =
        (pi_.capacity() + pj_.capacity() + cell_of_.capacity() + cell_start_.capacity() +
         sorted_.capacity() + sorted_tmp_.capacity() + rows_.capacity()) *
            sizeof(std::int32_t) +
        (key_.capacity() + key_tmp_.capacity() + cell_key_.capacity()) * sizeof(std::int64_t) +
        x_ref_.capacity() * sizeof(V3) + margin_.capacity() * sizeof(double) +
        touching_.capacity() * sizeof(std::int32_t);
    for (const auto& v : range_pairs_) m += v.capacity() * sizeof(std::int32_t);
    return m;
  }

 private:
  double skin_;
  std::vector<std::int32_t> pi_, pj_;
  std::vector<V3> x_ref_;
  // the build's grid (contact.cpp): particles sorted by cell key, occupied cells only
  std::vector<std::int64_t> key_, key_tmp_, cell_key_;
  std::vector<std::int32_t> cell_of_, cell_start_, sorted_, sorted_tmp_, rows_;
  std::vector<std::vector<std::int32_t>>
      range_pairs_;                       // parallel build: pairs of each range (contact.cpp)
  std::vector<std::size_t> range_count_;  // parallel build: first pair of each range
  std::int64_t builds_ = 0;
  std::vector<double> margin_;          // per particle [m] (margin())
  std::vector<std::int32_t> touching_;  // per particle (touching())
  double grid_h_ = 0.0;                 // the last build's grid: cell edge [m]
  double rmax_ = 0.0;                   // ... largest radius [m]
  std::int64_t grid_n_[3] = {1, 1, 1};  // ... cells per axis
  // the grid of a build at x_ref_: sorted_, cell_of_, cell_key_, cell_start_ and rows_
  void build_cells(const double* radius);
  // pairs and margins at x_ref_ for particles of these radii
  void build_lists(const double* radius, int threads);
  // the first occupied cell (index into cell_key_) with a key >= key, searched from `from`
  std::size_t seek_cell(std::size_t from, std::int64_t key) const;
  // the nearest particle to i in the 5 x 5 x 5 cells but not the 3 x 3 x 3, squared [m^2]
  double outer_ring_d2(std::size_t i) const;
  // m_i from the nearest unlisted particle in the 3 x 3 x 3 cells (squared distance [m^2])
  double margin_for(std::size_t i, double unlisted_d2, double radius_i) const;
};

}  // namespace fragkit::sim
