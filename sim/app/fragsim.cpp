// fragsim: one impact of a bonded-particle sphere on a hard wall, plus the
// packing on its own, run-file summaries and the scene documentation. Parses the command
// line, fills the Scene, validates, calls the library, writes the outputs.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/bond_gaps.hpp"
#include "fragkit/sim/delaunay_bonds.hpp"
#include "fragkit/sim/io/checkpoint.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/io/snapshot_xdmf.hpp"
#include "fragkit/sim/morphology.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/sim/sample_density.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/sim/simulation.hpp"
#include "fragkit/version.hpp"
#include "picture_command.hpp"
#include "scene_options.hpp"
#include "study_commands.hpp"

namespace fs = std::filesystem;
using namespace fragkit;
using namespace fragkit::sim;

namespace {

Packing make_packing(const Scene& s, bool quiet) {
  PackReport rep;
  Packing p = load_sample(s.sample, &rep, s.integration.threads);
  if (!quiet) {
    const std::string how =
        !s.sample.packing_file.empty() ? "read from " + s.sample.packing_file
        : rep.from_cache
            ? "from cache " + rep.cache_file
            : fmt::format(
                  "packed in {:.2f} s + Delaunay {:.2f} s ({} spheres in the box, "
                  "bulk solid fraction {:.4f})",
                  rep.pack_seconds, rep.bond_seconds, rep.box_particles, rep.bulk_solid_fraction);
    std::fprintf(
        stderr,
        "[pack] %zu particles, %zu beams, coordination %.3f, solid fraction %.4f (core %.4f); %s\n",
        p.size(), p.bonds.size(), p.coordination_number(), p.solid_fraction(),
        p.core_solid_fraction(), how.c_str());
  }
  return p;
}

// "density  particles ... kg/m^3 (...); sphere mass ... kg = bulk ... x pi D^3 / 6"
std::string density_line(const SampleParams& sp, const Packing& p) {
  const double rho_p = particle_density(sp, p), d = bulk_sphere_diameter(sp, p);
  const double phi = bulk_solid_fraction(sp, p), mass = p.mass(rho_p);
  const bool bulk = sp.density_kind == DensityKind::bulk;
  return fmt::format(
      "density        particles {:.6g} kg/m^3 (sample.density_kind = {}{}); sphere mass {:.6g} "
      "kg = bulk {:.6g} kg/m^3 x pi D^3 / 6, D = {:.6g} m, solid fraction {:.4f}\n",
      rho_p, bulk ? "bulk" : "particle", bulk ? ": bulk density / solid fraction" : "", mass,
      mass / (std::numbers::pi / 6.0 * d * d * d), d, phi);
}

void status_line(const RunStatus& s) {
  // One line rewritten in place on a terminal; one line per report in a log file.
  static const bool tty = ::isatty(STDERR_FILENO) != 0;
  std::fprintf(stderr,
               "%sstep %lld  t = %.3e s (of %.3g)  %.3g particle-steps/s  ~%.0f s left  broken "
               "%lld  healed %lld  quiet %lld/%lld  "
               "energy error %+.2e%s",
               tty ? "\r" : "", static_cast<long long>(s.step), s.time, s.max_time,
               s.particle_steps_per_second, s.estimated_seconds_left,
               static_cast<long long>(s.broken), static_cast<long long>(s.healed),
               static_cast<long long>(s.quiet), static_cast<long long>(s.quiet_window),
               s.energy_error, tty ? "   " : "\n");
  std::fflush(stderr);
}

struct CheckpointOptions {
  std::string checkpoint;  // file to write checkpoints to
  double every = 0.0;      // simulated time between checkpoints [s]
  std::string restart;     // checkpoint to continue from
};

// Every file the run writes is checked before the checkpoint is read or the sample packed.
void check_run_outputs(const CheckpointOptions& c, const std::string& out,
                       const std::string& xdmf) {
  check_output_file(out, "fragsim run", "--out");
  if (!xdmf.empty()) {
    check_output_file(xdmf, "fragsim run", "--xdmf");
    check_output_file(fs::path(xdmf).replace_extension(".h5"), "fragsim run", "--xdmf");
  }
  if (!c.checkpoint.empty()) check_output_file(c.checkpoint, "fragsim run", "--checkpoint");
}

void run_command(const SceneOptions& o, const CheckpointOptions& c, const std::string& out,
                 const std::string& xdmf) {
  if (!c.checkpoint.empty() && !(c.every > 0.0 && std::isfinite(c.every)))
    throw Error::parameter("fragsim", "--checkpoint-every", c.every,
                           "a simulated time > 0 s between checkpoints when --checkpoint is given");
  if (c.checkpoint.empty() && c.every != 0.0)
    throw Error::parameter("fragsim", "--checkpoint", "",
                           "a checkpoint file when --checkpoint-every is given");
  if (!c.restart.empty() &&
      (!o.scene_file.empty() || !o.sets.empty() || !o.packing_unit.empty() || !o.bond_file.empty()))
    throw Error::parameter(
        "fragsim", "--restart", c.restart,
        "no scene file, --set, --packing-unit or --bonds with it (the checkpoint holds the scene "
        "and the packing)");
  check_run_outputs(c, out, xdmf);
  std::optional<Restart> restart;
  if (!c.restart.empty()) restart.emplace(read_restart(c.restart));
  const Scene scene = restart ? restart->engine.scene() : load_scene(o);
  if (scene.output.snapshots)
    check_output_file(snapshot_xdmf_path(out), "fragsim run", "--out (its snapshot series)");
  if (scene.output.snapshots && (!c.checkpoint.empty() || !c.restart.empty()))
    throw Error::parameter(
        "Scene", "output.snapshots", "true",
        "false with --checkpoint or --restart (snapshots are written into the run file as they "
        "are taken; those of an interrupted run cannot be continued)");
  if (!xdmf.empty() && fs::absolute(fs::path(xdmf).replace_extension(".h5")).lexically_normal() ==
                           fs::absolute(fs::path(out)).lexically_normal())
    throw Error::parameter("fragsim", "--xdmf", xdmf,
                           "its data file (same name, .h5) differs from --out " + out);
  if (!xdmf.empty() && !scene.output.final_state)
    throw Error::parameter("Scene", "output.final_state", "false", "true when --xdmf is given");
  Packing packing;
  if (!restart) packing = make_packing(scene, !scene.output.progress);
  RunObserver observer;
  bool printed = false;
  if (scene.output.progress)
    observer.on_status = [&](const RunStatus& s) {
      status_line(s);
      printed = true;
    };
  RunControl control;
  control.checkpoint_path = c.checkpoint;
  control.checkpoint_every = c.every;
  const RunControl* ctl = c.checkpoint.empty() ? nullptr : &control;
  RunResult result;
  try {
    if (restart) {
      ResumedRun r = resume_run(std::move(*restart), c.restart, &observer, ctl);
      result = std::move(r.result);
      packing = std::move(r.packing);
    } else if (scene.output.snapshots) {
      result = run_impact_to_file(scene, packing, out,
                                  &observer);  // snapshots into the run file as taken
    } else {
      result = run_impact(scene, packing, &observer, ctl);
    }
  } catch (...) {
    if (printed && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);  // end the rewritten line
    throw;
  }
  if (printed && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  if (!scene.output.snapshots) write_run_file(out, scene, packing, result);
  if (!xdmf.empty()) write_final_state_xdmf(result.final_state, xdmf);
  std::cout << run_file_report(out);
}

void pack_command(const SceneOptions& o, const std::string& out) {
  check_output_file(out, "fragsim pack", "--out");
  const Scene scene = load_scene(o);
  PackReport rep;
  const Packing p = load_sample(scene.sample, &rep, scene.integration.threads);
  AtomicOutput file(out);
  {
    H5Writer w(file.temp_path());
    write_packing_group(p, w);
    w.attribute(kPackingGroup, "bulk_solid_fraction", rep.bulk_solid_fraction);
    w.attribute(kPackingGroup, "box_particles", static_cast<std::int64_t>(rep.box_particles));
    w.write_string("scene", scene_to_toml(scene));
    w.attribute("/", "program", std::string("fragsim pack"));
    w.close();
  }
  file.commit();
  std::string how;
  if (!scene.sample.packing_file.empty())
    how = fmt::format("read from {}{}", scene.sample.packing_file,
                      scene.sample.bond_file.empty()
                          ? fmt::format(", Delaunay bonds in {:.2f} s", rep.bond_seconds)
                          : ", bonds from " + scene.sample.bond_file);
  else if (rep.from_cache)
    how = "from cache " + rep.cache_file;
  else
    how = fmt::format(
        "packed in {:.2f} s ({} spheres in the periodic box, from a gas at {:.4g}: bulk solid "
        "fraction {:.4f}), Delaunay bonds in {:.2f} s",
        rep.pack_seconds, rep.box_particles, rep.start_fraction, rep.bulk_solid_fraction,
        rep.bond_seconds);
  std::cout << fmt::format(
      "packing        {}\nparticles      {}\nbeams          {}\ncoordination   {:.4f}\nsolid "
      "fraction {:.4f} "
      "(spheres / bounding sphere), {:.4f} (core, without the surface layer)\ndiameter       "
      "{:.6g} m (bounding "
      "sphere)\nmade           {}\n",
      out, p.size(), p.bonds.size(), p.coordination_number(), p.solid_fraction(),
      p.core_solid_fraction(), 2 * p.bounding_radius(), how);
  std::cout << fmt::format("bonding        {}\n",
                           rep.bonded_by_rule
                               ? bond_criterion(scene.sample).describe()
                               : std::string("as given by the packing or bond file"));
  std::cout << bond_gap_report(bond_gap_stats(p));
  std::cout << density_line(scene.sample, p);
}

void info_command(const std::vector<std::string>& paths, const std::string& morphology_csv) {
  if (!morphology_csv.empty())
    check_output_file(morphology_csv, "fragsim info", "--morphology-csv");
  std::vector<MorphologyRow> rows;
  for (const std::string& path : paths) {
    if (&path != &paths.front()) std::cout << "\n";  // a blank line between files
    if (!fs::is_regular_file(path))
      throw Error::missing_file("fragsim", path, "run or packing file");
    if (!is_hdf5_file(path))
      throw Error::bad_file("fragsim", path,
                            "not an HDF5 file (expected a fragsim run or packing file)");
    bool is_run = false, has_final = false;
    {
      const H5Reader in(path);
      is_run = in.has("summary");
      has_final = in.has("final/particles/position");
    }
    if (is_run) {
      std::cout << run_file_report(path);
      if (has_final) {
        rows.push_back(read_morphology(path));
        std::cout << morphology_report(rows.back().morphology);
      } else {
        std::cout << "morphology    (no final state in the run file: output.final_state = false)\n";
        if (!morphology_csv.empty())
          throw Error::bad_file("fragsim", path,
                                "no final state (/final) for --morphology-csv " + morphology_csv);
      }
      continue;
    }
    if (!morphology_csv.empty())
      throw Error::bad_file("fragsim", path,
                            "a packing file, not a run file (--morphology-csv needs run files)");
    const Packing p = read_packing_hdf5(path);
    std::cout << fmt::format(
        "packing file   {}\nparticles      {}\nbeams          {}\ncoordination   {:.4f}\n"
        "solid fraction {:.4f} (bounding sphere), {:.4f} (core)\n",
        path, p.size(), p.bonds.size(), p.coordination_number(), p.solid_fraction(),
        p.core_solid_fraction());
    std::cout << bond_gap_report(bond_gap_stats(p));
    std::string scene_text;
    {
      const H5Reader in(path);
      if (in.has("scene")) scene_text = in.read_string("scene");
    }
    if (!scene_text.empty()) std::cout << density_line(parse_scene(scene_text, path).sample, p);
  }
  if (!morphology_csv.empty()) {
    write_morphology_csv(morphology_csv, rows);
    std::cout << fmt::format("wrote {} ({} runs)\n", morphology_csv, rows.size());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fragsim: impact fragmentation of a bonded-particle sphere on a hard wall"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", version_line("fragsim"));

  auto run_opt = std::make_shared<SceneOptions>();
  auto run_out = std::make_shared<std::string>("run.h5");
  auto* run =
      app.add_subcommand("run", "Run one impact and write the run file (the default command)");
  add_scene_options(run, *run_opt);
  run->add_option("--out,-o", *run_out, "Run file to write (HDF5; default run.h5)");
  auto run_xdmf = std::make_shared<std::string>();
  run->add_option("--xdmf", *run_xdmf,
                  "Also write the final state for ParaView: FILE.xdmf + FILE.h5");
  auto run_ckpt = std::make_shared<CheckpointOptions>();
  run->add_option(
      "--checkpoint", run_ckpt->checkpoint,
      "Write a checkpoint (HDF5, replaced atomically) every --checkpoint-every of simulated time");
  run->add_option("--checkpoint-every", run_ckpt->every, "Simulated time between checkpoints [s]");
  run->add_option(
      "--restart", run_ckpt->restart,
      "Continue the run of this checkpoint (its scene and packing) to its stop rule; the run file "
      "equals the uninterrupted run's except wall times");

  auto pack_opt = std::make_shared<SceneOptions>();
  auto pack_out = std::make_shared<std::string>();
  auto* pack =
      app.add_subcommand("pack", "Make (or read) the scene's packing only and write it (HDF5)");
  add_scene_options(pack, *pack_opt);
  pack->add_option("--out,-o", *pack_out, "Packing file to write (HDF5)")->required();

  auto info_paths = std::make_shared<std::vector<std::string>>();
  auto info_csv = std::make_shared<std::string>();
  auto* info = app.add_subcommand(
      "info",
      "Summarise run files (or packing files): fragments, energies, run time, and the final "
      "state's "
      "morphology (flattening 1 - h/D of the largest fragment, its lateral extent / D, the "
      "contact-zone "
      "radius / R0 now and initially, and the meridional share of the broken beams above the "
      "contact zone "
      "against the isotropic 0.134; definitions in sim/include/fragkit/sim/morphology.hpp)");
  info->add_option("file", *info_paths, "Run file(s) written by fragsim run, or a packing file")
      ->required();
  info->add_option(
      "--morphology-csv", *info_csv,
      "Also write one CSV line of morphology (SI units; columns named with units) per run file");

  auto scene_opt = std::make_shared<SceneOptions>();
  auto scene_doc = std::make_shared<bool>(false);
  auto* scene =
      app.add_subcommand("scene", "Print the effective scene as TOML (or, with --doc, every key)");
  add_scene_options(scene, *scene_opt);
  scene->add_flag("--doc", *scene_doc,
                  "List every key with type, default, range, unit and meaning");

  add_picture_command(app);
  add_study_commands(app);

  // the studies' and picture's subcommands run in their callbacks, during the parse
  return cli::run_app(app, argc, argv, "fragsim", [&] {
    if (*pack)
      pack_command(*pack_opt, *pack_out);
    else if (*info)
      info_command(*info_paths, *info_csv);
    else if (*scene)
      std::cout << (*scene_doc ? scene_documentation() : scene_to_toml(load_scene(*scene_opt)));
    else if (*run || app.get_subcommands().empty())
      run_command(*run_opt, *run_ckpt, *run_out, *run_xdmf);
  });
}
