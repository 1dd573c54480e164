// Which density a scene means: sample.density is the particles' material density
// (density_kind = particle, the default) or the bulk density of the sphere as a whole
// (bulk): then every particle gets rho_bulk / phi, phi the solid fraction of the sphere
// (particle volume / (pi D^3 / 6)), so that the sphere's mass is rho_bulk pi D^3 / 6.
#pragma once

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"

namespace fragkit::sim {

/// Diameter D of the sphere the bulk density refers to [m]: sample.sphere_diameter for a
/// sample made by the packer (it carves exactly that sphere), the bounding-sphere diameter
/// 2 Packing::bounding_radius() of a packing read from sample.packing_file.
double bulk_sphere_diameter(const SampleParams& sample, const Packing& sphere);

/// Solid fraction of the sphere: total particle volume / (pi D^3 / 6), D = bulk_sphere_diameter
/// [1].
double bulk_solid_fraction(const SampleParams& sample, const Packing& sphere);

/// The particles' material density [kg/m^3]: sample.density (particle) or sample.density /
/// bulk_solid_fraction (bulk). `sphere` is the scene's sample (the engine's packing in an impact).
/// Throws fragkit::Error (data) for bulk with an empty packing.
double particle_density(const SampleParams& sample, const Packing& sphere);

}  // namespace fragkit::sim
