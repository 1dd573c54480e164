// Many scans -> one fragment table: parallel analysis, mass calibration m ~ w^(3/2),
// per-scan and batch summaries, the shape check of the paper's Fig. 1 inset.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fragkit/fragment_table.hpp"
#include "fragkit/imaging/scan_analysis.hpp"

namespace fragkit::imaging {

/// Called after each scan finishes (from worker threads, serialised): scans done so
/// far, total, and the scan's result.
using ProgressFn = std::function<void(std::size_t done, std::size_t total, const ScanResult&)>;

/// Analyses `paths` with `threads` workers (>= 1; each scan on one thread, so OpenCV's
/// own threading is limited to 1 while several scans run). Overlays, when
/// `overlay_dir` is set, go to "<overlay_dir>/<stem>_overlay.png". Results are in input
/// order. The first failing file (in input order) is rethrown after all workers stop.
std::vector<ScanResult> analyze_batch(const std::vector<std::filesystem::path>& paths,
                                      const ScanParams& params, int threads,
                                      const std::filesystem::path& overlay_dir = {},
                                      const ProgressFn& progress = {});

/// Mass from projected area, m = k A^(3/2) (paper: m ~ w^(3/2) for isotropic fragments).
/// k comes from density and shape factor, k = shape_factor * density (a sphere seen
/// from above has shape_factor 4 / (3 sqrt(pi)) = 0.7523), or, when only the weighed
/// sample mass is given, from sum(m) = sample_mass over the batch's kept fragments. With
/// neither, the masses are not calibrated: mass_rel = A^(3/2) / sum over the batch of
/// A^(3/2) (the exponent needs only relative masses), mass [kg] and m0 are NaN.
struct MassCalibration {
  double sample_mass_kg = 0;  ///< weighed mass of all fragments of the batch [kg]; 0 = not weighed
  double density_kg_m3 = 0;   ///< material density [kg/m^3]; 0 = not given
  double shape_factor = 0;    ///< m / (density A^(3/2)) [1]; 0 = not given
  double m0_kg = 0;  ///< reference mass m0 [kg]; 0 = sample_mass_kg if given, else the batch's
                     ///< total fragment mass
  /// density_kg_m3 and shape_factor both or neither; m0_kg only with a calibration.
  void validate() const;
  /// sample_mass_kg > 0, or density_kg_m3 > 0 and shape_factor > 0: absolute masses.
  bool calibrated() const { return sample_mass_kg > 0 || density_kg_m3 > 0; }
};

/// Per-scan line of the summary.
struct ScanSummary {
  std::string name;
  std::int64_t sample_id = 0;
  std::size_t n_fragments = 0, n_border = 0;
  std::int64_t n_specks = 0;
  double dpi = 0;              ///< resolution used [dots per inch]
  std::string threshold_mode;  ///< "auto" or "fixed"
  double threshold_level = 0;  ///< as ScanResult::threshold_level [grey levels]
  double background_level = 0, noise_sigma = 0,
         fragment_contrast = 0;   ///< as ScanResult [grey levels]
  double detection_limit_px = 0;  ///< min area [px]
  double detection_limit_kg = 0;  ///< mass of a min-area fragment [kg]
  double mass_kg = 0;             ///< sum of fragment masses [kg]
  /// sum w^(3/2) kept / (kept + specks): mass above the detection limit
  double kept_mass_fraction = 1;
};

/// Batch summary.
struct BatchSummary {
  std::vector<ScanSummary> scans;
  std::size_t n_fragments = 0;
  double mass_kg = 0;             ///< sum of all fragment masses [kg]
  double kept_mass_fraction = 1;  ///< as ScanSummary, over the batch
  /// sum(m) / sample_mass when the masses are absolute (density and shape factor) and
  /// the sample was weighed; negative when not defined (calibrated to sample mass: 1 by
  /// construction).
  double recovered_mass_fraction = -1;
  double detection_limit_kg = 0;  ///< largest per-scan detection limit (coarsest scan) [kg]
  double k_si = 0;                ///< calibration constant k in m = k A^(3/2) [kg / m^3]
  /// Multi-line human-readable report.
  std::string report() const;
};

/// Builds the fragment table (source experiment, sample id = index in `scans`,
/// sample_names = file stems) and the summary. Throws fragkit::Error (data) naming the
/// files when no scan has a fragment.
FragmentTable build_table(const std::vector<ScanResult>& scans, const MassCalibration& cal,
                          const std::string& configuration, BatchSummary* summary = nullptr);

/// Writes the summary as CSV, one row per scan (scan, sample, dpi, n_fragments, n_border,
/// n_specks, threshold_mode, threshold, background, noise_sigma, contrast,
/// detection_limit_px, detection_limit_kg, mass_kg, kept_mass_fraction) and the batch
/// figures as leading "# key: value" lines, atomically.
void write_summary_csv(const BatchSummary& summary, const std::filesystem::path& path);

/// One mass bin of the shape check.
struct ShapeBin {
  double mass_rel_lo = 0, mass_rel_hi = 0;  ///< bin edges in m/m0
  std::size_t count = 0;
  double mean = 0, sd = 0;  ///< mean and standard deviation of sqrt(I1/I2)
};

/// sqrt(I1/I2) binned logarithmically in mass_rel (paper Fig. 1 inset), empty bins left out.
std::vector<ShapeBin> shape_check(const FragmentTable& table, int bins_per_decade = 2);
/// Writes the shape check as CSV (mass_rel_lo,mass_rel_hi,count,mean,sd), atomically.
void write_shape_check_csv(const std::vector<ShapeBin>& bins, const std::filesystem::path& path);
/// Plots sqrt(I1/I2) of every fragment against mass_rel with the bin means (gnuplot,
/// PNG), atomically. Throws fragkit::Error (output) when gnuplot is missing or fails.
void plot_shape_check(const FragmentTable& table, const std::vector<ShapeBin>& bins,
                      const std::filesystem::path& png_path);

}  // namespace fragkit::imaging
