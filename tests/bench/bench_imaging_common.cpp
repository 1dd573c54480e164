#include "bench_imaging_common.hpp"

#include <cstdio>

#include "fragkit/imaging/image_io.hpp"
#include "fragkit/imaging/synthetic_scan.hpp"

namespace fragkit::bench {

BigScan big_scan() {
  const std::filesystem::path dir = std::filesystem::path(FRAGKIT_BENCH_TMP) / "imaging";
  std::filesystem::create_directories(dir);
  BigScan b{dir / "big8.tif", dir / "big16.tif", dir / "big8.png", 0};
  if (std::filesystem::exists(b.tiff8) && std::filesystem::exists(b.tiff16) &&
      std::filesystem::exists(b.png8))
    return b;
  std::fprintf(stderr, "generating the 7000 x 5000 bench scans in %s ...\n", dir.string().c_str());
  imaging::SyntheticScanParams p;
  p.width_px = 7000;
  p.height_px = 5000;
  p.n_fragments = 4000;
  p.n_touching_pairs = 20;
  p.n_border = 20;
  p.n_dust = 2000;
  p.seed = 42;
  for (int bits : {8, 16}) {
    p.bit_depth = bits;
    const imaging::SyntheticScan s = imaging::generate_scan(p);
    b.n_true = s.truth.size();
    if (bits == 8) {
      imaging::write_tiff(s.image, b.tiff8, 1200, false);
      imaging::write_png(s.image, b.png8, 1200);
    } else {
      imaging::write_tiff(s.image, b.tiff16, 1200, false);
    }
  }
  return b;
}

}  // namespace fragkit::bench
