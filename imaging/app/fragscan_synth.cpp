// fragscan-synth: writes a synthetic scan (PNG, TIFF or JPEG by extension) and its
// ground truth CSV, reproducible from a seed.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/imaging/image_io.hpp"
#include "fragkit/imaging/synthetic_scan.hpp"
#include "fragkit/version.hpp"

int main(int argc, char** argv) {
  namespace im = fragkit::imaging;
  CLI::App app{"fragscan-synth: synthetic scan with exact ground truth"};
  im::SyntheticScanParams p;
  std::string out, truth;
  double dpi = 600;
  app.add_option("OUT", out, "image file (.png, .tif, .jpg)")->required();
  app.add_option("--truth", truth, "ground truth CSV");
  namespace cli = fragkit::cli;
  app.add_option("--width", p.width_px, "[px]")->check(cli::count_at_least(1, "a width >= 1 px"));
  app.add_option("--height", p.height_px, "[px]")
      ->check(cli::count_at_least(1, "a height >= 1 px"));
  app.add_option("--bits", p.bit_depth, "8 or 16")->check(cli::one_of({"8", "16"}));
  app.add_option("--seed", p.seed)->check(cli::count());
  app.add_option("--fragments", p.n_fragments)->check(cli::count());
  app.add_option("--min-radius", p.min_radius_px, "[px]")
      ->check(cli::greater_than(0.0, "a radius > 0 px"));
  app.add_option("--max-radius", p.max_radius_px, "[px]")
      ->check(cli::greater_than(0.0, "a radius > 0 px"));
  app.add_option("--touching", p.n_touching_pairs)->check(cli::count());
  app.add_option("--border", p.n_border)->check(cli::count());
  app.add_option("--dust", p.n_dust)->check(cli::count());
  app.add_option("--blur", p.blur_sigma_px, "[px]")->check(cli::at_least(0.0, "a sigma >= 0 px"));
  app.add_option("--noise", p.noise_sigma, "[fraction of full scale]")
      ->check(cli::at_least(0.0, "a sigma >= 0"));
  app.add_option("--gradient", p.gradient, "[fraction of full scale]");
  app.add_option("--dpi", dpi, "resolution tag written (0 = none)")
      ->check(cli::at_least(0.0, "a resolution >= 0 dpi (0 = none)"));
  app.set_version_flag("--version", fragkit::version_line("fragscan-synth"));
  return cli::run_app(app, argc, argv, "fragscan-synth", [&] {
    const std::filesystem::path path(out);
    const std::string ext = path.extension().string();
    if (ext != ".png" && ext != ".tif" && ext != ".tiff" && ext != ".jpg" && ext != ".jpeg")
      throw fragkit::Error::parameter("fragscan-synth", "OUT", out, "extension .png, .tif or .jpg");
    fragkit::check_output_file(path, "fragscan-synth", "OUT");
    if (!truth.empty()) fragkit::check_output_file(truth, "fragscan-synth", "--truth");
    const im::SyntheticScan s = im::generate_scan(p);
    if (ext == ".png")
      im::write_png(s.image, path, dpi);
    else if (ext == ".tif" || ext == ".tiff")
      im::write_tiff(s.image, path, dpi);
    else if (ext == ".jpg" || ext == ".jpeg")
      im::write_jpeg(s.image, path, dpi);
    else
      throw fragkit::Error::parameter("fragscan-synth", "OUT", out, "extension .png, .tif or .jpg");
    if (!truth.empty()) im::write_truth_csv(s.truth, truth);
    std::fprintf(stderr, "fragscan-synth: %s: %zu true components\n", out.c_str(), s.truth.size());
  });
}
