// The check of the scanner step: how much does weighing fragments as m ~ w^(3/2) from their
// 2D projections change F(m)? The pages of a virtual scan (fragsim scan) go through fragscan
// like real scans; its fragments are matched to the truth table, and the true 3D masses and
// the w^(3/2) estimates of the same fragments go through the identical fit pipeline.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fragkit::studies {

/// What `fragsim scan-check` does.
struct ScanCheckParams {
  std::filesystem::path scan_dir;  ///< folder written by fragsim scan (truth.csv, page_*.png|tif)
  std::filesystem::path out_dir;   ///< gets check.md, matched.csv, the tables, compare/, plots
  std::filesystem::path scanned;   ///< fragscan's table of the pages; empty = run fragscan now
  std::filesystem::path
      fragscan;  ///< the fragscan program; empty = beside this program, else on PATH
  std::vector<std::filesystem::path>
      others;                      ///< more tables for the side-by-side fit (e.g. real scans)
  std::int64_t min_area_px = 5;    ///< fragscan's detection limit [px]
  std::string threshold = "auto";  ///< fragscan's --threshold (auto or a grey level)
  std::size_t bootstrap = 200;     ///< resamples of the exponents' intervals
  std::uint64_t seed = 1;          ///< bootstrap seed
  bool plots = true;               ///< gnuplot plots (shape check, scatter, F(m))
  /// Throws fragkit::Error (parameter) naming the option and value.
  void validate() const;
};

/// Least-squares line y = a + b x with the standard error of b.
struct LineFit {
  double intercept = 0, slope = 0, slope_err = 0;
  std::size_t n = 0;
};

/// The figures of the check.
struct ScanCheckReport {
  std::size_t truth = 0;       ///< fragments drawn on the pages
  std::size_t scanned = 0;     ///< fragments fragscan found
  std::size_t one_to_one = 0;  ///< truth fragments found as exactly one scanned fragment
  std::size_t merged = 0;      ///< truth fragments inside a scanned fragment holding several
  std::size_t missed = 0;  ///< truth fragments with no scanned fragment (below the detection limit)
  std::size_t spurious = 0;  ///< scanned fragments with no truth fragment (dust above the limit)
  double total_mass_kg = 0;  ///< every collected fragment, powder included
  double powder_mass_fraction = 0;  ///< below one pixel, not drawn
  double recovered_mass_fraction =
      0;                     ///< true mass of the fragments fragscan found / total_mass_kg
  double k_kg_m3 = 0;        ///< fragscan's calibration m = k A^(3/2) [kg/m^3]
  double density_kg_m3 = 0;  ///< particle material density [kg/m^3]
  double shape_factor = 0;   ///< k / density (a sphere seen from above: 0.7523)
  LineFit log_m_vs_log_w;  ///< ln m_true against ln w (scanned area, one-to-one): slope 3/2 if m ~
                           ///< w^(3/2)
  LineFit log_m_vs_log_w_exact;             ///< the same against the exact projected area
  double scatter_rms = 0;                   ///< rms of ln(m_est / m_true), one-to-one [1]
  double scatter_p16 = 0, scatter_p84 = 0;  ///< 16th and 84th percentiles of m_est / m_true
  double area_error_rms = 0;                ///< rms of w_scan / w_exact - 1, one-to-one
  double w32_sum_ratio =
      0;  ///< sum of w_scan^(3/2) / sum of w_exact^(3/2), one-to-one (the scanner's mass recovery)
  double tau_true = 0, tau_true_err = 0, tau_scan = 0,
         tau_scan_err = 0;  ///< the chosen models' exponents
  std::string model_true, model_scan;
  double tau_diff = 0, tau_diff_err = 0, tau_diff_z = 0, tau_diff_p = 1;  ///< scan - true
  double shape_mean_true = 0,
         shape_mean_scan = 0;                ///< mean sqrt(I1/I2) of the projections, of the scans
  std::vector<std::filesystem::path> files;  ///< written
  std::string markdown;                      ///< check.md
};

/// Runs the check; throws fragkit::Error for missing files, a fragscan failure (naming the
/// command) or bad params.
ScanCheckReport run_scan_check(const ScanCheckParams& p);

}  // namespace fragkit::studies
