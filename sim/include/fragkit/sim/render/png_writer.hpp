// A minimal PNG encoder (8-bit RGB, 8/16-bit grey; no interlace, filter 0, zlib deflate), enough
// for the pictures fragsim renders and the pages of the virtual scanner; PNG spec (ISO/IEC 15948,
// W3C PNG 2nd ed.) chunks IHDR, pHYs, IDAT, IEND.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace fragkit::sim {

/// The PNG file bytes of an 8-bit RGB image: `rgb` holds width x height x 3 bytes, rows top
/// to bottom, each pixel R G B. Throws fragkit::Error (data) when a dimension is not in
/// [1, 2^31 - 1] or rgb.size() != 3 width height, and (numerical) if zlib fails.
std::vector<std::uint8_t> encode_png_rgb(std::uint32_t width, std::uint32_t height,
                                         std::span<const std::uint8_t> rgb);

/// encode_png_rgb written to `path` through AtomicOutput (temporary name, renamed when
/// complete). Throws fragkit::Error (output) naming the path when it cannot be written.
void write_png_rgb(const std::filesystem::path& path, std::uint32_t width, std::uint32_t height,
                   std::span<const std::uint8_t> rgb);

/// The PNG file bytes of a grey image of `bits` = 8 or 16 bits per pixel: `grey` holds
/// width x height samples (rows top to bottom; 8 bit: values 0-255), written with a pHYs
/// chunk of `dpi` (pixels per metre = round(dpi / 0.0254); fragscan reads it back) unless dpi
/// is 0. zlib `level` 0-9 (1: fastest; scanner pages are noisy and barely compress). Throws
/// fragkit::Error (data) for a bad dimension, bit depth, sample count or dpi.
std::vector<std::uint8_t> encode_png_grey(std::uint32_t width, std::uint32_t height, int bits,
                                          std::span<const std::uint16_t> grey, double dpi,
                                          int level = 6);

}  // namespace fragkit::sim
