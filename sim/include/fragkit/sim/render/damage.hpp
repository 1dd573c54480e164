// Cracks in a picture: particles shaded by the share of their beams that broke, and the
// mid-plane cut through the sphere (paper Fig. 1b shows the meridional cracks of a sphere
// that stayed in one piece, which fragment colours cannot show).
#pragma once

#include <cstdint>
#include <vector>

#include "fragkit/sim/render/render.hpp"
#include "fragkit/sim/simulation.hpp"

namespace fragkit::sim {

/// Colour of particles that had no initial beam (their broken share is undefined).
inline constexpr Rgb kNoBeamColour{70, 70, 70};

/// Per particle, broken / initial beams [1]: over the first `initial_beams` beams of `state`
/// (the sample's bonds; FinalState lists them first, then beams made for healing), the share
/// of those touching the particle that are not intact at the end (a healed beam that is intact
/// again counts as intact). -1 for a particle without an initial beam. initial_beams < 0 means
/// all beams. Throws fragkit::Error (data) when the beam columns differ in length, a beam index
/// is out of range, or initial_beams exceeds the beam count.
std::vector<double> broken_beam_share(const FinalState& state, std::int64_t initial_beams = -1);

/// The damage colour ramp: share 0 light grey (200, 200, 200), 0.15 pale orange
/// (253, 208, 120), 0.35 orange (245, 140, 50), 0.6 red (210, 30, 30), 1 dark red (80, 0, 30),
/// linear in between; a share < 0 (no beam) kNoBeamColour. Shares above 1 are clamped.
Rgb damage_colour(double share);
/// damage_colour of each share.
std::vector<Rgb> damage_colours(const std::vector<double>& share);

/// The y of the cut plane: the mass-weighted mean y of all particles [m] (y-momentum is
/// conserved, the wall being frictionless with normal z, so this is the initial centre's y:
/// the plane y = y_c holds the impact axis). Without masses, weights r^3. Throws as
/// check_render_input.
double cut_plane_y(const FinalState& state);

/// The default slab of the cut: 2 mean particle diameters [m]. Throws as check_render_input.
double default_cut_slab(const FinalState& state);

/// 1 for particles whose centre lies in the slab |y - y_c| < slab / 2, else 0.
std::vector<std::uint8_t> cut_slab_mask(const FinalState& state, double y_c, double slab);

}  // namespace fragkit::sim
