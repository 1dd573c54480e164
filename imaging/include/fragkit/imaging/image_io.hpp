// Reading and writing scan images with their resolution tag, without depth loss.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>

#include "fragkit/imaging/grey_image.hpp"

namespace fragkit::imaging {

/// A resolution read from a file's own tag.
struct ResolutionTag {
  double dpi = 0;      ///< dots per inch (x; y must agree)
  std::string source;  ///< "TIFF tag", "PNG pHYs", "JPEG JFIF"
};

/// Parses the resolution tag of an encoded PNG (pHYs, unit metre), TIFF (XResolution,
/// YResolution, ResolutionUnit inch or cm; default unit inch) or JPEG (JFIF density in
/// dpi or dots/cm). nullopt when there is no absolute tag. Throws fragkit::Error naming
/// `path` when x and y resolutions differ (anisotropic pixels are not supported).
std::optional<ResolutionTag> parse_resolution(std::span<const std::uint8_t> bytes,
                                              const std::filesystem::path& path);

/// Reads a scan as grey (colour -> luminance, depth kept) with its resolution tag.
/// Errors as for analyze_file.
GreyImage read_grey_image(const std::filesystem::path& path,
                          std::optional<ResolutionTag>* tag = nullptr,
                          std::uint64_t max_pixels = 1ull << 30);

/// Writes a PNG (8- or 16-bit grey) with a pHYs tag for `dpi` (0 = no tag), through a
/// temporary name renamed when complete.
void write_png(const GreyImage& image, const std::filesystem::path& path, double dpi);
/// Writes a TIFF (8- or 16-bit grey, `compress` = deflate, else uncompressed) with
/// XResolution/YResolution in inch for `dpi` (0 = no tag), atomically.
void write_tiff(const GreyImage& image, const std::filesystem::path& path, double dpi,
                bool compress = true);
/// Writes a JPEG (8-bit only) with a JFIF density of `dpi` (0 = none), atomically.
void write_jpeg(const GreyImage& image, const std::filesystem::path& path, double dpi,
                int quality = 95);

}  // namespace fragkit::imaging
