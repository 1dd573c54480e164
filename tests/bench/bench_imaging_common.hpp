// Shared by the imaging benchmarks: the 7000 x 5000 generated scan, written once.
#pragma once

#include <filesystem>
#include <string>

namespace fragkit::bench {

/// Files of the big scan (generated on first use into FRAGKIT_BENCH_TMP, then reused).
struct BigScan {
  std::filesystem::path tiff8, tiff16, png8;
  std::size_t n_true = 0;  ///< true components (0 when reused from disk)
};

/// 7000 x 5000 px, ~4000 fragments (radii 2-60 px), seed 42, 1200 dpi.
BigScan big_scan();

}  // namespace fragkit::bench
