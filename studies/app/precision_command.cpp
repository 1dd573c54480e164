// fragsim precision: parses the options into a Scene and PrecisionParams, runs the
// work-precision study (precision.hpp), writes its tables, report and plot.
#include "precision_command.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/precision.hpp"
#include "scene_options.hpp"

namespace fragkit::sim {

namespace {

struct PrecisionOptions {
  SceneOptions scene;  // the scene file, --set, --packing-unit, --bonds
  std::string out;
  std::string safety = "0.1,0.2,0.4,0.8";
  std::string integrators = "velocity_verlet,gear5";
  std::string particles = "500,1000,2000,4000";
  int realizations = 8;
  int noise_seeds = 3;
  double velocity = 0;  // 0: the scene's
  long long seed = -1;  // < 0: the scene's
  int fit_bootstrap = 0;
  bool no_chaos = false;
  double chaos_perturbation = 1e-6;
  bool no_plots = false;
  bool quiet = false;
};

void run_precision_command(const PrecisionOptions& o) {
  check_output_folder(o.out, "fragsim precision", "--out");  // before the first impact
  Scene scene = load_scene(o.scene, [&](Scene& scene) {
    if (o.velocity != 0) {
      if (!(o.velocity > 0 && std::isfinite(o.velocity)))
        throw Error::parameter("fragsim precision", "--velocity", o.velocity,
                               "an impact speed > 0 m/s");
      scene.impact.velocity = o.velocity;
    }
    if (o.seed != -1) {
      if (o.seed < 0)
        throw Error::parameter("fragsim precision", "--seed", std::to_string(o.seed),
                               "a seed >= 0");
      scene.sample.seed = static_cast<std::uint64_t>(o.seed);
    }
  });
  PrecisionParams p;
  p.safety = parse_safety_list(o.safety, "--safety");
  p.integrators = parse_integrator_list(o.integrators, "--integrators");
  p.particles = parse_particle_list(o.particles, "--particles");
  p.realizations = o.realizations;
  p.noise_seeds = o.noise_seeds;
  p.chaos_probe = !o.no_chaos;
  p.chaos_perturbation = o.chaos_perturbation;
  if (!(p.chaos_perturbation > 0 && p.chaos_perturbation <= 0.01))
    throw Error::parameter("fragsim precision", "--chaos-perturbation", p.chaos_perturbation,
                           "0 < value <= 0.01");
  p.fit_bootstrap = o.fit_bootstrap;
  if (p.realizations < 0 || p.realizations == 1 || p.realizations > 10000)
    throw Error::parameter("fragsim precision", "--realizations", std::to_string(p.realizations),
                           "0 (off) or 2 <= K <= 10000");
  if (!p.safety.empty() && (p.noise_seeds < 2 || p.noise_seeds > 100))
    throw Error::parameter("fragsim precision", "--noise-seeds", std::to_string(p.noise_seeds),
                           "2 <= seeds <= 100");
  if (p.fit_bootstrap < 0)
    throw Error::parameter("fragsim precision", "--fit-bootstrap", std::to_string(p.fit_bootstrap),
                           ">= 0");
  p.validate();

  PrecisionProgress progress;
  if (!o.quiet)
    progress = [](const std::string& axis, const PrecisionRun& r, int done, int total) {
      if (!r.error.empty())
        std::fprintf(stderr, "[precision] %d/%d %s %s safety %g N %lld seed %llu: %s\n", done,
                     total, axis.c_str(), r.integrator.c_str(), r.safety,
                     static_cast<long long>(r.particles), static_cast<unsigned long long>(r.seed),
                     r.error.c_str());
      else
        std::fprintf(stderr,
                     "[precision] %d/%d %s %s safety %g N %lld seed %llu: %lld steps, %.1f s%s, "
                     "%lld fragments, "
                     "M_max/M0 %.4f, energy error %+.2e\n",
                     done, total, axis.c_str(), r.integrator.c_str(), r.safety,
                     static_cast<long long>(r.particles), static_cast<unsigned long long>(r.seed),
                     static_cast<long long>(r.steps), r.wall_time_s, r.reused ? " (reused)" : "",
                     static_cast<long long>(r.fragments), r.m_max_rel, r.energy_error);
    };
  const PrecisionStudy study = run_precision_study(scene, p, default_precision_runner(), progress);
  const auto files = write_precision_outputs(study, p, o.out, !o.no_plots);
  for (const auto& f : files) std::fprintf(stdout, "wrote %s\n", f.string().c_str());
  std::fprintf(stdout, "study wall time %.0f s\n", study.total_wall_time_s);
}

}  // namespace

void add_precision_command(CLI::App& app) {
  auto o = std::make_shared<PrecisionOptions>();
  auto* c = app.add_subcommand(
      "precision",
      "Work-precision study of one impact: results and errors against run time over the "
      "time step, integrator, N and realizations (tables, report, plot)");
  add_scene_options(c, o->scene);
  c->add_option("--out,-o", o->out, "Output folder")->required();
  c->add_option("--safety", o->safety,
                "integration.safety values of the time-step axis, comma list in (0, 1], or none "
                "(default 0.1,0.2,0.4,0.8; the smallest with velocity Verlet is the reference)");
  c->add_option("--integrators", o->integrators,
                "Integrators of the time-step axis: velocity_verlet,gear5 or none");
  c->add_option(
      "--particles", o->particles,
      "sample.target_particles of the N axis, comma list, or none (default 500,1000,2000,4000)");
  c->add_option(
       "--realizations", o->realizations,
       "K impacts (packing seeds) pooled k = 1..K for the error of tau; 0 = off (default 8)")
      ->check(cli::count("a count: 0 (off) or 2 <= K <= 10000"));
  c->add_option("--noise-seeds", o->noise_seeds,
                "Packing seeds run at the reference dt for the noise floor (default 3)")
      ->check(cli::count("a count: 2 <= seeds <= 100"));
  c->add_flag(
      "--no-chaos-probe", o->no_chaos,
      "Skip the rerun of the reference on another thread count (the chaos-only difference)");
  c->add_option("--chaos-perturbation", o->chaos_perturbation,
                "Relative change of the impact velocity in the chaos probe (default 1e-6)");
  c->add_option("--velocity", o->velocity,
                "Impact speed of every run [m/s] (default: the scene's impact.velocity)");
  c->add_option("--seed", o->seed,
                "Packing seed of the base sample (default: the scene's sample.seed)");
  c->add_option("--fit-bootstrap", o->fit_bootstrap,
                "Bootstrap resamples per tau fit (default 0: Fisher errors)")
      ->check(cli::count());
  c->add_flag("--no-plots", o->no_plots, "Tables and report only (no gnuplot)");
  c->add_flag("--quiet,-q", o->quiet, "No progress lines");
  c->callback([o] { run_precision_command(*o); });
}

}  // namespace fragkit::sim
