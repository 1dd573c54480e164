// Largest and second-largest fragments against impact velocity, and the critical
// velocity v_c of the damage-fragmentation transition (paper Fig. 3a): v_c is where
// <M_2nd> has its maximum.
#pragma once

#include <cstdint>
#include <vector>

#include "fragkit/fragment_table.hpp"

namespace fragkit::sim {

/// The two largest fragment masses of one impact, relative to m0 [1]. m_2nd is 0 when
/// the impact left a single piece.
struct LargestPair {
  double m_max = 0;
  double m_2nd = 0;
};

/// M_max and M_2nd of every sample id in the table (index = sample id; ids without
/// fragments give {0, 0}).
std::vector<LargestPair> largest_per_sample(const FragmentTable& table);

/// Averages over the realizations at one impact velocity.
struct VelocityAverage {
  double velocity = 0;    ///< impact velocity v0 [m/s]
  int realizations = 0;   ///< impacts averaged
  double m_max_mean = 0;  ///< <M_max>/M0 [1]
  double m_max_err = 0;   ///< standard error of the mean [1] (0 for one realization)
  double m_2nd_mean = 0;  ///< <M_2nd>/M0 [1]
  double m_2nd_err = 0;   ///< standard error of the mean [1]
};

/// Groups samples by velocity (velocity[sample id] in m/s; exact equality groups) and
/// averages M_max and M_2nd; sorted by velocity. Throws fragkit::Error (data) when the
/// table has a sample id without a velocity.
std::vector<VelocityAverage> average_by_velocity(const FragmentTable& table,
                                                 const std::vector<double>& velocity);

/// The critical velocity with its uncertainty.
struct CriticalVelocity {
  double v_c = 0;  ///< [m/s]: maximum of a parabola through the largest <M_2nd> and its neighbours
  /// [m/s]: bootstrap standard deviation over realizations (0 if not computed)
  double v_c_err = 0;
  bool at_edge = false;  ///< the maximum is at the first or last velocity: v_c is only bounded
  int bootstrap = 0;     ///< resamples used for v_c_err
};

/// v_c from per-velocity averages: the velocity of the largest <M_2nd>, refined by the vertex
/// of the parabola through it and its two neighbours (kept inside their interval). With
/// `bootstrap` > 0 the realizations at each velocity are resampled with replacement (seeded)
/// and v_c_err is the standard deviation of the resampled v_c.
CriticalVelocity critical_velocity(const FragmentTable& table, const std::vector<double>& velocity,
                                   int bootstrap = 0, std::uint64_t seed = 1);

}  // namespace fragkit::sim
