// fragscan: scanner images of fragments -> fragment table (HDF5 and/or CSV), overlays,
// shape check. Parses the command line, fills the parameter structs, calls the library.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <thread>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/imaging/batch.hpp"
#include "fragkit/version.hpp"

namespace {

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  namespace im = fragkit::imaging;
  namespace cli = fragkit::cli;
  CLI::App app{
      "fragscan: scans of fragments (white on black) -> fragment table, overlays, shape check"};
  std::vector<std::string> images;
  std::string out_h5, out_csv, overlay_dir, threshold = "auto", shape_csv, shape_png, summary_csv;
  im::ScanParams p;
  im::MassCalibration cal;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool quiet = false;
  std::string labeller = "runs";
  app.add_option("IMAGE", images, "scan images (PNG, TIFF, JPEG; 8/16-bit, grey or colour)")
      ->required();
  app.add_option("--dpi", p.dpi, "resolution [dots per inch]; default: the file's resolution tag")
      ->check(cli::greater_than(0.0, "a resolution > 0 dpi"));
  app.add_option("--out", out_h5, "fragment table, HDF5");
  app.add_option("--csv", out_csv, "fragment table, CSV (one row per fragment)");
  app.add_option("--overlay", overlay_dir,
                 "folder for <scan>_overlay.png (outlines, numbers, B = border)");
  app.add_option(
         "--threshold", threshold,
         "auto (default: background flattened, threshold halfway to the fragment level, at least "
         "6 noise sigma) or a fixed raw grey LEVEL (fragment = value > LEVEL, no flattening)")
      ->check(cli::word_or_number(
          {"auto"}, [](double v) { return v >= 0.0; }, "auto or a grey level >= 0"));
  app.add_option("--labeller", labeller, "runs (default: one pass, no label image) or opencv")
      ->check(cli::one_of({"runs", "opencv"}));
  app.add_option("--connectivity", p.connectivity, "4 or 8 (default 8: thin fragments stay whole)")
      ->check(cli::one_of({"4", "8"}));
  app.add_option("--min-area", p.min_area_px,
                 "detection limit [px]: smaller components are specks (default 5)")
      ->check(cli::count());
  app.add_option("--sample-mass", cal.sample_mass_kg,
                 "weighed mass of all fragments of the batch [kg]")
      ->check(cli::greater_than(0.0, "a mass > 0 kg"));
  app.add_option("--density", cal.density_kg_m3, "density [kg/m^3], with --shape-factor")
      ->check(cli::greater_than(0.0, "a density > 0 kg/m^3"));
  app.add_option("--shape-factor", cal.shape_factor, "m / (density A^1.5); sphere 0.7523")
      ->check(cli::greater_than(0.0, "a shape factor > 0"));
  app.add_option("--m0", cal.m0_kg,
                 "reference mass m0 [kg] (default: sample mass, else total fragment mass)")
      ->check(cli::greater_than(0.0, "a mass > 0 kg"));
  app.add_flag("--split", p.split_touching,
               "split touching fragments (distance transform + watershed; also cuts single "
               "fragments at narrow necks, imaging/README.md)");
  app.add_option("--split-tolerance", p.split_tolerance_px,
                 "min dynamic of a watershed marker [px] (default 1)")
      ->check(cli::at_least(0.0, "a length >= 0 px"));
  app.add_flag("--fill-holes", p.fill_holes, "fill holes inside fragments");
  app.add_flag("--invert", p.invert, "fragments dark on a light background");
  app.add_option("--threads", threads, "scans analysed in parallel (default: all cores)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  app.add_option("--summary", summary_csv,
                 "per-scan summary CSV (count, threshold, detection limit, mass fraction)");
  app.add_option("--shape-table", shape_csv, "shape check CSV: sqrt(I1/I2) binned in m/m0");
  app.add_option("--shape-plot", shape_png, "shape check plot (PNG, needs gnuplot)");
  app.add_flag("--quiet", quiet, "no progress on stderr");
  app.set_version_flag("--version", fragkit::version_line("fragscan"));
  return cli::run_app(app, argc, argv, "fragscan", [&] {
    if (threshold != "auto") {
      p.threshold_mode = im::ThresholdMode::fixed;
      std::size_t used = 0;
      try {
        p.fixed_level = std::stod(threshold, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != threshold.size())
        throw fragkit::Error::parameter("fragscan", "threshold", threshold,
                                        "'auto' or a grey level >= 0");
    }
    if (labeller == "opencv")
      p.labeller = im::Labeller::opencv;
    else if (labeller != "runs")
      throw fragkit::Error::parameter("fragscan", "labeller", labeller, "'runs' or 'opencv'");
    if (out_h5.empty() && out_csv.empty())
      throw fragkit::Error(fragkit::Error::Kind::parameter,
                           "fragscan: no output: give --out TABLE.h5 and/or --csv TABLE.csv");
    p.validate();
    cal.validate();
    // Every output is checked before the first scan is analysed: no work lost to a bad path.
    for (const auto& [path, option] : {std::pair{&out_h5, "--out"},
                                       {&out_csv, "--csv"},
                                       {&summary_csv, "--summary"},
                                       {&shape_csv, "--shape-table"},
                                       {&shape_png, "--shape-plot"}})
      if (!path->empty()) fragkit::check_output_file(*path, "fragscan", option);
    if (!overlay_dir.empty()) fragkit::check_output_folder(overlay_dir, "fragscan", "--overlay");
    if (!cal.calibrated())
      std::fprintf(
          stderr, "%s\n",
          "fragscan: warning: no --sample-mass and no --density/--shape-factor: masses are "
          "not calibrated; mass_rel = w^(3/2) normalised to the batch, mass [kg] left NaN");
    std::vector<std::filesystem::path> paths(images.begin(), images.end());
    const auto progress = [&](std::size_t done, std::size_t total, const im::ScanResult& r) {
      if (quiet) return;
      std::fprintf(
          stderr, "%s\n",
          fmt::format("fragscan: [{}/{}] {}: {} fragments ({} at border, {} specks), {} dpi ({}), "
                      "threshold {:.1f}{}, {:.2f} s",
                      done, total, r.path.string(), r.fragments.size(), r.n_border, r.n_specks,
                      r.dpi, r.dpi_source, r.threshold_level,
                      r.threshold_mode == im::ThresholdMode::automatic ? " above background" : "",
                      r.seconds_decode + r.seconds_analysis)
              .c_str());
    };
    const auto results = im::analyze_batch(paths, p, threads, overlay_dir, progress);
    im::BatchSummary summary;
    const auto table = im::build_table(results, cal, command_line(argc, argv), &summary);
    if (!out_h5.empty()) fragkit::write_table_hdf5(table, out_h5);
    if (!out_csv.empty()) fragkit::write_table_csv(table, out_csv);
    if (!summary_csv.empty()) im::write_summary_csv(summary, summary_csv);
    const auto bins = im::shape_check(table);
    if (!shape_csv.empty()) im::write_shape_check_csv(bins, shape_csv);
    if (!shape_png.empty()) im::plot_shape_check(table, bins, shape_png);
    if (!quiet) std::fprintf(stderr, "%s", summary.report().c_str());
  });
}
