#include "fragkit/imaging/batch.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <exception>
#include <fstream>
#include <limits>
#include <mutex>
#include <opencv2/core.hpp>
#include <thread>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/version.hpp"

namespace fragkit::imaging {

std::vector<ScanResult> analyze_batch(const std::vector<std::filesystem::path>& paths,
                                      const ScanParams& params, int threads,
                                      const std::filesystem::path& overlay_dir,
                                      const ProgressFn& progress) {
  params.validate();
  if (threads < 1)
    throw Error::parameter("analyze_batch", "threads", std::to_string(threads), "threads >= 1");
  const std::size_t n = paths.size();
  const int workers = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), n));
  // Several scans at once: one thread each, no nested OpenCV parallelism.
  const int cv_threads_before = cv::getNumThreads();
  cv::setNumThreads(workers > 1 ? 1 : threads);
  std::vector<ScanResult> results(n);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex m;
  auto work = [&] {
    for (std::size_t i; (i = next++) < n;) {
      try {
        ScanParams p = params;
        if (!overlay_dir.empty())
          p.overlay_path = overlay_dir / (paths[i].stem().string() + "_overlay.png");
        results[i] = analyze_file(paths[i], p);
        std::lock_guard lock(m);
        ++done;
        if (progress) progress(done, n, results[i]);
      } catch (...) {
        errors[i] = std::current_exception();
        next = n;  // stop handing out work after a failure
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  cv::setNumThreads(cv_threads_before);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

void MassCalibration::validate() const {
  const char* o = "MassCalibration";
  if (!(sample_mass_kg >= 0) || !std::isfinite(sample_mass_kg))
    throw Error::parameter(o, "sample_mass_kg", sample_mass_kg,
                           "sample_mass_kg >= 0 (0 = not weighed)");
  if (!(density_kg_m3 >= 0) || !std::isfinite(density_kg_m3))
    throw Error::parameter(o, "density_kg_m3", density_kg_m3, "density_kg_m3 >= 0");
  if (!(shape_factor >= 0) || !std::isfinite(shape_factor))
    throw Error::parameter(o, "shape_factor", shape_factor, "shape_factor >= 0");
  if (!(m0_kg >= 0) || !std::isfinite(m0_kg))
    throw Error::parameter(o, "m0_kg", m0_kg, "m0_kg >= 0 (0 = default)");
  if ((density_kg_m3 > 0) != (shape_factor > 0))
    throw Error::parameter(o, density_kg_m3 > 0 ? "shape_factor" : "density_kg_m3",
                           density_kg_m3 > 0 ? shape_factor : density_kg_m3,
                           "density_kg_m3 and shape_factor are given together (both > 0)");
  if (!calibrated() && m0_kg > 0)
    throw Error::parameter(
        o, "m0_kg", m0_kg,
        "m0 in kg needs a mass calibration (sample_mass_kg, or density_kg_m3 and "
        "shape_factor)");
}

FragmentTable build_table(const std::vector<ScanResult>& scans, const MassCalibration& cal,
                          const std::string& configuration, BatchSummary* summary) {
  cal.validate();
  // m = k A^(3/2) with A = w * pixel_size^2 (paper: m ~ w^(3/2)).
  double sum_a32 = 0, sum_speck_a32 = 0;
  std::size_t total = 0;
  for (const auto& s : scans) {
    const double px2 = s.pixel_size_m * s.pixel_size_m;
    for (const auto& f : s.fragments) sum_a32 += std::pow(f.area_px * px2, 1.5);
    sum_speck_a32 += s.speck_w32_px * std::pow(px2, 1.5);
    total += s.fragments.size();
  }
  if (total == 0) {
    std::string names;
    for (const auto& s : scans) names += (names.empty() ? "" : ", ") + s.path.string();
    throw Error::data("imaging", fmt::format("no fragments found in any scan of the batch "
                                             "({}); a fragment table needs at least one",
                                             names.empty() ? "no scans given" : names));
  }
  // Without a calibration k is unknown (NaN): masses NaN, mass_rel = A^(3/2) / sum A^(3/2).
  const double k = cal.density_kg_m3 > 0    ? cal.shape_factor * cal.density_kg_m3
                   : cal.sample_mass_kg > 0 ? cal.sample_mass_kg / sum_a32
                                            : std::numeric_limits<double>::quiet_NaN();
  const double total_mass = k * sum_a32;
  const double m0 = cal.m0_kg > 0            ? cal.m0_kg
                    : cal.sample_mass_kg > 0 ? cal.sample_mass_kg
                                             : total_mass;
  const bool relative = !cal.calibrated();

  FragmentTable t;
  t.source = Source::experiment;
  t.m0 = m0;
  t.program = "fragscan";
  t.version = FRAGKIT_VERSION;
  t.configuration = configuration;
  BatchSummary sum;
  sum.k_si = k;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const ScanResult& s = scans[i];
    const double px2 = s.pixel_size_m * s.pixel_size_m;
    t.sample_names.push_back(s.name);
    ScanSummary ss;
    ss.name = s.name;
    ss.sample_id = static_cast<std::int64_t>(i);
    ss.n_fragments = s.fragments.size();
    ss.n_border = static_cast<std::size_t>(s.n_border);
    ss.n_specks = s.n_specks;
    ss.dpi = s.dpi;
    ss.threshold_mode = to_string(s.threshold_mode);
    ss.threshold_level = s.threshold_level;
    ss.background_level = s.background_level;
    ss.noise_sigma = s.noise_sigma;
    ss.fragment_contrast = s.fragment_contrast;
    ss.detection_limit_px = static_cast<double>(s.min_area_px);
    ss.detection_limit_kg = k * std::pow(s.min_area_px * px2, 1.5);
    double kept_w32 = 0;
    for (const auto& f : s.fragments) {
      const double area = f.area_px * px2;
      const double mass = k * std::pow(area, 1.5);
      t.mass.push_back(mass);
      t.mass_rel.push_back(relative ? std::pow(area, 1.5) / sum_a32 : mass / m0);
      t.sample.push_back(static_cast<std::int64_t>(i));
      t.label.push_back(f.label);
      t.area_px.push_back(f.area_px);
      t.area_m2.push_back(area);
      t.cx_px.push_back(f.cx_px);
      t.cy_px.push_back(f.cy_px);
      t.sqrt_I1_I2.push_back(f.sqrt_I1_I2);
      t.touches_border.push_back(f.touches_border ? 1 : 0);
      ss.mass_kg += mass;
      kept_w32 += std::pow(double(f.area_px), 1.5);
    }
    ss.kept_mass_fraction =
        kept_w32 + s.speck_w32_px > 0 ? kept_w32 / (kept_w32 + s.speck_w32_px) : 1.0;
    sum.detection_limit_kg = std::max(sum.detection_limit_kg, ss.detection_limit_kg);
    sum.scans.push_back(ss);
  }
  t.detection_limit = sum.detection_limit_kg;
  if (relative) {  // the detection limit relative to the batch, as mass_rel
    double lim = 0;
    for (const auto& s : scans)
      lim = std::max(lim, std::pow(s.min_area_px * s.pixel_size_m * s.pixel_size_m, 1.5) / sum_a32);
    t.detection_limit = lim;
  }
  sum.n_fragments = total;
  sum.mass_kg = total_mass;
  sum.kept_mass_fraction = sum_a32 / (sum_a32 + sum_speck_a32);
  if (cal.density_kg_m3 > 0 && cal.sample_mass_kg > 0)
    sum.recovered_mass_fraction = total_mass / cal.sample_mass_kg;
  t.validate("fragscan");
  if (summary) *summary = sum;
  return t;
}

std::string BatchSummary::report() const {
  std::string r =
      fmt::format("{:<24} {:>7} {:>6} {:>6} {:>10} {:>12} {:>12} {:>8}\n", "scan", "frags",
                  "border", "specks", "threshold", "det.lim[kg]", "mass[kg]", "kept");
  for (const auto& s : scans)
    r += fmt::format("{:<24} {:>7} {:>6} {:>6} {:>10.1f} {:>12.4g} {:>12.4g} {:>8.4f}\n", s.name,
                     s.n_fragments, s.n_border, s.n_specks, s.threshold_level, s.detection_limit_kg,
                     s.mass_kg, s.kept_mass_fraction);
  r += fmt::format("batch: {} fragments, mass {:.6g} kg, mass above detection limit {:.4f}",
                   n_fragments, mass_kg, kept_mass_fraction);
  if (recovered_mass_fraction >= 0)
    r += fmt::format(", recovered mass fraction (vs weighed) {:.4f}", recovered_mass_fraction);
  r += fmt::format(", detection limit {:.4g} kg\n", detection_limit_kg);
  return r;
}

void write_summary_csv(const BatchSummary& sum, const std::filesystem::path& path) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    f << "# fragscan batch summary\n";
    f << fmt::format("# n_fragments: {}\n# mass_kg: {:.17g}\n# kept_mass_fraction: {:.9g}\n",
                     sum.n_fragments, sum.mass_kg, sum.kept_mass_fraction);
    if (sum.recovered_mass_fraction >= 0)
      f << fmt::format("# recovered_mass_fraction: {:.9g}\n", sum.recovered_mass_fraction);
    f << fmt::format("# detection_limit_kg: {:.17g}\n# k_kg_m3: {:.17g}\n", sum.detection_limit_kg,
                     sum.k_si);
    f << "scan,sample,dpi,n_fragments,n_border,n_specks,threshold_mode,threshold,background,noise_"
         "sigma,"
         "contrast,detection_limit_px,detection_limit_kg,mass_kg,kept_mass_fraction\n";
    for (const auto& s : sum.scans)
      f << fmt::format(
          "{},{},{:.9g},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{},{:.17g},{:.17g},{:.9g}\n",
          s.name, s.sample_id, s.dpi, s.n_fragments, s.n_border, s.n_specks, s.threshold_mode,
          s.threshold_level, s.background_level, s.noise_sigma, s.fragment_contrast,
          s.detection_limit_px, s.detection_limit_kg, s.mass_kg, s.kept_mass_fraction);
    if (!f) throw Error::output("imaging", path, "write failed");
  }
  out.commit();
}

}  // namespace fragkit::imaging
