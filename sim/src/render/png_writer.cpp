#include "fragkit/sim/render/png_writer.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <fstream>
#include <string>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"

namespace fragkit::sim {

namespace {

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {  // PNG integers are big-endian
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

// length, type, data, CRC-32 over type and data (PNG spec 5.3)
void chunk(std::vector<std::uint8_t>& out, const char type[4], std::span<const std::uint8_t> data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  out.insert(out.end(), data.begin(), data.end());
  const uLong crc =
      crc32(crc32(0L, Z_NULL, 0), out.data() + start, static_cast<uInt>(out.size() - start));
  put32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

std::vector<std::uint8_t> encode_png_rgb(std::uint32_t width, std::uint32_t height,
                                         std::span<const std::uint8_t> rgb) {
  constexpr std::uint32_t kMax = 0x7fffffffu;  // PNG spec: dimensions in [1, 2^31 - 1]
  if (width == 0 || height == 0 || width > kMax || height > kMax)
    throw Error::data(
        "png", fmt::format("image of {} x {} pixels: width and height must be in [1, 2^31 - 1]",
                           width, height));
  const std::size_t row = 3 * static_cast<std::size_t>(width);
  if (rgb.size() != row * height)
    throw Error::data("png", fmt::format("image of {} x {} pixels needs {} RGB bytes, got {}",
                                         width, height, row * height, rgb.size()));
  // Every scanline starts with its filter type; 0 (none) keeps the encoder trivial.
  std::vector<std::uint8_t> raw;
  raw.reserve((row + 1) * height);
  for (std::uint32_t y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), rgb.begin() + static_cast<std::ptrdiff_t>(y * row),
               rgb.begin() + static_cast<std::ptrdiff_t>((y + 1) * row));
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> packed(packed_size);
  if (const int rc =
          compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 6);
      rc != Z_OK)
    throw Error::numerical("png", fmt::format("zlib compress2 failed with code {}", rc));
  packed.resize(packed_size);

  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, width);
  put32(ihdr, height);
  ihdr.insert(
      ihdr.end(),
      {8, 2, 0, 0, 0});  // bit depth 8, colour type 2 (RGB), deflate, filter 0, no interlace
  chunk(out, "IHDR", ihdr);
  chunk(out, "IDAT", packed);
  chunk(out, "IEND", {});
  return out;
}

void write_png_rgb(const std::filesystem::path& path, std::uint32_t width, std::uint32_t height,
                   std::span<const std::uint8_t> rgb) {
  const std::vector<std::uint8_t> bytes = encode_png_rgb(width, height, rgb);
  AtomicOutput out(path);
  {
    std::ofstream os(out.temp_path(), std::ios::binary);
    os.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
    os.close();
    if (!os) throw Error::output("png", path, "write failed");
  }
  out.commit();
}

}  // namespace fragkit::sim
