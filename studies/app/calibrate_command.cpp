#include "calibrate_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/calibration.hpp"
#include "fragkit/studies/material_fit.hpp"
#include "scene_options.hpp"

namespace fs = std::filesystem;

namespace fragkit::sim {

namespace {

struct CalibrateOptions {
  SceneOptions scene;  // the scene file, --set, --packing-unit, --bonds
  std::string mode = "tension";
  std::string out = "calibration";
  bool rate_check = false;
  bool no_plot = false;
  CalibrationParams params;
  // inverse calibration (any --target-* given)
  std::optional<double> target_youngs, target_poisson, target_density;
  std::string shear_knob = "shear_coefficient";
  MaterialFitParams fit;
  std::string command;  // the options that change the result, for the report and the fragment
};

void write_text(const fs::path& path, const std::string& text) {
  write_file_atomically(path, text, "fragsim calibrate");
}

// Stresses [MPa] against grip strain, and lateral strain on the right axis.
// Writes calibration.gp and, when `run`, runs it into calibration.png.
void write_plot(const fs::path& dir, const CalibrationResult& r, const std::string& scene_name,
                const std::string& terminal, bool run) {
  const fs::path script = dir / "calibration.gp";
  const std::string text = fmt::format(
      "set terminal {} size 900,600\n"
      "set output 'calibration.png'\n"
      "set datafile separator ','\n"
      "set key top left\n"
      "set title \"uniaxial {} of '{}': E = {:.4g} GPa (interior), nu = {:.3f}\\n"
      "strength = {:.4g} MPa (interior), {:.4g} MPa (grip force / bounding area)\" noenhanced\n"
      "set xlabel 'axial strain (grip) [1]'\n"
      "set ylabel 'axial stress [MPa]'\n"
      "set y2label 'lateral strain [1]'\n"
      "set y2tics\n"
      "set ytics nomirror\n"
      "plot 'calibration.csv' using 1:($2/1e6) with lines lw 2 title 'grip force / bounding area', "
      "\\\n"
      "     '' using 1:($6/1e6) with lines lw 2 title 'interior stress (Love-Weber)', \\\n"
      "     '' using 1:3 axes x1y2 with lines dt 2 title 'lateral strain (mid-height)'\n",
      terminal, to_string(r.mode), scene_name, r.youngs_modulus / 1e9, r.poisson_ratio,
      r.strength_interior / 1e6, r.strength / 1e6);
  write_text(script, text);
  if (run) run_gnuplot(script, "fragsim calibrate", dir / "calibration.png");
}

// --target-youngs/--target-poisson[/--target-density]: the micro-parameters for a material,
// written as calibrated.md (report) and calibrated.toml (scene fragment).
void run_inverse(const CalibrateOptions& o, const Scene& scene) {
  if (!o.target_youngs || !o.target_poisson)
    throw Error::parameter(
        "fragsim calibrate", o.target_youngs ? "--target-poisson" : "--target-youngs", "absent",
        "--target-youngs and --target-poisson are given together (--target-density optional)");
  MaterialTarget t;
  t.youngs_modulus = *o.target_youngs;
  t.poisson_ratio = *o.target_poisson;
  t.bulk_density = o.target_density;
  t.validate();
  MaterialFitParams p = o.fit;
  p.knob = shear_knob_from_string(o.shear_knob, "--shear-knob");
  p.test = o.params;
  p.test.mode = loading_mode_from_string(o.mode, "--mode");
  p.validate();
  const fs::path dir(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error::output("fragsim calibrate", dir, ec.message());
  const MaterialFit f = fit_material(scene, t, p);
  const std::string md = material_fit_report(f, o.command);
  write_text(dir / "calibrated.md", md);
  write_text(dir / "calibrated.toml", material_fit_fragment(f, o.command));
  std::fputs(md.c_str(), stdout);
  std::fprintf(stdout, "\nwrote %s\nwrote %s\n", (dir / "calibrated.md").c_str(),
               (dir / "calibrated.toml").c_str());
  if (!f.poisson_reachable)
    std::fprintf(stderr,
                 "warning: target Poisson ratio %g is out of reach (the lattice reaches %.4f ... "
                 "%.4f); wrote the closest, nu = %.4f\n",
                 t.poisson_ratio, f.poisson_min, f.poisson_max, f.poisson_ratio);
}

void run_calibrate(const CalibrateOptions& o) {
  check_output_folder(o.out, "fragsim calibrate", "--out");  // before the block is built
  const Scene scene = load_scene(o.scene);
  if (o.target_youngs || o.target_poisson || o.target_density) {
    run_inverse(o, scene);
    return;
  }
  CalibrationParams p = o.params;
  p.mode = loading_mode_from_string(o.mode, "--mode");
  p.validate();
  if (p.particle_diameter == 0) p.particle_diameter = scene_mean_diameter(scene);

  const fs::path dir(o.out);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error::output("fragsim calibrate", dir, ec.message());

  const CalibrationResult r = calibrate(scene, p);
  std::string md = calibration_report(r, scene.name);
  if (o.rate_check) {
    // The same test at half the strain rate: the change of E is the rate (quasi-static) error.
    CalibrationParams half = p;
    half.strain_rate = 0.5 * r.strain_rate;
    const CalibrationResult h = calibrate(scene, half);
    md += fmt::format(
        "\n## Rate check (strain rate {:.4g} 1/s)\n\n| quantity | at half rate | relative change "
        "|\n|---|---|---|\n"
        "| E (local) | {:.4g} Pa | {:+.2e} |\n| nu | {:.4f} | {:+.2e} |\n| strength | {:.4g} Pa | "
        "{:+.2e} |\n"
        "| strain at peak | {:.5g} | {:+.2e} |\n| cost | {} steps, {:.2f} s wall | |\n",
        h.strain_rate, h.youngs_modulus, (h.youngs_modulus - r.youngs_modulus) / r.youngs_modulus,
        h.poisson_ratio,
        r.poisson_ratio != 0 ? (h.poisson_ratio - r.poisson_ratio) / r.poisson_ratio : 0.0,
        h.strength, (h.strength - r.strength) / r.strength, h.strain_at_peak,
        (h.strain_at_peak - r.strain_at_peak) / r.strain_at_peak, h.steps, h.wall_seconds);
  }
  write_calibration_csv(r, (dir / "calibration.csv").string());
  write_text(dir / "calibration.md", md);
  std::fputs(md.c_str(), stdout);
  std::fprintf(stdout, "\nwrote %s\nwrote %s\n", (dir / "calibration.csv").c_str(),
               (dir / "calibration.md").c_str());
  if (!o.no_plot) {
    const bool have_gnuplot = gnuplot_available();
    const std::string terminal = have_gnuplot ? gnuplot_png_terminal() : "png";
    write_plot(dir, r, scene.name, terminal, have_gnuplot);
    if (have_gnuplot) {
      std::fprintf(stdout, "wrote %s\n", (dir / "calibration.png").c_str());
    } else {
      std::fprintf(stderr,
                   "warning: gnuplot not found: wrote %s only (run gnuplot on it in that folder)\n",
                   (dir / "calibration.gp").c_str());
    }
  }
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
  auto o = std::make_shared<CalibrateOptions>();
  auto* c = app.add_subcommand("calibrate",
                               "Virtual uniaxial test of a bonded block: macroscopic E, nu, "
                               "strength of the scene's micro-parameters");
  add_scene_options(c, o->scene);
  c->add_option("--mode", o->mode, "tension (default) or compression")
      ->check(cli::one_of({"tension", "compression"}));
  c->add_option("--strain-rate", o->params.strain_rate,
                "Axial strain rate [1/s] (default 0: eps_th reached after 50 wave transit times)");
  c->add_option("--max-strain", o->params.max_strain,
                "Stop at this |grip strain| [1] (default 0.03)");
  c->add_option(
      "--failure-drop", o->params.failure_drop,
      "Stop when the stress fell below this fraction of its peak after beams broke (default 0.5)");
  c->add_option("--width", o->params.width_diameters,
                "Block width in mean particle diameters (default 8)")
      ->check(cli::greater_than(0.0, "a width > 0 mean diameters"));
  c->add_option("--aspect", o->params.aspect_ratio, "Block height / width (default 2)")
      ->check(cli::greater_than(0.0, "a ratio > 0"));
  c->add_option("--grip", o->params.grip_diameters, "Grip thickness in mean diameters (default 2)");
  c->add_option("--damping", o->params.local_damping,
                "Cundall local damping alpha in [0, 1) (default 0.3)");
  c->add_option("--ramp", o->params.ramp_transit_times,
                "Grip velocity ramp, in wave transit times of the gauge (default 4)");
  c->add_option("--fit-fraction", o->params.fit_fraction,
                "Fit E and nu up to this fraction of the strain at peak (default 0.5)");
  c->add_option("--records", o->params.records,
                "Stress-strain points up to --max-strain (default 400)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  c->add_option("--diameter", o->params.particle_diameter,
                "Mean particle diameter of the block [m] (default: that of the scene's sample)");
  c->add_flag("--rate-check", o->rate_check,
              "Repeat at half the strain rate and report the change (accuracy)");
  c->add_flag("--no-plot", o->no_plot, "No calibration.png (no gnuplot)");
  c->add_option("--out,-o", o->out, "Output folder (default calibration)");
  c->add_option("--target-youngs", o->target_youngs,
                "Inverse calibration: the micro-parameters for this Young's modulus [Pa] (with "
                "--target-poisson); writes calibrated.md and calibrated.toml");
  c->add_option("--target-poisson", o->target_poisson,
                "Inverse calibration: target Poisson ratio [1]");
  c->add_option(
      "--target-density", o->target_density,
      "Inverse calibration: target bulk density of the sphere [kg/m^3] (sets the particle "
      "density)");
  c->add_option("--shear-knob", o->shear_knob,
                "Knob for nu: shear_coefficient (Timoshenko kappa, default) or diameter_ratio")
      ->check(cli::one_of({"shear_coefficient", "diameter_ratio"}));
  c->add_option("--knob-min", o->fit.knob_min,
                "Lower end of the knob range (default: kappa 0.01, ratio 0.2)");
  c->add_option("--knob-max", o->fit.knob_max,
                "Upper end of the knob range (default: kappa 100, ratio 1.5)");
  c->add_option("--poisson-tolerance", o->fit.poisson_tolerance,
                "Stop when |nu - target| is below this (default 0.002)");
  c->add_option("--verify-packings", o->fit.verify_packings,
                "Packings (seeds) of the final check; their spread is the error (default 3)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  c->callback([o] {
    o->command = "fragsim calibrate";
    if (!o->scene.scene_file.empty()) o->command += " " + o->scene.scene_file;
    for (const auto& s : o->scene.sets) o->command += " --set " + s;
    if (o->target_youngs) o->command += fmt::format(" --target-youngs {:g}", *o->target_youngs);
    if (o->target_poisson) o->command += fmt::format(" --target-poisson {:g}", *o->target_poisson);
    if (o->target_density) o->command += fmt::format(" --target-density {:g}", *o->target_density);
    if (o->shear_knob != "shear_coefficient") o->command += " --shear-knob " + o->shear_knob;
    run_calibrate(*o);
  });
}

}  // namespace fragkit::sim
