#include "fragkit/sim/sample_density.hpp"

#include <numbers>

#include "fragkit/error.hpp"

namespace fragkit::sim {

double bulk_sphere_diameter(const SampleParams& s, const Packing& p) {
  return s.packing_file.empty() ? s.sphere_diameter : 2.0 * p.bounding_radius();
}

double bulk_solid_fraction(const SampleParams& s, const Packing& p) {
  const double d = bulk_sphere_diameter(s, p);
  return p.mass(1.0) / (std::numbers::pi / 6.0 * d * d * d);  // particle volume / sphere volume
}

double particle_density(const SampleParams& s, const Packing& p) {
  if (s.density_kind == DensityKind::particle) return s.density;
  if (p.size() == 0)
    throw Error::data("sample", "sample.density_kind = bulk needs particles to fill the sphere");
  return s.density / bulk_solid_fraction(s, p);  // rho_p phi = rho_bulk
}

}  // namespace fragkit::sim
