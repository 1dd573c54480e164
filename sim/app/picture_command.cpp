#include "picture_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "fragkit/atomic_output.hpp"
#include "fragkit/cli.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/io/snapshot_xdmf.hpp"
#include "fragkit/sim/render/damage.hpp"
#include "fragkit/sim/render/png_writer.hpp"
#include "fragkit/sim/render/render.hpp"
#include "fragkit/sim/scene_file.hpp"

namespace fragkit::sim {

namespace {

namespace fs = std::filesystem;

struct PictureOptions {
  std::string run_file;
  std::string out;  // empty: run file stem + ".png"
  std::string view = "side";
  std::string colour = "fragment";
  double slab = 0.0;  // PictureParams::slab [m]; 0 = 2 mean particle diameters
  int width = 1200;
  long long snapshot = -1;   // < 0: the final state
  double frame_mass = 0.98;  // PictureParams::frame_mass_fraction
};

// "smoke   v0 = 75 m/s   23 fragments   M_max/M0 = 0.612" (with "t = 12.5 us" for a snapshot)
std::string caption(const H5Reader& in, const FinalState& f, double snapshot_time) {
  std::string name = in.attribute_string("/", "scene_name").value_or("?");
  std::string v0 = "?";
  if (in.has("scene"))
    v0 = fmt::format("{:g}",
                     parse_scene(in.read_string("scene"), in.path().string()).impact.velocity);
  // fragments and M_max / M0 from the final state's ids and masses (fragment 0 is the largest)
  const std::int64_t fragments =
      f.fragment.empty() ? 0 : *std::max_element(f.fragment.begin(), f.fragment.end()) + 1;
  double m0 = 0.0, m_max = 0.0;
  for (std::size_t i = 0; i < f.mass.size(); ++i) {
    m0 += f.mass[i];
    if (f.fragment[i] == 0) m_max += f.mass[i];
  }
  const std::string when =
      snapshot_time >= 0 ? fmt::format("   t = {:.4g} us", snapshot_time * 1e6) : "";
  return fmt::format("{}   v0 = {} m/s{}   {} fragments   M_max/M0 = {:.3f}", name, v0, when,
                     fragments, m0 > 0 ? m_max / m0 : 0.0);
}

// The sample's bond count: the first beams of a run's final state (and snapshots) are those.
std::int64_t initial_beams(const H5Reader& in) {
  const std::string bonds = std::string(kPackingGroup) + "/bonds";
  if (in.has(bonds)) {
    const auto d = in.dims(bonds);
    return d.empty() ? 0 : static_cast<std::int64_t>(d[0]);
  }
  return in.attribute_int("summary", "beams_initial").value_or(-1);
}

void run_picture_command(const PictureOptions& o) {
  PictureParams p;
  p.views = picture_views_from_string(o.view);
  p.colour = picture_colour_from_string(o.colour);
  if (!(o.slab >= 0.0) || !std::isfinite(o.slab))
    throw Error::parameter("fragsim picture", "--slab", o.slab,
                           "a thickness >= 0 [m] (0 = 2 mean particle diameters)");
  p.slab = o.slab;
  p.width = o.width;
  if (!(o.frame_mass > 0.0 && o.frame_mass <= 1.0))
    throw Error::parameter("fragsim picture", "--frame-mass", o.frame_mass,
                           "a mass fraction in (0, 1]");
  p.frame_mass_fraction = o.frame_mass;
  if (p.width < 64 || p.width > 20000)
    throw Error::parameter("fragsim picture", "--width", std::to_string(o.width),
                           "an image width in [64, 20000] px");
  const fs::path out =
      o.out.empty() ? fs::path(o.run_file).replace_extension(".png") : fs::path(o.out);
  check_output_file(out, "fragsim picture",
                    o.out.empty() ? "--out (default: the run file's name with .png)" : "--out");
  if (!fs::is_regular_file(o.run_file))
    throw Error::missing_file("fragsim picture", o.run_file, "run file");
  if (!is_hdf5_file(o.run_file))
    throw Error::bad_file("fragsim picture", o.run_file,
                          "not an HDF5 file (expected a fragsim run file)");
  const H5Reader in(o.run_file);
  double t = -1.0;
  const FinalState f =
      o.snapshot < 0 ? read_final_state(in) : read_snapshot_state(in, o.snapshot, &t);
  p.caption = caption(in, f, t);
  if (p.colour == PictureColour::damage) {
    p.initial_beams = initial_beams(in);
    if (p.initial_beams > static_cast<std::int64_t>(f.beam_i.size()) || f.beam_i.empty())
      throw Error::bad_file("fragsim picture", o.run_file,
                            fmt::format("--colour damage needs the beams of the state: {} listed, "
                                        "{} initial",
                                        f.beam_i.size(), p.initial_beams));
    const std::size_t m0 = p.initial_beams < 0 ? f.beam_i.size() : p.initial_beams;
    std::size_t broken = 0;
    for (std::size_t b = 0; b < m0; ++b) broken += !f.beam_intact[b];
    p.caption += fmt::format("   broken {} of {} beams", broken, m0);
  }
  std::int64_t outside = 0;
  const Image img = render_picture(f, p, &outside);
  write_png_rgb(out, static_cast<std::uint32_t>(img.width), static_cast<std::uint32_t>(img.height),
                img.rgb);
  std::cout << fmt::format(
      "wrote {} ({} x {} px): {}{}\n", out.string(), img.width, img.height, p.caption,
      outside > 0
          ? fmt::format("   {} particle{} outside the frame", outside, outside == 1 ? "" : "s")
          : "");
}

}  // namespace

void add_picture_command(CLI::App& app) {
  auto o = std::make_shared<PictureOptions>();
  auto* c = app.add_subcommand(
      "picture", "PNG picture of a run's final state: fragments coloured, seen from the side");
  c->add_option("run", o->run_file, "Run file written by fragsim run (needs output.final_state)")
      ->required();
  c->add_option("--out,-o", o->out, "PNG to write (default: the run file's name with .png)");
  c->add_option("--view", o->view,
                "side (wall at the bottom), top (from above), both side by side, cut (side view of "
                "the slab --slab about the sphere's centre plane y = y_c, which holds the impact "
                "axis) or side+cut (default side)")
      ->check(cli::one_of({"side", "top", "both", "cut", "side+cut"}));
  c->add_option("--colour", o->colour,
                "fragment (one colour per fragment, the default) or damage (each particle shaded "
                "by the share of its initial beams broken at the end, with a colour bar)")
      ->check(cli::one_of({"fragment", "damage"}));
  c->add_option("--slab", o->slab,
                "Thickness of the cut's slab |y - y_c| < slab/2 [m] (default 0 = 2 mean particle "
                "diameters)")
      ->check(cli::at_least(0.0, "a thickness >= 0 m"));
  c->add_option("--width", o->width, "Image width in pixels (default 1200)")
      ->check(cli::number_rule([](double w) { return w >= 64 && w <= 20000 && w == std::floor(w); },
                               "an image width in [64, 20000] px"));
  c->add_option("--frame-mass", o->frame_mass,
                "Frame the box holding this central mass fraction along each image axis, widened "
                "to the whole "
                "largest fragment (default 0.98; 1 frames every particle); the caption counts the "
                "particles left "
                "outside")
      ->check(cli::number_rule([](double f) { return f > 0.0 && f <= 1.0; },
                               "a mass fraction in (0, 1]"));
  c->add_option("--snapshot", o->snapshot,
                "Draw interval snapshot K (0 = the start; needs output.snapshots) instead of the "
                "final state");
  c->callback([o] { run_picture_command(*o); });
}

}  // namespace fragkit::sim
