// The fragment table (docs/file-formats.md §1): the one meeting point of scans, simulations
// and fits. Per fragment, SI units. Written by fragscan and fragsim, read by fragfit.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fragkit {
class H5Writer;
class H5Reader;
}  // namespace fragkit

namespace fragkit {

/// Where the fragments came from.
enum class Source { experiment, simulation, user };

/// Name used in files: "experiment", "simulation", "user".
const char* to_string(Source s);

/// One table of fragments, possibly from many samples (scans or impacts). The three
/// required columns are mass, mass_rel and sample; the optional columns are either
/// empty or have one entry per fragment.
struct FragmentTable {
  // --- required, one entry per fragment
  std::vector<double>
      mass;  ///< fragment mass [kg] (user data: any unit, see m0); all NaN when not calibrated
  std::vector<double> mass_rel;      ///< mass / m0 [1]; F(m) is plotted against this
  std::vector<std::int64_t> sample;  ///< id (>= 0) of the scan or impact the fragment came from

  // --- imaging only (empty otherwise)
  std::vector<std::int64_t> label;           ///< component label in its scan
  std::vector<std::int64_t> area_px;         ///< projected area w [pixels]
  std::vector<double> area_m2;               ///< projected area [m^2] (from the dpi)
  std::vector<double> cx_px, cy_px;          ///< centroid [pixels], x to the right, y down
  std::vector<double> sqrt_I1_I2;            ///< shape isotropy sqrt(I1/I2) >= 1 [1]
  std::vector<std::uint8_t> touches_border;  ///< 1 when the fragment touches the image border

  // --- simulation only (empty otherwise)
  std::vector<std::int64_t> n_particles;        ///< particles in the fragment
  std::vector<std::array<double, 3>> velocity;  ///< centre-of-mass velocity [m/s]
  std::vector<double> phi;                      ///< angle of velocity to impact direction [rad]

  // --- per sample (index = sample id; may be empty)
  std::vector<std::string> sample_names;  ///< scan file stem or impact name per sample id

  // --- attributes
  Source source = Source::user;
  /// Reference mass [kg]: the sample's initial mass (mass_rel = mass/m0). NaN: the masses
  /// are not calibrated (a scan batch without --sample-mass or --density): mass is NaN,
  /// mass_rel alone is known (relative to the batch) and detection_limit is relative too.
  double m0 = 1.0;
  double detection_limit =
      0.0;  ///< smallest mass the source resolves [kg] (relative when not calibrated); 0 = unknown
  std::string program;        ///< producing program, e.g. "fragscan"
  std::string version;        ///< its version
  std::string configuration;  ///< its full configuration (scene TOML, command line, ...)

  std::size_t size() const { return mass.size(); }
  /// false when only relative masses are known (m0 is NaN).
  bool calibrated() const { return !std::isnan(m0); }
  /// detection_limit / m0: the smallest resolvable relative mass.
  double detection_limit_rel() const {
    return detection_limit > 0 ? (calibrated() ? detection_limit / m0 : detection_limit) : 0.0;
  }

  /// Checks the invariants: equal lengths, masses finite and > 0, mass_rel = mass/m0 within
  /// 1e-9 relative (not calibrated: m0 and every mass NaN, mass_rel finite and > 0),
  /// sample ids >= 0, m0 finite and > 0, detection_limit finite and >= 0,
  /// at least one fragment. Throws fragkit::Error (data) naming `where` (a file name or
  /// program) and the offending column, row and value.
  void validate(const std::string& where) const;

  /// Keeps the fragments of one sample id (attributes copied).
  FragmentTable select_sample(std::int64_t id) const;
  /// Number of distinct sample ids.
  std::size_t sample_count() const;
  /// Appends `other`, shifting its sample ids past ours; attributes must agree on source.
  void append(const FragmentTable& other);
};

/// The HDF5 group that holds the table in every fragkit file.
inline constexpr const char* kFragmentGroup = "/fragments";

/// Reads a table: HDF5 (by signature), CSV (a header line naming at least "mass" or
/// "mass_rel"), or plain text (one mass a line; "#" comments; "# m0: <kg>" and
/// "# detection_limit: <kg>" recognised). Validates before returning; every problem is
/// a fragkit::Error naming the file, dataset or line.
FragmentTable read_table(const std::filesystem::path& path);
FragmentTable read_table_hdf5(const std::filesystem::path& path);
FragmentTable read_table_csv(const std::filesystem::path& path);
FragmentTable read_table_text(const std::filesystem::path& path);

/// Writes the table (validated first) as an HDF5 file holding only /fragments, through a
/// temporary name renamed when complete.
void write_table_hdf5(const FragmentTable& table, const std::filesystem::path& path);
/// Writes /fragments (datasets + attributes) into an open file, e.g. a simulation run file.
void write_table_group(const FragmentTable& table, fragkit::H5Writer& out);
/// Reads /fragments from an open file, e.g. a simulation run file.
FragmentTable read_table_group(const fragkit::H5Reader& in);

/// Writes the table as CSV (one row per fragment, attributes as leading "# key: value"
/// lines, full precision), through a temporary name renamed when complete. Columns, each
/// only when present: image (experiment) or run (otherwise) from sample_names, label,
/// area_px, area_m2, cx, cy, sqrt_I1_I2, touches_border, mass, mass_rel, sample,
/// n_particles, velocity_x, velocity_y, velocity_z, phi.
void write_table_csv(const FragmentTable& table, const std::filesystem::path& path);

}  // namespace fragkit
