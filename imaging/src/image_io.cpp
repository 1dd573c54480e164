#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "decode.hpp"
#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/memory.hpp"

namespace fragkit::imaging {

namespace {

using detail::kComponent;
using Bytes = std::span<const std::uint8_t>;

enum class Format { png, jpeg, tiff_le, tiff_be, unknown };

Format sniff(Bytes b) {
  static constexpr std::array<std::uint8_t, 8> png{0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (b.size() >= 8 && std::equal(png.begin(), png.end(), b.begin())) return Format::png;
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return Format::jpeg;
  if (b.size() >= 4 && b[0] == 'I' && b[1] == 'I' && b[2] == 42 && b[3] == 0)
    return Format::tiff_le;
  if (b.size() >= 4 && b[0] == 'M' && b[1] == 'M' && b[2] == 0 && b[3] == 42)
    return Format::tiff_be;
  return Format::unknown;
}

std::uint32_t be32(Bytes b, std::size_t o) {
  return (std::uint32_t(b[o]) << 24) | (std::uint32_t(b[o + 1]) << 16) |
         (std::uint32_t(b[o + 2]) << 8) | b[o + 3];
}
std::uint16_t be16(Bytes b, std::size_t o) { return std::uint16_t((b[o] << 8) | b[o + 1]); }

struct TiffReader {
  Bytes b;
  bool le;
  bool ok(std::size_t o, std::size_t n) const { return o + n <= b.size(); }
  std::uint16_t u16(std::size_t o) const {
    return le ? std::uint16_t(b[o] | (b[o + 1] << 8)) : be16(b, o);
  }
  std::uint32_t u32(std::size_t o) const {
    return le ? (std::uint32_t(b[o]) | (std::uint32_t(b[o + 1]) << 8) |
                 (std::uint32_t(b[o + 2]) << 16) | (std::uint32_t(b[o + 3]) << 24))
              : be32(b, o);
  }
};

// What the header says before decoding: size, resolution, and whether the stream is complete.
struct HeaderInfo {
  std::uint64_t width = 0, height = 0;  // 0 = unknown
  std::optional<ResolutionTag> tag;
  bool truncated = false;
  std::string truncation_detail;
  // Uncompressed little-endian grey TIFF (the common scanner output): strips copied
  // straight from the mapped file, skipping libtiff (4x faster on 35 Mpx).
  bool raw_tiff = false;
  int bits = 0;
  std::vector<std::pair<std::size_t, std::size_t>> strips;  // offset, byte count
};

// Snap a dpi computed from a metric or rational tag to an integer when within 0.005:
// PNG stores pixels per metre as an integer, so 600 dpi is stored as 23622 px/m.
double snap_dpi(double dpi) {
  const double r = std::round(dpi);
  return std::abs(dpi - r) < 5e-3 ? r : dpi;
}

void check_isotropic(double x, double y, const std::filesystem::path& path, const char* what) {
  if (std::abs(x - y) > 1e-6 * std::max(x, y))
    throw Error::bad_file(kComponent, path,
                          fmt::format("{} gives different x and y resolutions ({} and {} dpi); "
                                      "only square pixels are supported, pass --dpi to override",
                                      what, x, y));
}

HeaderInfo parse_png(Bytes b, const std::filesystem::path& path) {
  HeaderInfo h;
  std::size_t o = 8;
  bool seen_iend = false;
  while (o + 8 <= b.size()) {
    const std::uint32_t len = be32(b, o);
    const std::string type(reinterpret_cast<const char*>(b.data() + o + 4), 4);
    if (o + 12 + std::uint64_t(len) > b.size()) break;
    const std::size_t d = o + 8;
    if (type == "IHDR" && len >= 8) {
      h.width = be32(b, d);
      h.height = be32(b, d + 4);
    } else if (type == "pHYs" && len >= 9 && b[d + 8] == 1) {  // unit 1 = metre
      const double x = snap_dpi(be32(b, d) * 0.0254), y = snap_dpi(be32(b, d + 4) * 0.0254);
      check_isotropic(x, y, path, "the PNG pHYs chunk");
      if (x > 0) h.tag = ResolutionTag{x, "PNG pHYs"};
    } else if (type == "IEND") {
      seen_iend = true;
      break;
    }
    o += 12 + len;
  }
  if (!seen_iend) {
    h.truncated = true;
    h.truncation_detail = "PNG stream ends before its IEND chunk (truncated file)";
  }
  return h;
}

HeaderInfo parse_jpeg(Bytes b, const std::filesystem::path& path) {
  HeaderInfo h;
  std::size_t o = 2;
  while (o + 4 <= b.size() && b[o] == 0xFF) {
    const std::uint8_t marker = b[o + 1];
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {
      o += 2;
      continue;
    }
    const std::size_t len = be16(b, o + 2);
    const std::size_t d = o + 4;
    if (d + len - 2 > b.size()) break;
    if (marker == 0xE0 && len >= 16 &&
        std::equal(b.begin() + d, b.begin() + d + 5,
                   reinterpret_cast<const std::uint8_t*>("JFIF"))) {
      const int units = b[d + 7];
      const double x = be16(b, d + 8), y = be16(b, d + 10);
      if (units == 1 || units == 2) {
        const double f = units == 2 ? 2.54 : 1.0;
        check_isotropic(x * f, y * f, path, "the JPEG JFIF density");
        if (x > 0) h.tag = ResolutionTag{snap_dpi(x * f), "JPEG JFIF"};
      }
    } else if ((marker >= 0xC0 && marker <= 0xCF) && marker != 0xC4 && marker != 0xC8 &&
               marker != 0xCC && len >= 7) {
      h.height = be16(b, d + 1);
      h.width = be16(b, d + 3);
    }
    if (marker == 0xDA) break;  // start of scan: entropy-coded data follows
    o = d + len - 2;
  }
  // A complete JPEG ends with EOI (FF D9), possibly followed by a little padding.
  bool eoi = false;
  for (std::size_t i = b.size(); i >= 2 && b.size() - i < 4096; --i)
    if (b[i - 2] == 0xFF && b[i - 1] == 0xD9) {
      eoi = true;
      break;
    }
  if (!eoi) {
    h.truncated = true;
    h.truncation_detail = "JPEG stream has no end-of-image marker (truncated file)";
  }
  return h;
}

HeaderInfo parse_tiff(Bytes b, bool le, const std::filesystem::path& path) {
  HeaderInfo h;
  TiffReader t{b, le};
  if (!t.ok(4, 4)) return h;
  const std::size_t ifd = t.u32(4);
  if (!t.ok(ifd, 2)) {
    h.truncated = true;
    h.truncation_detail = "TIFF directory lies beyond the end of the file (truncated file)";
    return h;
  }
  const std::size_t n = t.u16(ifd);
  double xres = 0, yres = 0;
  int unit = 2;  // TIFF 6.0 default: inch
  int compression = 1, spp = 1, bps = 1, photometric = -1;
  std::vector<std::size_t> offsets, counts;
  auto array = [&](std::size_t e, std::uint16_t type, std::vector<std::size_t>& out) {
    const std::size_t count = t.u32(e + 4), size = type == 3 ? 2 : 4;
    if (count == 0 || count > b.size()) return;
    const std::size_t at = count * size <= 4 ? e + 8 : t.u32(e + 8);
    if (!t.ok(at, count * size)) return;
    for (std::size_t k = 0; k < count; ++k)
      out.push_back(size == 2 ? t.u16(at + 2 * k) : t.u32(at + 4 * k));
  };
  auto rational = [&](std::size_t e) -> double {
    const std::size_t off = t.u32(e + 8);
    if (!t.ok(off, 8) || t.u32(off + 4) == 0) return 0;
    return double(t.u32(off)) / double(t.u32(off + 4));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t e = ifd + 2 + 12 * i;
    if (!t.ok(e, 12)) break;
    const std::uint16_t tag = t.u16(e), type = t.u16(e + 2);
    const auto value = [&]() -> std::uint32_t { return type == 3 ? t.u16(e + 8) : t.u32(e + 8); };
    if (tag == 256)
      h.width = value();
    else if (tag == 257)
      h.height = value();
    else if (tag == 282 && type == 5)
      xres = rational(e);
    else if (tag == 283 && type == 5)
      yres = rational(e);
    else if (tag == 296)
      unit = value();
    else if (tag == 259)
      compression = value();
    else if (tag == 277)
      spp = value();
    else if (tag == 258 && t.u32(e + 4) == 1)
      bps = value();
    else if (tag == 262)
      photometric = value();
    else if (tag == 273)
      array(e, type, offsets);
    else if (tag == 279)
      array(e, type, counts);
  }
  if (le && compression == 1 && spp == 1 && (bps == 8 || bps == 16) && photometric == 1 &&
      !offsets.empty() && offsets.size() == counts.size() && h.width > 0 && h.height > 0) {
    std::size_t total = 0;
    for (std::size_t k = 0; k < offsets.size(); ++k) {
      if (offsets[k] + counts[k] > b.size()) {
        h.truncated = true;
        h.truncation_detail = "TIFF image data ends before its last strip (truncated file)";
        return h;
      }
      h.strips.emplace_back(offsets[k], counts[k]);
      total += counts[k];
    }
    h.raw_tiff = total >= h.width * h.height * std::size_t(bps / 8);
    h.bits = bps;
  }
  if (xres > 0 && (unit == 2 || unit == 3)) {
    const double f = unit == 3 ? 2.54 : 1.0;
    if (yres <= 0) yres = xres;
    check_isotropic(xres * f, yres * f, path, "the TIFF XResolution/YResolution tags");
    h.tag = ResolutionTag{snap_dpi(xres * f), "TIFF tag"};
  }
  return h;
}

HeaderInfo parse_header(Bytes b, Format f, const std::filesystem::path& path) {
  switch (f) {
    case Format::png:
      return parse_png(b, path);
    case Format::jpeg:
      return parse_jpeg(b, path);
    case Format::tiff_le:
      return parse_tiff(b, true, path);
    case Format::tiff_be:
      return parse_tiff(b, false, path);
    default:
      return {};
  }
}

// The file mapped read-only: header parsing and decoding read it in place (no copy of
// a 35 MB scan before the decoder's own).
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec) || std::filesystem::is_directory(path, ec))
      throw Error::missing_file(kComponent, path, "scan image");
    fd_ = ::open(path.c_str(), O_RDONLY);
    if (fd_ < 0) throw Error::missing_file(kComponent, path, "scan image");
    struct stat st {};
    if (::fstat(fd_, &st) != 0) throw Error::bad_file(kComponent, path, "cannot stat the file");
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd_, 0);
      if (p == MAP_FAILED)
        throw Error::bad_file(kComponent, path, "cannot map the file for reading");
      data_ = static_cast<const std::uint8_t*>(p);
    }
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  Bytes bytes() const { return {data_, size_}; }

 private:
  int fd_ = -1;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
};

std::uint32_t crc32(const std::uint8_t* p, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put_be32(std::vector<std::uint8_t>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(std::uint8_t(x >> s));
}

void write_bytes(const std::vector<std::uint8_t>& bytes, const std::filesystem::path& path) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
    if (!f) throw Error::output(kComponent, path, "write failed");
  }
  out.commit();
}

std::vector<std::uint8_t> encode(const GreyImage& image, const char* ext,
                                 const std::vector<int>& params,
                                 const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0 || (image.bit_depth != 8 && image.bit_depth != 16))
    throw Error::output(kComponent, path, "empty image or bit depth other than 8 or 16");
  cv::Mat m = detail::view(image);
  cv::Mat out = m;
  if (image.bit_depth == 8) m.convertTo(out, CV_8U);
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(ext, out, buf, params))
    throw Error::output(kComponent, path, "encoding failed");
  return buf;
}

}  // namespace

std::optional<ResolutionTag> parse_resolution(std::span<const std::uint8_t> bytes,
                                              const std::filesystem::path& path) {
  return parse_header(bytes, sniff(bytes), path).tag;
}

namespace detail {

cv::Mat view(const GreyImage& image) {
  return cv::Mat(image.height, image.width, CV_16UC1,
                 const_cast<std::uint16_t*>(image.pixels.data()));
}

GreyImage to_grey_image(const cv::Mat& m) {
  GreyImage g(m.cols, m.rows, m.depth() == CV_16U ? 16 : 8);
  cv::Mat dst = view(g);
  m.convertTo(dst, CV_16U);
  return g;
}

Decoded decode_file(const std::filesystem::path& path, std::uint64_t max_pixels) {
  const MappedFile file(path);
  const Bytes bytes = file.bytes();
  if (bytes.empty())
    throw Error::bad_file(kComponent, path,
                          "empty file (0 bytes), expected a PNG, TIFF or JPEG scan");
  const Format f = sniff(bytes);
  if (f == Format::unknown)
    throw Error::bad_file(kComponent, path,
                          "not a PNG, TIFF or JPEG image (unrecognised file signature)");
  HeaderInfo h = parse_header(bytes, f, path);
  if (h.truncated) throw Error::bad_file(kComponent, path, h.truncation_detail);
  if (h.width > 0 && h.height > 0 && h.width * h.height > max_pixels)
    throw Error::bad_file(kComponent, path,
                          fmt::format("image is {} x {} = {} pixels, more than the limit of {} "
                                      "(ScanParams::max_pixels)",
                                      h.width, h.height, h.width * h.height, max_pixels));
  // Peak memory measured on a 7000 x 5000 8-bit scan: 1.7 B/px (runs labeller) to 10 B/px
  // (with overlays); decoding a 16-bit colour scan adds 6 B/px: about 16 B/px at most.
  constexpr std::uint64_t kBytesPerPixel = 16;
  if (h.width > 0 && h.height > 0)
    check_memory_need(h.width * h.height * kBytesPerPixel, kComponent, path,
                      fmt::format("decoding and analysing its {} x {} pixels", h.width, h.height));
  cv::Mat m;
  if (h.raw_tiff) {
    m.create(static_cast<int>(h.height), static_cast<int>(h.width),
             h.bits == 16 ? CV_16UC1 : CV_8UC1);
    std::size_t at = 0;
    const std::size_t need = m.total() * m.elemSize();
    for (const auto& [offset, count] : h.strips) {
      const std::size_t n = std::min(count, need - at);
      std::memcpy(m.data + at, bytes.data() + offset, n);
      at += n;
      if (at == need) break;
    }
    Decoded d;
    d.tag = h.tag;
    d.grey = m;
    return d;
  }
  try {
    const cv::Mat buf(1, static_cast<int>(bytes.size()), CV_8UC1,
                      const_cast<std::uint8_t*>(bytes.data()));
    m = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw Error::bad_file(kComponent, path, fmt::format("cannot be decoded: {}", e.what()));
  }
  if (m.empty())
    throw Error::bad_file(kComponent, path, "cannot be decoded (corrupt or truncated image data)");
  if (m.depth() != CV_8U && m.depth() != CV_16U)
    throw Error::bad_file(kComponent, path,
                          "unsupported sample type (expected 8- or 16-bit integer samples)");
  Decoded d;
  d.tag = h.tag;
  if (m.channels() == 1)
    d.grey = m;
  else if (m.channels() == 3)
    cv::cvtColor(m, d.grey, cv::COLOR_BGR2GRAY);
  else if (m.channels() == 4)
    cv::cvtColor(m, d.grey, cv::COLOR_BGRA2GRAY);
  else
    throw Error::bad_file(kComponent, path,
                          fmt::format("unsupported channel count {}", m.channels()));
  return d;
}

}  // namespace detail

GreyImage read_grey_image(const std::filesystem::path& path, std::optional<ResolutionTag>* tag,
                          std::uint64_t max_pixels) {
  detail::Decoded d = detail::decode_file(path, max_pixels);
  if (tag) *tag = d.tag;
  return detail::to_grey_image(d.grey);
}

void write_png(const GreyImage& image, const std::filesystem::path& path, double dpi) {
  std::vector<std::uint8_t> png = encode(image, ".png", {cv::IMWRITE_PNG_COMPRESSION, 9}, path);
  if (dpi > 0) {
    // OpenCV writes no pHYs; insert one after IHDR (8-byte signature + 25-byte IHDR chunk).
    std::vector<std::uint8_t> chunk;
    put_be32(chunk, 9);
    const std::uint32_t ppm = static_cast<std::uint32_t>(std::lround(dpi / 0.0254));
    const std::size_t start = chunk.size();
    for (char c : std::string("pHYs")) chunk.push_back(static_cast<std::uint8_t>(c));
    put_be32(chunk, ppm);
    put_be32(chunk, ppm);
    chunk.push_back(1);
    put_be32(chunk, crc32(chunk.data() + start, chunk.size() - start));
    png.insert(png.begin() + 33, chunk.begin(), chunk.end());
  }
  write_bytes(png, path);
}

void write_tiff(const GreyImage& image, const std::filesystem::path& path, double dpi,
                bool compress) {
  std::vector<int> p{cv::IMWRITE_TIFF_COMPRESSION, compress ? 8 : 1};
  if (dpi > 0) {
    const int idpi = static_cast<int>(std::lround(dpi));
    p.insert(p.end(), {cv::IMWRITE_TIFF_RESUNIT, 2, cv::IMWRITE_TIFF_XDPI, idpi,
                       cv::IMWRITE_TIFF_YDPI, idpi});
  }
  write_bytes(encode(image, ".tiff", p, path), path);
}

void write_jpeg(const GreyImage& image, const std::filesystem::path& path, double dpi,
                int quality) {
  if (image.bit_depth != 8) throw Error::output(kComponent, path, "JPEG holds 8-bit samples only");
  std::vector<std::uint8_t> jpg = encode(image, ".jpg", {cv::IMWRITE_JPEG_QUALITY, quality}, path);
  // Patch the JFIF APP0 density (OpenCV writes 1:1 with no unit).
  if (dpi > 0 && jpg.size() > 18 && jpg[2] == 0xFF && jpg[3] == 0xE0 && jpg[6] == 'J') {
    const auto d = static_cast<std::uint16_t>(std::lround(dpi));
    jpg[13] = 1;
    jpg[14] = std::uint8_t(d >> 8);
    jpg[15] = std::uint8_t(d & 0xFF);
    jpg[16] = std::uint8_t(d >> 8);
    jpg[17] = std::uint8_t(d & 0xFF);
  }
  write_bytes(jpg, path);
}

}  // namespace fragkit::imaging
