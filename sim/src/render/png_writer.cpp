#include "fragkit/sim/render/png_writer.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <cmath>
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

void check_size(std::uint32_t width, std::uint32_t height) {
  constexpr std::uint32_t kMax = 0x7fffffffu;  // PNG spec: dimensions in [1, 2^31 - 1]
  if (width == 0 || height == 0 || width > kMax || height > kMax)
    throw Error::data(
        "png", fmt::format("image of {} x {} pixels: width and height must be in [1, 2^31 - 1]",
                           width, height));
}

// The file from its filtered scanlines (each starting with its filter type byte).
std::vector<std::uint8_t> assemble(std::uint32_t width, std::uint32_t height,
                                   std::uint8_t bit_depth, std::uint8_t colour_type,
                                   const std::vector<std::uint8_t>& raw, double dpi, int level) {
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> packed(packed_size);
  if (const int rc =
          compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), level);
      rc != Z_OK)
    throw Error::numerical("png", fmt::format("zlib compress2 failed with code {}", rc));
  packed.resize(packed_size);

  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, width);
  put32(ihdr, height);
  ihdr.insert(ihdr.end(), {bit_depth, colour_type, 0, 0, 0});  // deflate, filter 0, no interlace
  chunk(out, "IHDR", ihdr);
  if (dpi > 0) {  // pHYs: pixels per unit x and y, unit 1 = metre (PNG spec 11.3.5.3)
    std::vector<std::uint8_t> phys;
    const auto ppm = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
    put32(phys, ppm);
    put32(phys, ppm);
    phys.push_back(1);
    chunk(out, "pHYs", phys);
  }
  chunk(out, "IDAT", packed);
  chunk(out, "IEND", {});
  return out;
}

}  // namespace

std::vector<std::uint8_t> encode_png_rgb(std::uint32_t width, std::uint32_t height,
                                         std::span<const std::uint8_t> rgb) {
  check_size(width, height);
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
  return assemble(width, height, 8, 2, raw, 0, 6);  // colour type 2: RGB
}

std::vector<std::uint8_t> encode_png_grey(std::uint32_t width, std::uint32_t height, int bits,
                                          std::span<const std::uint16_t> grey, double dpi,
                                          int level) {
  check_size(width, height);
  if (bits != 8 && bits != 16)
    throw Error::data("png", fmt::format("{} bits per grey sample: 8 or 16", bits));
  if (grey.size() != std::size_t(width) * height)
    throw Error::data("png", fmt::format("image of {} x {} pixels needs {} grey samples, got {}",
                                         width, height, std::size_t(width) * height, grey.size()));
  if (!(std::isfinite(dpi) && dpi >= 0))
    throw Error::data("png", fmt::format("resolution {} dpi", dpi));
  if (level < 0 || level > 9) throw Error::data("png", fmt::format("zlib level {}: 0 to 9", level));
  const std::size_t row = std::size_t(width) * std::size_t(bits / 8);
  std::vector<std::uint8_t> raw;
  raw.reserve((row + 1) * height);
  for (std::uint32_t y = 0; y < height; ++y) {
    raw.push_back(0);
    const std::uint16_t* s = grey.data() + std::size_t(y) * width;
    if (bits == 8) {
      for (std::uint32_t x = 0; x < width; ++x) raw.push_back(static_cast<std::uint8_t>(s[x]));
    } else {
      for (std::uint32_t x = 0; x < width; ++x) {  // 16-bit samples are big-endian
        raw.push_back(static_cast<std::uint8_t>(s[x] >> 8));
        raw.push_back(static_cast<std::uint8_t>(s[x] & 0xff));
      }
    }
  }
  return assemble(width, height, static_cast<std::uint8_t>(bits), 0, raw, dpi,
                  level);  // colour type 0: grey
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
