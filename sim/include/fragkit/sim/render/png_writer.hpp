// A minimal PNG encoder (8-bit RGB, no interlace, filter 0, zlib deflate), enough for the
// pictures fragsim renders; PNG spec (ISO/IEC 15948, W3C PNG 2nd ed.) chunks IHDR, IDAT, IEND.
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

}  // namespace fragkit::sim
