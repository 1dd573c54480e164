#include "scan_commands.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/studies/scan_check.hpp"
#include "fragkit/studies/virtual_scanner.hpp"

namespace fragkit::studies {

namespace {

struct ScanOptions {
  std::vector<std::string> inputs;
  std::string out, final_states, page = "a4", format = "png";
  ScannerParams p;
  bool quiet = false;
};

// "a4", "letter" or "WxH" in millimetres
void parse_page(const std::string& s, ScannerParams& p) {
  if (s == "a4") {
    p.page_width_m = 0.210, p.page_height_m = 0.297;
    return;
  }
  if (s == "letter") {
    p.page_width_m = 0.2159, p.page_height_m = 0.2794;
    return;
  }
  const auto x = s.find('x');
  double w = 0, h = 0;
  std::size_t used_w = 0, used_h = 0;
  if (x != std::string::npos) {
    try {
      w = std::stod(s.substr(0, x), &used_w);
      h = std::stod(s.substr(x + 1), &used_h);
    } catch (const std::exception&) {
      used_w = 0;
    }
  }
  if (x == std::string::npos || used_w != x || used_h != s.size() - x - 1 || !(w > 0) || !(h > 0))
    throw Error::parameter("fragsim scan", "--page", s,
                           "a4, letter or WxH in millimetres, e.g. 100x150");
  p.page_width_m = w / 1000, p.page_height_m = h / 1000;
}

}  // namespace

void add_scan_commands(CLI::App& app) {
  auto o = std::make_shared<ScanOptions>();
  auto* scan = app.add_subcommand("scan",
                                  "Virtual flatbed scan of the collected fragments of run or sweep "
                                  "files: pages (PNG/TIFF with the dpi) "
                                  "and a truth table");
  scan->add_option("RUN", o->inputs,
                   "Run files (fragsim run) or sweep files (fragsim sweep --final-states DIR)")
      ->required();
  scan->add_option("--dpi", o->p.dpi, "Resolution [dots per inch]")
      ->required()
      ->check(cli::greater_than(0.0, "a resolution > 0 dpi"));
  scan->add_option("--out,-o", o->out, "Output folder: page_001.png ..., truth.csv")->required();
  scan->add_option(
          "--seed", o->p.seed,
          "Seed of every random choice: rotations, offsets, pairs, noise, dust (default 1)")
      ->check(cli::count());
  scan->add_option("--touching", o->p.touching,
                   "Fraction of the fragments laid out in touching pairs (default 0)")
      ->check(cli::in_range(0.0, 1.0, "a fraction in [0, 1]"));
  scan->add_option(
      "--final-states", o->final_states,
      "Folder of a sweep's final states (<impact>.h5, from fragsim sweep --final-states)");
  scan->add_option("--page", o->page,
                   "Page (glass) size: a4 (default), letter or WxH in millimetres");
  scan->add_option("--format", o->format,
                   "png (default: pHYs chunk holds the dpi) or tiff (uncompressed, XResolution)")
      ->check(cli::one_of({"png", "tiff", "tif"}));
  scan->add_option("--bits", o->p.bits, "8 (default) or 16 bits per pixel")
      ->check(cli::one_of({"8", "16"}));
  scan->add_option("--blur", o->p.blur_px, "Gaussian blur sigma [px] (default 0)");
  scan->add_option("--noise", o->p.noise,
                   "Gaussian pixel noise sigma [fraction of full scale] (default 0)");
  scan->add_option("--gradient", o->p.gradient,
                   "Background ramp corner to corner [fraction of full scale] (default 0)");
  scan->add_option("--dust", o->p.dust, "Dust specks per page, radius 0.5-1 px (default 0)")
      ->check(cli::count());
  scan->add_option("--gap", o->p.gap_px,
                   "Least gap between fragments and to the page edge [px] (default 4 + 4 blur)");
  scan->add_flag("--quiet,-q", o->quiet, "No summary on stdout");
  scan->footer(
      "Each fragment rests on the glass on the face of the convex hull of its particle centres "
      "nearest its centre of "
      "mass (the face on which the centre of mass sits lowest: a stable rest), is turned about the "
      "vertical at "
      "random and seen from below as the union of its particles' discs, each intact bond drawn as "
      "a rod of half the "
      "smaller particle's radius. Pixel values are the exact area of that union in each pixel (no "
      "sampling error). "
      "Fragments whose projection is below one pixel are the powder: counted, not drawn.");
  scan->callback([o] {
    check_output_folder(o->out, "fragsim scan", "--out");  // before any run file is read
    ScannerParams p = o->p;
    parse_page(o->page, p);
    if (o->format == "png")
      p.format = PageFormat::png;
    else if (o->format == "tiff" || o->format == "tif")
      p.format = PageFormat::tiff;
    else
      throw Error::parameter("fragsim scan", "--format", o->format, "png or tiff");
    p.validate();
    const std::vector<std::filesystem::path> in(o->inputs.begin(), o->inputs.end());
    const Collection c = collect_fragments(in, o->final_states);
    const ScanReport r = virtual_scan(c, p, o->out);
    if (!o->quiet) std::fprintf(stdout, "%s", r.summary().c_str());
  });

  auto co = std::make_shared<ScanCheckParams>();
  auto others = std::make_shared<std::vector<std::string>>();
  auto no_plots = std::make_shared<bool>(false);
  auto* check = app.add_subcommand("scan-check",
                                   "The scanner step checked: fragscan on a virtual scan's pages, "
                                   "then the true 3D masses and the "
                                   "w^(3/2) estimates of the same fragments through the same fit");
  check->add_option("SCAN_DIR", co->scan_dir, "Folder written by fragsim scan")->required();
  check
      ->add_option("--out,-o", co->out_dir,
                   "Output folder: check.md, check.csv, matched.csv, compare/, plots")
      ->required();
  check->add_option("--scanned", co->scanned,
                    "fragscan's table of the pages (default: run fragscan now)");
  check->add_option("--fragscan", co->fragscan,
                    "The fragscan program (default: beside fragsim, else on PATH)");
  check->add_option("--compare-with", *others,
                    "More tables for the side-by-side fit, e.g. real scans (repeatable)");
  check->add_option("--min-area", co->min_area_px, "fragscan's detection limit [px] (default 5)")
      ->check(cli::count_at_least(1, "a count >= 1 px"));
  check
      ->add_option("--threshold", co->threshold,
                   "fragscan's --threshold: auto (default) or a grey level")
      ->check(cli::word_or_number(
          {"auto"}, [](double v) { return v >= 0.0; }, "auto or a grey level >= 0"));
  check
      ->add_option("--bootstrap", co->bootstrap,
                   "Bootstrap resamples of the exponents (default 200)")
      ->check(cli::count());
  check->add_option("--seed", co->seed, "Bootstrap seed (default 1)")->check(cli::count());
  check->add_flag("--no-plots", *no_plots, "No gnuplot plots");
  check->callback([co, others, no_plots] {
    check_output_folder(co->out_dir, "fragsim scan-check", "--out");  // before fragscan runs
    ScanCheckParams p = *co;
    for (const auto& f : *others) p.others.emplace_back(f);
    p.plots = !*no_plots;
    const auto r = run_scan_check(p);
    std::fprintf(stdout, "%s\n", r.markdown.c_str());
  });
}

}  // namespace fragkit::studies
