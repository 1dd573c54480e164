// Google Benchmark: decoding + analysis of a 7000 x 5000 scan (target: docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench_imaging_common.hpp"
#include "fragkit/imaging/image_io.hpp"
#include "fragkit/imaging/scan_analysis.hpp"

namespace {

using namespace fragkit;

void analyze(benchmark::State& st, const std::filesystem::path& path,
             imaging::Labeller labeller = imaging::Labeller::runs) {
  std::size_t n = 0;
  imaging::ScanParams p;
  p.labeller = labeller;
  for (auto _ : st) {
    const imaging::ScanResult r = imaging::analyze_file(path, p);
    n = r.fragments.size();
    st.counters["decode_s"] = r.seconds_decode;
    st.counters["analysis_s"] = r.seconds_analysis;
    st.counters["label_s"] = r.seconds_label + r.seconds_moments;
  }
  st.counters["fragments"] = static_cast<double>(n);
  st.counters["Mpx_per_s"] =
      benchmark::Counter(35.0 * st.iterations(), benchmark::Counter::kIsRate);
}

void BM_DecodeAnalyze_Tiff8(benchmark::State& st) { analyze(st, bench::big_scan().tiff8); }
void BM_DecodeAnalyze_Tiff16(benchmark::State& st) { analyze(st, bench::big_scan().tiff16); }
void BM_DecodeAnalyze_Tiff8_OpenCvLabeller(benchmark::State& st) {
  analyze(st, bench::big_scan().tiff8, imaging::Labeller::opencv);
}
void BM_DecodeAnalyze_Png8(benchmark::State& st) { analyze(st, bench::big_scan().png8); }

// The OpenCV labelling alone on the thresholded image, for reference.
void BM_OpenCvLabelOnly(benchmark::State& st) {
  cv::Mat g = cv::imread(bench::big_scan().tiff8.string(), cv::IMREAD_UNCHANGED), mask, labels,
          stats, centroids;
  cv::threshold(g, mask, 120, 255, cv::THRESH_BINARY);
  for (auto _ : st)
    benchmark::DoNotOptimize(
        cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S));
}

}  // namespace

BENCHMARK(BM_DecodeAnalyze_Tiff8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_DecodeAnalyze_Tiff16)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_DecodeAnalyze_Tiff8_OpenCvLabeller)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);
BENCHMARK(BM_DecodeAnalyze_Png8)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_OpenCvLabelOnly)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
