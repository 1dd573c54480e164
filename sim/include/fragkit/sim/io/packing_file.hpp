// Packing files: plain text from other tools (gengeo, YADE: "id x y z r" or "x y z r",
// optional bond list "i j [tag]"), and fragkit's HDF5 layout (/packing/position n x 3 [m],
// /packing/radius n [m], /packing/bonds m x 2), which is also the packer's cache format
// and part of every run file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/sim/packing.hpp"
#include "fragkit/sim/scene.hpp"

namespace fragkit {
class H5Writer;
class H5Reader;
}  // namespace fragkit

namespace fragkit::sim {

/// The HDF5 group holding a packing in fragkit files.
inline constexpr const char* kPackingGroup = "/packing";

/// A packing read from text, with the particle ids of the file (empty when the file has
/// no id column; bonds then refer to 0-based line order).
struct TextPacking {
  Packing packing;
  std::vector<std::int64_t> id;  ///< id column of the file, one per particle, or empty
};

/// Reads "x y z r" or "id x y z r" lines (whitespace or commas; '#' comments and blank lines
/// skipped; the first data line fixes the column count). Lengths are multiplied by
/// length_unit [m per file unit] (1e-3 for millimetres). Throws fragkit::Error naming the
/// file and line for a missing file, a wrong column count, a non-number, a radius <= 0, a
/// duplicate id, or no particles.
TextPacking read_packing_text(const std::filesystem::path& path, double length_unit = 1.0);

/// Reads a bond list "i j [tag]" (tag ignored) for `packing`: i, j are file ids when
/// `id` is non-empty, else 0-based indices. Returns pairs i < j, sorted, duplicates merged.
/// Throws fragkit::Error naming the file and line for unknown ids, out-of-range indices,
/// self-bonds, wrong column counts and non-integers.
std::vector<BondPair> read_bonds_text(const std::filesystem::path& path, std::size_t particles,
                                      const std::vector<std::int64_t>& id = {});

/// Writes `packing` under /packing: position (n x 3) [m], radius (n) [m], bonds (m x 2, int32),
/// attributes seed, origin, solid_fraction, coordination_number.
void write_packing_group(const Packing& packing, fragkit::H5Writer& out);
/// Reads /packing from an open file (bonds optional); checks shapes and values.
Packing read_packing_group(const fragkit::H5Reader& in);

/// Writes a packing-only HDF5 file through a temporary name; `cache_key` (if non-empty)
/// is stored as attribute /packing@cache_key.
void write_packing_hdf5(const Packing& packing, const std::filesystem::path& path,
                        const std::string& cache_key = "");
/// Reads a packing-only HDF5 file (or any fragkit file with /packing, e.g. a run file).
Packing read_packing_hdf5(const std::filesystem::path& path);

/// Reads a packing: HDF5 by signature, else text (lengths x length_unit [m]); then bonds
/// from bond_file if given (text, ids as in the packing file), replacing any in the file.
Packing read_packing(const std::filesystem::path& path, double length_unit = 1.0,
                     const std::filesystem::path& bond_file = {});

/// The cache key of the packer's output for these sample parameters (a canonical text of
/// every parameter that changes the packing, plus the packer version).
std::string packing_cache_key(const SampleParams& sample);
/// "<cache_dir>/packing-<16 hex digits of FNV-1a(key)>.h5".
std::filesystem::path packing_cache_path(const SampleParams& sample);

}  // namespace fragkit::sim
