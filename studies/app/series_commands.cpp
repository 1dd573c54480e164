#include "series_commands.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/series_analysis.hpp"
#include "fragkit/studies/sweep.hpp"
#include "fragkit/studies/sweep_file.hpp"
#include "scene_options.hpp"

namespace fragkit::sim {

namespace {

struct SweepOptions {
  SceneOptions scene;  // the scene file, --set, --packing-unit, --bonds
  std::string velocities;
  int realizations = 1;
  std::string vary = "packing";
  std::string out;
  std::string parts;
  std::string final_states;
  int jobs = 0;
  int impact_threads = 1;
  int bootstrap = 200;
  bool mpi = false;
  bool quiet = false;
};

std::string hms(double s) {
  const auto t = static_cast<long long>(s + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02d}m{:02d}s", t / 3600, (t / 60) % 60, t % 60);
  if (t >= 60) return fmt::format("{}m{:02d}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

void run_sweep_command(const SweepOptions& o) {
  // Every output is checked before the first impact: no work lost to a bad path.
  check_output_file(o.out, "fragsim sweep", "--out");
  if (o.parts.empty())
    check_output_folder(o.out + ".parts", "fragsim sweep", "--parts (default: OUT.parts)");
  else
    check_output_folder(o.parts, "fragsim sweep", "--parts");
  if (!o.final_states.empty())
    check_output_folder(o.final_states, "fragsim sweep", "--final-states");
  Scene scene = load_scene(o.scene);
  const std::string scene_text = scene_to_toml(scene, false);

  SweepParams p;
  p.velocities = parse_velocities(o.velocities);
  p.realizations = o.realizations;
  p.vary = realization_seed_from_string(o.vary);
  p.base_seed =
      p.vary == RealizationSeed::packing ? scene.sample.seed : scene.breaking.disorder_seed;
  p.jobs = o.jobs;
  p.impact_threads = o.impact_threads;
  p.parts_dir =
      o.parts.empty() ? std::filesystem::path(o.out + ".parts") : std::filesystem::path(o.parts);
  p.final_state_dir = o.final_states;
  p.validate(scene);

  ProgressFunction progress;
  if (!o.quiet)
    progress = [](const SweepProgress& s) {
      std::fprintf(stderr, "[sweep] %zu/%zu impacts%s  %s (%.1f s)  elapsed %s  left ~%s\n", s.done,
                   s.total, s.resumed ? fmt::format(" (+{} resumed)", s.resumed).c_str() : "",
                   s.last.c_str(), s.last_wall_time, hms(s.elapsed_seconds).c_str(),
                   hms(s.eta_seconds).c_str());
    };

  const bool use_mpi = o.mpi || MpiSession::launched_by_mpirun();
  SweepResult r;
  int rank = 0;
  if (use_mpi) {
    if (!MpiSession::enabled())
      throw Error::parameter("fragsim sweep", "mpi", "requested",
                             "fragkit built with MPI (install Open MPI and reconfigure)");
    MpiSession mpi(nullptr, nullptr);
    rank = mpi.rank();
    if (rank == 0 && !o.quiet) std::fprintf(stderr, "[sweep] MPI: %d ranks\n", mpi.size());
    r = run_sweep_mpi(mpi, scene, scene_text, p, default_impact_function(),
                      default_packing_function(), progress);
    if (rank == 0) write_sweep_file(o.out, r, p, scene_text, o.bootstrap);
  } else {
    r = run_sweep(scene, scene_text, p, default_impact_function(), default_packing_function(),
                  progress);
    write_sweep_file(o.out, r, p, scene_text, o.bootstrap);
  }
  if (rank == 0 && !o.quiet)
    std::fprintf(stderr, "[sweep] %zu impacts (%zu run, %zu resumed) in %s -> %s\n",
                 r.impacts.size(), r.ran, r.resumed, hms(r.wall_time).c_str(), o.out.c_str());
}

}  // namespace

void add_series_commands(CLI::App& app) {
  auto so = std::make_shared<SweepOptions>();
  auto* sweep = app.add_subcommand("sweep",
                                   "Impact series: K realizations at each velocity, in parallel "
                                   "(threads, or ranks under mpirun)");
  add_scene_options(sweep, so->scene);
  sweep
      ->add_option("--velocities,-v", so->velocities,
                   "Impact speeds [m/s]: 50,60,75 or FROM:TO:STEP")
      ->required();
  sweep->add_option("--realizations,-k", so->realizations, "Realizations per velocity (default 1)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  sweep
      ->add_option("--vary", so->vary,
                   "Seed that differs between realizations: packing (sample.seed + r) or disorder "
                   "(breaking.disorder_seed + r)")
      ->check(cli::one_of({"packing", "disorder"}));
  sweep->add_option("--out,-o", so->out, "Sweep file to write (HDF5)")->required();
  sweep->add_option(
      "--parts", so->parts,
      "Folder of per-impact part files used to resume (default: OUT.parts); kept afterwards");
  sweep->add_option("--final-states", so->final_states,
                    "Folder for ParaView snapshots of each impact's final state (<name>.xdmf + "
                    ".h5, <name>_*.vtp)");
  sweep
      ->add_option("--jobs,-j", so->jobs,
                   "Impacts run at once on this machine (default: cores / impact threads)")
      ->check(cli::count("a count >= 0 (0 = cores / impact threads)"));
  sweep
      ->add_option("--impact-threads", so->impact_threads,
                   "OpenMP threads per impact (default 1; results depend on it, not on --jobs)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  sweep
      ->add_option("--bootstrap", so->bootstrap,
                   "Bootstrap resamples for the error of v_c (default 200)")
      ->check(cli::count());
  sweep->add_flag("--mpi", so->mpi,
                  "Distribute over MPI ranks (automatic under mpirun with > 1 rank)");
  sweep->add_flag("--quiet,-q", so->quiet, "No progress lines");
  sweep->callback([so] { run_sweep_command(*so); });

  auto ao = std::make_shared<AnalysisParams>();
  auto files = std::make_shared<std::pair<std::string, std::string>>();
  auto no_plots = std::make_shared<bool>(false);
  auto* analyze = app.add_subcommand(
      "analyze",
      "Tables (CSV) and plots (PNG, SVG) of a sweep: <M_max>, <M_2nd>, v_c, P(Phi), F(m)");
  analyze->add_option("sweep", files->first, "Sweep file written by fragsim sweep")->required();
  analyze->add_option("--out,-o", files->second, "Output folder")->required();
  analyze->add_option("--phi-bins", ao->phi_bins, "Bins of Phi over [0, 180] degrees (default 18)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  analyze
      ->add_option("--mass-bins-per-decade", ao->mass_bins_per_decade,
                   "Bins per decade of m/M0 (default 5)")
      ->check(cli::count_at_least(1, "a count >= 1"));
  analyze
      ->add_option("--min-particles", ao->min_particles,
                   "Leave fragments with fewer particles out of P(Phi) (default 1)")
      ->check(cli::count());
  analyze
      ->add_option("--bootstrap", ao->bootstrap,
                   "Bootstrap resamples for the error of v_c (default 200)")
      ->check(cli::count());
  analyze->add_option("--seed", ao->seed, "Bootstrap seed (default 1)");
  analyze->add_flag("--no-plots", *no_plots, "Tables only (no gnuplot)");
  auto no_fits = std::make_shared<bool>(false);
  analyze->add_flag("--no-fits", *no_fits, "No F(m) exponent fits");
  analyze
      ->add_option(
          "--fit-bootstrap", ao->fit_bootstrap,
          "Bootstrap resamples for the exponent's confidence interval (default 0: Fisher errors)")
      ->check(cli::count());
  analyze->add_flag("--fit-exclude-largest", ao->fit_exclude_largest,
                    "Leave each impact's largest fragment out of the F(m) fits");
  auto mass_unit = std::make_shared<std::string>("auto");
  analyze
      ->add_option(
          "--mass-unit", *mass_unit,
          "Variable of the F(m) fits: particles (k = n_particles, discrete estimators), mass "
          "(m/M0, "
          "continuous) or auto (default: particles when the table has n_particles, as simulation "
          "tables do)")
      ->check(cli::one_of({"auto", "particles", "mass"}));
  analyze
      ->add_option("--kmin-floor", ao->kmin_floor,
                   "Smallest xmin the KS scan may choose, in particles (default 2: above the "
                   "single-particle "
                   "debris peak; 1 = no floor)")
      ->check(cli::count_at_least(1, "a particle count >= 1"));
  auto no_stability = std::make_shared<bool>(false);
  analyze->add_flag("--no-stability", *no_stability, "No xmin-stability tables and plots");
  analyze->callback([ao, files, no_plots, no_fits, mass_unit, no_stability] {
    check_output_folder(files->second, "fragsim analyze", "--out");
    AnalysisParams p = *ao;
    p.mass_unit = parse_mass_unit(*mass_unit);
    p.stability = !*no_stability;
    p.plots = !*no_plots;
    p.fits = !*no_fits;
    p.validate();
    const auto rep = analyze_sweep(files->first, files->second, p);
    const auto& c = rep.aggregates.critical;
    std::fprintf(stdout, "v_c = %.6g +- %.2g m/s%s (%d bootstrap resamples)\n", c.v_c, c.v_c_err,
                 c.at_edge ? " (at the edge of the velocity range: only a bound)" : "",
                 c.bootstrap);
    for (const auto& f : rep.files) std::fprintf(stdout, "wrote %s\n", f.string().c_str());
    std::fprintf(stdout, "%s\n", rep.fit_status.c_str());
    for (const auto& w : rep.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  });
}

}  // namespace fragkit::sim
