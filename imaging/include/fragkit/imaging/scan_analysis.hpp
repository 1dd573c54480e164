// One scan -> fragments: background flattening, threshold, connected components,
// per-fragment area, centroid and second moments (imaging/README.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fragkit/imaging/grey_image.hpp"

namespace fragkit::imaging {

/// How the foreground (fragment) pixels are chosen.
enum class ThresholdMode {
  /// Default. A smooth background (quadratic surface fitted to the medians of 8 x 8
  /// samples per block_px block, refitted after rejecting blocks more than 3 robust
  /// sigma above it, i.e. fragments) is subtracted; the threshold sits at edge_fraction
  /// of the way from background to the fragment level (the mode of the pixels above the
  /// noise), never below noise_sigmas times the pixel noise. A global Otsu splits the
  /// noise of an empty scan; this does not (tested). On a scan with no fragments nothing
  /// sets the fragment level and bright specks above noise_sigmas sigma are reported.
  automatic,
  /// Foreground = raw grey level > fixed_level (no flattening, no noise estimate).
  fixed,
};

/// Connected-component labelling.
enum class Labeller {
  /// Default. One raster pass over the scan: threshold, run extraction, union-find and
  /// the moment sums together, with no mask and no label image (one is painted from the
  /// runs only for an overlay or a split). Gives the same components and sums as
  /// `opencv` (tested; only the numbering order may differ) and is several times faster
  /// on a 35 Mpx scan (bench_imaging).
  runs,
  /// cv::connectedComponentsWithStats (Spaghetti) on the binary mask, then one sweep of
  /// the label image for the second moments (OpenCV returns none). Always used for fill_holes.
  opencv,
};

/// Parameters of one scan's analysis; defaults are the documented ones.
struct ScanParams {
  /// Resolution [dots per inch]; 0 = take it from the file's tag (TIFF XResolution /
  /// ResolutionUnit, PNG pHYs, JPEG JFIF density); a scan with neither is refused.
  double dpi = 0;
  ThresholdMode threshold_mode = ThresholdMode::automatic;
  /// grey level for ThresholdMode::fixed [grey levels] (of the inverted image with invert)
  double fixed_level = 0;
  bool invert = false;         ///< fragments dark on a light background: analyse max_level - v
  double edge_fraction = 0.5;  ///< threshold position between background (0) and fragment level
                               ///< (1); 0.5 keeps blurred straight edges unbiased
  double noise_sigmas = 6.0;   ///< threshold >= this many pixel-noise sigmas above background (6
                               ///< sigma: ~1e-9 false pixels per pixel)
  int block_px = 32;           ///< block size for the background fit [px]
  /// 8 (default) or 4. 8-connectivity keeps thin or diagonal fragment outlines in one
  /// piece (4-connectivity breaks them into spurious small fragments, biasing F(m) at
  /// small masses) and is OpenCV's fastest algorithm (Spaghetti); its cost is that two
  /// fragments touching only at a corner count as one (use split_touching or 4).
  int connectivity = 8;
  Labeller labeller = Labeller::runs;
  std::int64_t min_area_px = 5;  ///< components smaller than this are specks (dust, powder):
                                 ///< dropped, counted; this is the detection limit [px]
  bool fill_holes = false;       ///< fill background enclosed by a fragment before labelling
  bool split_touching = false;   ///< split touching fragments (distance transform + watershed)
  /// Watershed markers are the maxima of the distance transform whose dynamic (height
  /// above the saddle to a higher maximum) is at least this [px]; larger = fewer splits.
  /// At 1 px, 13 of 16 generated touching pairs are split and 1 of 321 single fragments
  /// is over-split (seeds 1-8); pieces joined by a wide neck stay whole.
  double split_tolerance_px = 1.0;
  std::uint64_t max_pixels = 1ull << 30;  ///< refuse larger images before decoding [px]
  std::filesystem::path overlay_path;     ///< when set, write the overlay PNG here

  /// Throws fragkit::Error (parameter) naming the field, value and rule.
  void validate() const;
};

/// One fragment of a scan.
struct Fragment {
  /// 1..n, the overlay numbers (runs labeller: raster order of the first pixel)
  std::int64_t label = 0;
  std::int64_t area_px = 0;       ///< projected area w [px]
  double cx_px = 0, cy_px = 0;    ///< centroid [px], x right, y down, pixel centres at integers
  double I1_px2 = 0, I2_px2 = 0;  ///< inertia eigenvalues per unit area, I1 >= I2 [px^2]
                                  ///< (unit-square pixels, see Shape)
  double sqrt_I1_I2 = 1;          ///< sqrt(I1/I2) [1]
  bool touches_border = false;    ///< bounding box reaches the image edge (flagged, kept)
  int bbox_x = 0, bbox_y = 0, bbox_w = 0, bbox_h = 0;  ///< bounding box [px]
};

/// Result of one scan.
struct ScanResult {
  std::filesystem::path path;  ///< input file (empty for in-memory images)
  std::string name;            ///< file stem, used as sample name
  int width = 0, height = 0, bit_depth = 8;
  double dpi = 0;           ///< resolution used [dots per inch]
  std::string dpi_source;   ///< "--dpi", "TIFF tag", "PNG pHYs", "JPEG JFIF"
  double pixel_size_m = 0;  ///< 0.0254 / dpi [m]
  ThresholdMode threshold_mode = ThresholdMode::automatic;
  /// automatic: level above the local background; fixed: absolute grey level [grey levels]
  double threshold_level = 0;
  double background_level = 0;  ///< fitted background at the image centre [grey levels] (automatic)
  double noise_sigma = 0;       ///< robust pixel noise of the background [grey levels] (automatic)
  /// fragment level above background [grey levels] (automatic; 0 = no fragments seen)
  double fragment_contrast = 0;
  std::vector<Fragment> fragments;  ///< kept fragments (area >= min_area_px)
  std::int64_t min_area_px = 0;     ///< detection limit used [px]
  std::int64_t n_specks = 0;        ///< components dropped as specks
  std::int64_t speck_area_px = 0;   ///< their total area [px]
  double speck_w32_px = 0;    ///< sum of w^(3/2) over specks [px^3] (mass left out, in area units)
  std::int64_t n_border = 0;  ///< kept fragments touching the border
  double seconds_decode = 0,
         seconds_analysis = 0;  ///< wall time [s]: reading + decoding, everything after
  double seconds_threshold = 0, seconds_label = 0,
         seconds_moments = 0;  ///< parts of seconds_analysis [s]
};

/// Analyses an in-memory image at `dpi` (> 0, overrides params.dpi). Throws
/// fragkit::Error on bad parameters; an image without fragments is a valid result.
ScanResult analyze_image(const GreyImage& image, double dpi, const ScanParams& params);

/// Reads and analyses a scan file (8/16-bit grey or colour PNG, TIFF, JPEG; colour is
/// converted to grey without losing depth). Missing files, directories, unknown or
/// truncated formats, images above max_pixels and scans without a resolution are
/// refused with fragkit::Error naming the file.
ScanResult analyze_file(const std::filesystem::path& path, const ScanParams& params);

/// Name used in messages and tables: "auto" or "fixed".
const char* to_string(ThresholdMode m);

}  // namespace fragkit::imaging
