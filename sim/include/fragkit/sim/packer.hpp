// The packer: a dense random packing of spheres with a narrow size distribution,
// carved from a larger periodic packing into a sphere and bonded along Delaunay edges
// (docs/model.md §1). Reproducible from a seed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"

namespace fragkit::sim {

/// A periodic cubic box of non-overlapping spheres. Lengths are in units of the mean
/// diameter drawn before the final overlap-removing scaling (which shrinks it by < 1 %).
struct BoxPacking {
  std::vector<Vec3> position;   ///< centres in [0, box_side)^3
  std::vector<double> radius;   ///< radii
  double box_side = 0;          ///< edge of the periodic cube
  double solid_fraction = 0;    ///< sphere volume / box volume [1]
  std::int64_t iterations = 0;  ///< minimiser iterations spent
  int stages = 0;               ///< compression stages that converged
};

/// Tuning of pack_periodic_box. The defaults (one quench of the gas at 0.625, the
/// fast-quench jamming point of soft spheres being about 0.64) give about 0.62.
struct BoxPackerOptions {
  double start_fraction = 0.625;  ///< solid fraction of the initial random gas [1]
  double fraction_step = 0.0;     ///< first compression step in solid fraction; 0 = one quench [1]
  double min_fraction_step = 0.005;  ///< stop when the step has been halved below this [1]
  double overlap_tolerance = 2e-3;   ///< stage converged when every overlap < tol x (r_i + r_j) [1]
  int stage_iterations = 500;        ///< minimiser iterations allowed per compression stage
  int initial_iterations = 10000;    ///< minimiser iterations allowed for the initial gas
  int threads = 0;                   ///< OpenMP threads; 0 = default
  std::size_t parallel_threshold = 20000;  ///< use threads only above this many spheres
};

/// Packs n spheres, diameters uniform in [1 - size_spread, 1 + size_spread] (mean 1 before
/// the final scaling), in a periodic cube: random gas, then optional compression in stages, each
/// relaxed by FIRE minimisation of the harmonic overlap energy (Bitzek et al., PRL 97, 170201,
/// 2006) on a Verlet list; a stage that does not relax ends the compression (jamming), the last
/// relaxed state is kept and all radii are scaled so that no two spheres overlap. Deterministic for
/// a seed (independent of the thread count). Throws fragkit::Error (parameter) for n < 1 or a
/// spread outside [0, 0.5).
BoxPacking pack_periodic_box(std::size_t n, double size_spread, std::uint64_t seed,
                             const BoxPackerOptions& options = {});

/// pack_periodic_box from options.start_fraction; when that gas does not relax (near jamming,
/// fragkit::Error numerical), again 0.0025 lower, until `floor_fraction` (no lower than
/// options.start_fraction itself when that is below it). Deterministic. `*used` (when not null)
/// receives the start fraction that relaxed. Throws fragkit::Error (parameter) naming `key`
/// when even the floor does not relax, and what pack_periodic_box throws otherwise.
BoxPacking pack_periodic_box_densest(std::size_t n, double size_spread, std::uint64_t seed,
                                     const BoxPackerOptions& options, double floor_fraction,
                                     const std::string& key, double* used = nullptr);

/// Reorders spheres (positions [any unit] and radii together) along cells of side about 2
/// units, z-major, over the cube [0, L)^3, so that neighbours are close in memory.
void sort_spatially(std::vector<Vec3>& position, std::vector<double>& radius, double L);

/// What pack_sphere did, for reports and tests.
struct PackReport {
  std::size_t box_particles = 0;   ///< spheres in the larger periodic packing
  double bulk_solid_fraction = 0;  ///< solid fraction of the periodic packing [1]
  /// gas fraction the packer started from (sample.packer_start_fraction, or lower when that
  /// did not relax) [1]; 0 when read from a file or the cache
  double start_fraction = 0;
  double sphere_solid_fraction = 0;  ///< Packing::solid_fraction() of the carved sphere [1]
  /// Packing::core_solid_fraction(): the sphere without its surface layer [1]
  double core_solid_fraction = 0;
  double coordination_number = 0;  ///< bonds per particle in the sphere [1]
  std::int64_t iterations = 0;     ///< minimiser iterations
  double pack_seconds = 0;         ///< wall time of the packing [s]
  double bond_seconds = 0;         ///< wall time of the Delaunay bonding [s]
  bool from_cache = false;         ///< true when read from SampleParams::cache_dir
  bool bonded_by_rule = false;     ///< bonds made by sample.bonding (not read from a file)
  std::string cache_file;          ///< cache file used or written (empty if no cache)
};

/// Makes the sample of a scene: packs about 3 x target_particles spheres in a periodic box
/// (the sphere plus two mean diameters of margin to each face),
/// bonds the Delaunay edges of all their centres that sample.bonding keeps (delaunay: no longer
/// than bond_length_factor x (r_i + r_j); touching: gap l0/(r_i + r_j) - 1 < touching_gap),
/// carves the target_particles spheres nearest the box centre (measured to their far side)
/// into a sphere of diameter sphere_diameter [m] centred on the origin, and keeps the bonds
/// between survivors. Particles are ordered along space-filling cells for locality. Reads
/// and writes the cache when sample.cache_dir is set (see packing_file.hpp). Ignores
/// sample.packing_file (use load_sample for the dispatch).
Packing pack_sphere(const SampleParams& sample, PackReport* report = nullptr, int threads = 0);

/// The sample of a scene: read from sample.packing_file when set (text lengths multiplied by
/// `length_unit` [m per file unit], e.g. 1e-3 for millimetres; bonded by Delaunay edges under
/// sample.bonding if the file has no bonds and bond_file is empty; bonds given by the file or
/// bond_file are kept whatever the rule), else pack_sphere (with the cache).
Packing load_sample(const SampleParams& sample, PackReport* report = nullptr, int threads = 0);

}  // namespace fragkit::sim
