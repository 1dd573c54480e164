// fragkit vs scikit-image (label + regionprops) on the same 7000 x 5000 scan, in one run,
// so the ratio holds on a noisy shared machine. usage: bench_imaging_peer [REPS]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <vector>

#include "bench_imaging_common.hpp"
#include "fragkit/imaging/scan_analysis.hpp"

int main(int argc, char** argv) {
  using namespace fragkit;
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const bench::BigScan b = bench::big_scan();
  int rc = 0;
  for (const auto& [kind, path] : {std::pair{"TIFF", b.tiff8}, std::pair{"PNG", b.png8}}) {
    std::vector<double> t;
    imaging::ScanResult r;
    for (int i = 0; i < reps; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      r = imaging::analyze_file(path, imaging::ScanParams{});
      t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    const double ours = t[t.size() / 2];
    fmt::print(
        "{:4}  fragkit  analyze_file (decode + flatten + threshold + label + moments): median "
        "{:.3f} s of {}, decode {:.3f} s, {} fragments\n",
        kind, ours, reps, r.seconds_decode, r.fragments.size());
    // The peer thresholds at one global level: fragkit's level at the image centre.
    const double level = r.background_level + r.threshold_level;
    const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' {} {}", FRAGKIT_SKIMAGE_SCRIPT,
                                        path.string(), level, std::max(1, reps / 2));
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    long n = 0;
    double total = 0, core = 0;
    if (!pipe || std::fscanf(pipe.get(), "%ld %lf %lf", &n, &total, &core) != 3) {
      fmt::print("scikit-image peer did not run (apt-get install python3-skimage)\n");
      rc = 1;
      continue;
    }
    fmt::print(
        "{:4}  skimage  decode + label + regionprops: median {:.3f} s (label + regionprops only "
        "{:.3f} s), {} regions at global level {:.1f}\n",
        kind, total, core, n, level);
    fmt::print(
        "{:4}  ratio    skimage / fragkit = {:.1f}x including decoding, {:.1f}x against skimage "
        "without decoding\n",
        kind, total / ours, core / ours);
  }
  return rc;
}
