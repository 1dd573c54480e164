// Stable explicit time step from the stiffest beam and contact (docs/model.md §6).
#pragma once

#include "fragkit/sim/beam.hpp"
#include "fragkit/sim/contact.hpp"
#include "fragkit/sim/state.hpp"

namespace fragkit::sim {

/// Stable step bounds [s]: dt_max = 2/omega_max, omega_max^2 bounded by the Gershgorin row
/// sums of the mass-normalised stiffness matrix (beams: axial EA/l0, shear 12EI/l0^3,
/// bending 4EI/l0 and 2EI/l0, torsion GJ/l0, coupling 6EI/l0^2; the Timoshenko law's shear
/// and coupling divided by 1 + Phi, its moments a EI/l0 and |b| EI/l0 (beam.hpp); contacts: Hertz
/// stiffness at the overlap of a Hertz impact at v_est, up to 12 neighbours, plus the wall).
/// Without contacts the beam part is exact for a bonded pair or chain (2/sqrt(2k/m),
/// 2/sqrt(4k/m)). This is the velocity Verlet bound; the Engine halves it for Gear.
struct StableStep {
  double bound = 0.0;          ///< min of the two [s]
  double translational = 0.0;  ///< from the translational rows [s]
  double rotational = 0.0;     ///< from the rotational rows [s]
};

/// v_est: the largest relative speed expected at a contact [m/s].
StableStep stable_time_step(const ParticleState& s, const BeamSet& beams, const BeamMaterial& mat,
                            const ContactLaw& law, double v_est);

/// The same bound for the state as it is: the intact beams at their rest lengths now (a
/// healed beam is rebuilt at its pressed, shorter length, so stiffer), the wall and the
/// listed pairs (pair_i[p], pair_j[p]) at their overlaps now. The engine compares its step
/// with it during a run, since Hertz contacts stiffen with overlap (docs/model.md §6).
StableStep stable_time_step_now(const ParticleState& s, const BeamSet& beams,
                                const BeamMaterial& mat, const ContactLaw& law,
                                const std::vector<std::int32_t>& pair_i,
                                const std::vector<std::int32_t>& pair_j);

}  // namespace fragkit::sim
