// The virtual flatbed scanner: the collected fragments of one or many simulated impacts,
// each resting on the glass, projected, laid out on scanner pages and written as the images
// a real scanner gives (white fragments on black, the letter's scans), with a truth table.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fragkit/studies/resting.hpp"

namespace fragkit::studies {

/// Image file format of the pages.
enum class PageFormat { png, tiff };

/// What the scanner does. Defaults: a clean 600 dpi scan of A4 pages, 8 bit PNG.
struct ScannerParams {
  double dpi = 600;              ///< resolution [dots per inch]; pixel = 0.0254 / dpi m
  double page_width_m = 0.210;   ///< page (glass) width [m] (A4)
  double page_height_m = 0.297;  ///< page height [m] (A4)
  double touching = 0;           ///< fraction of the fragments laid out in touching pairs [0, 1]
  std::uint64_t seed = 1;  ///< seed of every random choice (rotation, offsets, pairs, noise, dust)
  double blur_px = 0;      ///< Gaussian blur sigma [px] (optics); 0 = none
  double noise = 0;        ///< Gaussian pixel noise sigma [fraction of full scale]
  double gradient =
      0;         ///< background ramp from one corner to the opposite [fraction of full scale]
  int dust = 0;  ///< dust specks per page (discs of radius 0.5-1 px: at most 4 pixels above half,
                 ///< below fragscan's 5 px limit)
  double background = 0.05;  ///< background level [fraction of full scale]
  double foreground = 0.85;  ///< fragment level [fraction of full scale]
  int bits = 8;              ///< 8 or 16 bits per pixel
  PageFormat format = PageFormat::png;
  double gap_px =
      0;  ///< least gap between fragments' boxes and to the page edge [px]; 0 = 4 + 4 blur sigma

  double pixel_m() const { return 0.0254 / dpi; }
  double gap() const;  ///< the gap used [px]
  /// Throws fragkit::Error (parameter) naming the option (as the command spells it) and value.
  void validate() const;
};

/// One collected fragment and where it came from.
struct CollectedFragment {
  std::string run;            ///< impact name (sample name in the fragment table)
  std::int64_t sample = 0;    ///< sample id of the impact in the scan's truth table
  std::int64_t fragment = 0;  ///< row of the fragment in its impact's fragment table
  double mass_kg = 0;         ///< true mass [kg]
  std::int64_t n_particles = 0;
  Fragment3D body;  ///< its particles
};

/// The collected fragments of one or many impacts.
struct Collection {
  std::vector<CollectedFragment> fragments;
  std::vector<std::string> sample_names;  ///< by sample id
  double m0_kg = 0;                       ///< reference mass (mean sphere mass of the impacts) [kg]
  double density_kg_m3 = 0;  ///< particle density: fragment masses / particle volumes [kg/m^3]
  std::string source;        ///< the input files, for the truth table's configuration
};

/// Reads the fragments of run files (with /final and /fragments) and sweep files (their
/// /fragments, with each impact's final state <final_states>/<impact name>.h5 written by
/// `fragsim sweep --final-states DIR`). Several files are pooled (sample ids in input order).
/// Throws fragkit::Error (input_file) naming the file and what is missing.
Collection collect_fragments(const std::vector<std::filesystem::path>& inputs,
                             const std::filesystem::path& final_states = {});

/// One fragment in the truth table (one row of truth.csv).
struct TruthRow {
  std::int64_t id = 0;  ///< row in the truth table
  std::string run;
  std::int64_t sample = 0, fragment = 0;
  int page = 0;               ///< 1-based page number
  double x_px = 0, y_px = 0;  ///< centroid of the projection on the page [px], x right, y down,
                              ///< pixel centres at integers (as fragscan)
  double x_m = 0, y_m = 0;    ///< the same from the page's top-left corner [m]
  int bbox_x = 0, bbox_y = 0, bbox_w = 0, bbox_h = 0;  ///< pixel box of the projection on the page
  std::int64_t touching = -1;                          ///< id of the fragment it touches, -1 = none
  RestKind rest = RestKind::single;
  double mass_kg = 0;
  std::int64_t n_particles = 0;
  double area_m2 = 0, area_px = 0;  ///< exact projected area [m^2], [px]
  double sqrt_I1_I2 = 1;            ///< of the exact projection [1]
};

/// What a scan produced.
struct ScanReport {
  std::vector<TruthRow> rows;  ///< fragments on the pages
  std::vector<std::filesystem::path> pages;
  int width_px = 0, height_px = 0;
  std::int64_t touching_pairs = 0;
  std::int64_t powder_fragments = 0;  ///< fragments with a projection below one pixel (not drawn)
  double powder_mass_kg = 0;
  double total_mass_kg = 0;  ///< every collected fragment
  double max_coverage_error_px =
      0;  ///< |sum of pixel coverages - exact area| over fragments, largest [px]
  double seconds = 0;
  std::string summary() const;  ///< lines a person reads
};

/// Renders the collection on pages in `out_dir` (page_001.png, ...) and writes
/// `out_dir/truth.csv` (a fragment table CSV: fragfit reads it; the powder and the scanner
/// settings in its leading "# key: value" lines). Every file is written under a temporary
/// name and renamed. Throws fragkit::Error (parameter) for bad params, (data) for a fragment
/// larger than a page, (output) when a file cannot be written.
ScanReport virtual_scan(const Collection& c, const ScannerParams& p,
                        const std::filesystem::path& out_dir);

/// The page image bytes: 8 or 16 bit grey, rows top to bottom (16 bit: host order samples).
/// PNG with the resolution in pHYs, TIFF (little-endian, uncompressed, one strip) with
/// XResolution/YResolution/ResolutionUnit = inch. Exposed for tests.
std::vector<std::uint8_t> encode_tiff_grey(std::uint32_t width, std::uint32_t height, int bits,
                                           const std::vector<std::uint16_t>& pixels, double dpi);

}  // namespace fragkit::studies
