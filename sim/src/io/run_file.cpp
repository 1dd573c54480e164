#include "fragkit/sim/io/run_file.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/bond_gaps.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/io/snapshot_xdmf.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/version.hpp"

namespace fragkit::sim {

namespace {

using D = std::span<const double>;

// Interleaves equal-length columns into an n x k row-major block.
std::vector<double> rows(std::initializer_list<const std::vector<double>*> cols) {
  const std::size_t n = (*cols.begin())->size(), k = cols.size();
  std::vector<double> out(n * k);
  std::size_t c = 0;
  for (const auto* col : cols) {
    for (std::size_t i = 0; i < n; ++i) out[i * k + c] = (*col)[i];
    ++c;
  }
  return out;
}

std::vector<std::int32_t> pairs(const std::vector<std::int32_t>& a,
                                const std::vector<std::int32_t>& b) {
  std::vector<std::int32_t> out(2 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    out[2 * i] = a[i];
    out[2 * i + 1] = b[i];
  }
  return out;
}

void write_final(H5Writer& out, const FinalState& f) {
  const std::size_t n = f.x.size(), m = f.beam_i.size();
  out.write("final/particles/position", D(rows({&f.x, &f.y, &f.z})), {n, 3});
  out.write("final/particles/velocity", D(rows({&f.vx, &f.vy, &f.vz})), {n, 3});
  out.write("final/particles/orientation", D(rows({&f.qw, &f.qx, &f.qy, &f.qz})), {n, 4});
  out.write("final/particles/angular_velocity", D(rows({&f.wx, &f.wy, &f.wz})), {n, 3});
  out.write("final/particles/radius", D(f.radius));
  out.write("final/particles/mass", D(f.mass));
  out.write("final/particles/fragment", std::span<const std::int64_t>(f.fragment));
  const auto p = pairs(f.beam_i, f.beam_j);
  out.write("final/beams/pairs", std::span<const std::int32_t>(p), {m, 2});
  out.write("final/beams/intact", std::span<const std::uint8_t>(f.beam_intact));
  out.write("final/beams/rest_length", D(f.beam_rest_length));
  out.write("final/beams/heal_count", std::span<const std::int32_t>(f.beam_heal_count));
}

void write_series(H5Writer& out, const TimeSeries& t) {
  out.write("time_series/step", std::span<const std::int64_t>(t.step));
  out.write("time_series/time", D(t.time));
  out.write("time_series/kinetic_translational", D(t.kinetic_translational));
  out.write("time_series/kinetic_rotational", D(t.kinetic_rotational));
  out.write("time_series/beam_elastic", D(t.beam_elastic));
  out.write("time_series/contact_elastic", D(t.contact_elastic));
  out.write("time_series/dissipated", D(t.dissipated));
  out.write("time_series/broken_beam_energy", D(t.broken_beam_energy));
  out.write("time_series/broken", std::span<const std::int64_t>(t.broken));
  out.write("time_series/healed", std::span<const std::int64_t>(t.healed));
  out.write("time_series/wall_force", D(t.wall_force));
}

void write_bond_log(H5Writer& out, const BondLog& b) {
  const std::size_t k = b.time.size();
  out.write("bond_log/time", D(b.time));
  out.write("bond_log/step", std::span<const std::int64_t>(b.step));
  const auto p = pairs(b.i, b.j);
  out.write("bond_log/pairs", std::span<const std::int32_t>(p), {k, 2});
  out.write("bond_log/position", D(rows({&b.x, &b.y, &b.z})), {k, 3});
  const std::vector<std::int32_t> kind(b.kind.begin(), b.kind.end());  // H5Writer has no int8
  out.write("bond_log/kind", std::span<const std::int32_t>(kind));
}

}  // namespace

void write_run_groups(H5Writer& out, const Scene& scene, const Packing& packing,
                      const RunResult& r) {
  out.write_string("scene", scene_to_toml(scene));
  write_packing_group(packing, out);
  if (scene.output.final_state && !r.final_state.x.empty()) write_final(out, r.final_state);
  if (r.fragments.size() > 0) write_table_group(r.fragments, out);
  if (scene.output.time_series) write_series(out, r.series);
  if (scene.output.bond_log) write_bond_log(out, r.bond_log);
  const RunSummary& s = r.summary;
  out.group("summary");
  auto i64 = [&](const char* n, std::int64_t v) { out.attribute("summary", n, v); };
  auto dbl = [&](const char* n, double v) { out.attribute("summary", n, v); };
  i64("steps", s.steps);
  dbl("simulated_time", s.simulated_time);
  dbl("wall_time", s.wall_time);
  dbl("time_step", s.time_step);
  dbl("stable_time_step", s.stable_time_step);
  dbl("stable_time_step_seen", s.stable_time_step_seen);
  out.attribute("summary", "stop_reason", std::string(to_string(s.stop_reason)));
  i64("quiet_window_steps", s.quiet_window_steps);
  dbl("quiet_window_time", s.quiet_window_time);
  out.attribute("summary", "quiet_counts", s.quiet_counts);
  i64("quiet_steps_at_end", s.quiet_steps_at_end);
  dbl("first_contact_time", s.first_contact_time);
  dbl("energy_input", s.energy_input);
  dbl("energy_error", s.energy_error);
  i64("beams_initial", s.beams_initial);
  i64("broken", s.broken);
  i64("broken_stretching", s.broken_stretching);
  i64("healed", s.healed);
  i64("particles", s.particles);
  dbl("particle_steps_per_second", s.particle_steps_per_second);
  i64("threads", s.threads);
  out.attribute("summary", "integrator", s.integrator);
  i64("snapshots", s.snapshots);
  out.attribute("summary", "density_kind", s.density_kind);
  dbl("particle_density", s.particle_density);
  dbl("sample_mass", s.sample_mass);
  dbl("bulk_diameter", s.bulk_diameter);
  dbl("bulk_density", s.bulk_density);
  out.attribute("/", "program", std::string("fragsim"));
  out.attribute("/", "version", std::string(FRAGKIT_VERSION));
  out.attribute("/", "scene_name", scene.name);
}

void write_run_file(const std::filesystem::path& path, const Scene& scene, const Packing& packing,
                    const RunResult& result) {
  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    write_run_groups(w, scene, packing, result);
    w.close();
  }
  out.commit();
}

RunResult run_impact_to_file(const Scene& scene, const Packing& packing,
                             const std::filesystem::path& path, const RunObserver* observer) {
  if (!scene.output.snapshots) {
    RunResult r = run_impact(scene, packing, observer);
    write_run_file(path, scene, packing, r);
    return r;
  }
  RunResult r;
  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    SnapshotRecorder rec(w);
    RunControl control;
    control.snapshot_sink = rec.sink();
    r = run_impact(scene, packing, observer, &control);
    rec.finish();
    write_run_groups(w, scene, packing, r);
    w.close();
  }
  out.commit();
  write_snapshot_series_xdmf(snapshot_xdmf_path(path), path);
  return r;
}

RunSummary read_run_summary(const H5Reader& in) {
  if (!in.has("summary") || !in.attribute_int("summary", "steps"))
    throw Error::bad_file("fragsim", in.path(), "not a fragsim run file (no /summary attributes)");
  RunSummary s;
  auto i64 = [&](const char* n) { return in.attribute_int("summary", n).value_or(0); };
  auto dbl = [&](const char* n) { return in.attribute_double("summary", n).value_or(0.0); };
  s.steps = i64("steps");
  s.simulated_time = dbl("simulated_time");
  s.wall_time = dbl("wall_time");
  s.time_step = dbl("time_step");
  s.stable_time_step = dbl("stable_time_step");
  s.stable_time_step_seen = dbl("stable_time_step_seen");
  s.stop_reason = in.attribute_string("summary", "stop_reason").value_or("") == "quiet"
                      ? StopReason::quiet
                      : StopReason::max_time;
  s.quiet_window_steps = i64("quiet_window_steps");  // run files before the stop window: 0
  s.quiet_window_time = dbl("quiet_window_time");
  s.quiet_counts = in.attribute_string("summary", "quiet_counts").value_or("");
  s.quiet_steps_at_end = i64("quiet_steps_at_end");
  s.first_contact_time = dbl("first_contact_time");
  s.energy_input = dbl("energy_input");
  s.energy_error = dbl("energy_error");
  s.beams_initial = i64("beams_initial");
  s.broken = i64("broken");
  s.broken_stretching = i64("broken_stretching");
  s.healed = i64("healed");
  s.particles = i64("particles");
  s.particle_steps_per_second = dbl("particle_steps_per_second");
  s.threads = static_cast<int>(i64("threads"));
  s.integrator = in.attribute_string("summary", "integrator").value_or("");
  s.snapshots = i64("snapshots");
  s.density_kind = in.attribute_string("summary", "density_kind").value_or("");
  s.particle_density = dbl("particle_density");
  s.sample_mass = dbl("sample_mass");
  s.bulk_diameter = dbl("bulk_diameter");
  s.bulk_density = dbl("bulk_density");
  return s;
}

FinalState read_final_state(const H5Reader& in) {
  if (!in.has("final/particles/position"))
    throw Error::bad_file("fragsim", in.path(),
                          "no final state in the run file (/final/particles; the scene had "
                          "output.final_state = false)");
  const std::size_t n = in.dims("final/particles/position").at(0);
  auto column = [&](const std::string& name, std::size_t width) {
    if (!in.has(name))
      throw Error::bad_file("fragsim", in.path(), "dataset /" + name + " is missing");
    auto v = in.read_doubles(name);
    if (v.size() != n * width)
      throw Error::bad_file(
          "fragsim", in.path(),
          fmt::format("dataset /{} has {} values, expected {} ({} particles x {})", name, v.size(),
                      n * width, n, width));
    return v;
  };
  auto split = [&](const std::vector<double>& v, std::size_t width,
                   std::initializer_list<std::vector<double>*> cols) {
    std::size_t c = 0;
    for (auto* col : cols) {
      col->resize(n);
      for (std::size_t i = 0; i < n; ++i) (*col)[i] = v[i * width + c];
      ++c;
    }
  };
  FinalState f;
  split(column("final/particles/position", 3), 3, {&f.x, &f.y, &f.z});
  split(column("final/particles/velocity", 3), 3, {&f.vx, &f.vy, &f.vz});
  split(column("final/particles/orientation", 4), 4, {&f.qw, &f.qx, &f.qy, &f.qz});
  split(column("final/particles/angular_velocity", 3), 3, {&f.wx, &f.wy, &f.wz});
  f.radius = column("final/particles/radius", 1);
  f.mass = column("final/particles/mass", 1);
  if (!in.has("final/particles/fragment"))
    throw Error::bad_file("fragsim", in.path(), "dataset /final/particles/fragment is missing");
  f.fragment = in.read_ints("final/particles/fragment");
  if (f.fragment.size() != n)
    throw Error::bad_file(
        "fragsim", in.path(),
        fmt::format("dataset /final/particles/fragment has {} values, expected {}",
                    f.fragment.size(), n));
  if (in.has("final/beams/pairs")) {
    const auto pr = in.read_ints("final/beams/pairs");
    const std::size_t m = pr.size() / 2;
    for (std::size_t b = 0; b < m; ++b) {
      f.beam_i.push_back(static_cast<std::int32_t>(pr[2 * b]));
      f.beam_j.push_back(static_cast<std::int32_t>(pr[2 * b + 1]));
    }
    for (const auto v : in.read_ints("final/beams/intact"))
      f.beam_intact.push_back(static_cast<std::uint8_t>(v));
    f.beam_rest_length = in.read_doubles("final/beams/rest_length");
    for (const auto v : in.read_ints("final/beams/heal_count"))
      f.beam_heal_count.push_back(static_cast<std::int32_t>(v));
    if (f.beam_intact.size() != m || f.beam_rest_length.size() != m ||
        f.beam_heal_count.size() != m)
      throw Error::bad_file("fragsim", in.path(),
                            fmt::format("the /final/beams columns do not all have {} rows", m));
  }
  return f;
}

std::string run_file_report(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path))
    throw Error::missing_file("fragsim", path, "run file");
  if (!is_hdf5_file(path))
    throw Error::bad_file("fragsim", path, "not an HDF5 file (expected a fragsim run file)");
  const H5Reader in(path);
  const RunSummary s = read_run_summary(in);
  std::string out = fmt::format("run file      {}\nscene         {}\n", path.string(),
                                in.attribute_string("/", "scene_name").value_or("?"));
  out += fmt::format("particles     {}   beams {}   broken {} (stretching {})   healed {}\n",
                     s.particles, s.beams_initial, s.broken, s.broken_stretching, s.healed);
  if (const auto z = in.attribute_double(kPackingGroup, "coordination_number"))
    out += fmt::format("sample        coordination {:.4f}   solid fraction {:.4f} (core {:.4f})\n",
                       *z, in.attribute_double(kPackingGroup, "solid_fraction").value_or(0.0),
                       in.attribute_double(kPackingGroup, "core_solid_fraction").value_or(0.0));
  if (in.has(std::string(kPackingGroup) + "/position"))
    out += bond_gap_report(bond_gap_stats(read_packing_group(in)), 14);
  if (!s.density_kind.empty())  // run files written before the key existed have none
    out += fmt::format(
        "density       particles {:.6g} kg/m^3 (sample.density_kind = {}{}); sphere mass {:.6g} "
        "kg = bulk {:.6g} kg/m^3 x pi D^3 / 6, D = {:.6g} m\n",
        s.particle_density, s.density_kind,
        s.density_kind == "bulk" ? fmt::format(": bulk density / solid fraction {:.4f}",
                                               s.bulk_density / s.particle_density)
                                 : "",
        s.sample_mass, s.bulk_density, s.bulk_diameter);
  if (in.has(kFragmentGroup)) {
    const FragmentTable t = read_table_group(in);
    std::vector<double> m = t.mass;
    std::sort(m.begin(), m.end(), std::greater<>());
    const double m1 = m.empty() ? 0 : m[0], m2 = m.size() > 1 ? m[1] : 0;
    out += fmt::format("fragments     {}   sphere mass m0 = {:.6g} kg\n", t.size(), t.m0);
    out +=
        fmt::format("largest       {:.6g} kg  ({:.4g} m0)\nsecond        {:.6g} kg  ({:.4g} m0)\n",
                    m1, m1 / t.m0, m2, m2 / t.m0);
  } else {
    out += "fragments     (none written)\n";
  }
  out += fmt::format("energy        input {:.6g} J   relative error at end {:.3g}\n",
                     s.energy_input, s.energy_error);
  if (in.has("time_series/time") && !in.read_doubles("time_series/time").empty()) {
    auto last = [&](const char* d) {
      return in.read_doubles(std::string("time_series/") + d).back();
    };
    out += fmt::format(
        "  at end      kinetic {:.6g} J (rotation {:.6g} J), beams {:.6g} J, contacts {:.6g} J,\n"
        "              dissipated {:.6g} J, carried off by broken beams {:.6g} J\n",
        last("kinetic_translational"), last("kinetic_rotational"), last("beam_elastic"),
        last("contact_elastic"), last("dissipated"), last("broken_beam_energy"));
  }
  if (s.snapshots > 0)
    out += fmt::format("snapshots     {} in /snapshots (ParaView: {})\n", s.snapshots,
                       snapshot_xdmf_path(path).filename().string());
  out += fmt::format(
      "steps         {}   dt {:.4g} s (stable bound {:.4g} s, smallest during the run {:.4g} s)"
      "   simulated {:.6g} s   stop: {}\n",
      s.steps, s.time_step, s.stable_time_step, s.stable_time_step_seen, s.simulated_time,
      to_string(s.stop_reason));
  if (s.quiet_window_steps > 0)  // run files written before the stop window have none
    out += fmt::format(
        "stop rule     {}: window {} steps = {:.4g} us without {} (largest fragment off the "
        "wall), {} counted at the end\n",
        s.stop_reason == StopReason::quiet ? "quiet window full" : "max_time reached first",
        s.quiet_window_steps, 1e6 * s.quiet_window_time,
        s.quiet_counts == "fragments" ? "a change of the fragments" : s.quiet_counts,
        s.quiet_steps_at_end);
  out += fmt::format("run time      {:.3f} s on {} threads, {:.3g} particle-steps/s, {}\n",
                     s.wall_time, s.threads, s.particle_steps_per_second, s.integrator);
  return out;
}

}  // namespace fragkit::sim
