// Engine checkpoints: an EngineState (Engine::state_snapshot / restore) in an HDF5 file.
#include "fragkit/sim/io/checkpoint.hpp"

#include <span>
#include <string>
#include <system_error>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/scene_file.hpp"

namespace fragkit::sim {
namespace {

constexpr const char* kFormat = "fragsim-checkpoint";
constexpr std::int64_t kVersion = 1;

std::span<const double> flat(const std::vector<V3>& v) {
  return {reinterpret_cast<const double*>(v.data()), 3 * v.size()};
}
std::span<const double> flat(const std::vector<Quat>& v) {
  return {reinterpret_cast<const double*>(v.data()), 4 * v.size()};
}

// Reads columns of one group and checks their lengths; errors name the file and dataset.
class ColumnReader {
 public:
  ColumnReader(const H5Reader& r, std::string group) : r_(r), g_(std::move(group)) {}

  std::string path(const std::string& name) const { return g_ + "/" + name; }
  void require(const std::string& name) const {
    if (!r_.has(path(name)))
      throw Error::bad_file("fragsim", r_.path(),
                            "checkpoint dataset " + path(name) + " is missing");
  }
  void check_size(const std::string& name, std::size_t got, std::size_t want) const {
    if (got != want)
      throw Error::bad_file("fragsim", r_.path(),
                            "checkpoint dataset " + path(name) + " has " + std::to_string(got) +
                                " values, expected " + std::to_string(want));
  }
  std::vector<double> doubles(const std::string& name, std::size_t want) const {
    require(name);
    std::vector<double> v = r_.read_doubles(path(name));
    check_size(name, v.size(), want);
    return v;
  }
  std::vector<V3> vectors(const std::string& name, std::size_t n) const {
    const std::vector<double> d = doubles(name, 3 * n);
    std::vector<V3> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = {d[3 * i], d[3 * i + 1], d[3 * i + 2]};
    return v;
  }
  std::vector<Quat> quats(const std::string& name, std::size_t n) const {
    const std::vector<double> d = doubles(name, 4 * n);
    std::vector<Quat> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = {d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]};
    return v;
  }
  template <class T>
  std::vector<T> ints(const std::string& name, std::size_t want) const {
    require(name);
    const std::vector<std::int64_t> d = r_.read_ints(path(name));
    check_size(name, d.size(), want);
    return std::vector<T>(d.begin(), d.end());
  }
  std::size_t length(const std::string& name) const {
    require(name);
    return r_.dims(path(name)).empty() ? 0 : r_.dims(path(name))[0];
  }
  double scalar(const std::string& name) const { return doubles(name, 1)[0]; }
  std::int64_t integer(const std::string& name) const { return ints<std::int64_t>(name, 1)[0]; }

 private:
  const H5Reader& r_;
  std::string g_;
};

void write_engine_state(H5Writer& w, const std::string& group, const EngineState& st) {
  const std::string g = group + "/";
  auto scalar = [&](const char* name, double v) {
    w.write(g + name, std::span<const double>(&v, 1));
  };
  auto integer = [&](const char* name, std::int64_t v) {
    w.write(g + name, std::span<const std::int64_t>(&v, 1));
  };
  auto vec = [&](const std::string& name, const std::vector<V3>& v) {
    w.write(g + name, flat(v), {v.size(), 3});
  };
  integer("step", st.step);
  scalar("time", st.time);
  scalar("time_step", st.time_step);
  scalar("stable_bound", st.stable_step.bound);
  scalar("stable_translational", st.stable_step.translational);
  scalar("stable_rotational", st.stable_step.rotational);
  scalar("stable_bound_seen", st.stable_step_seen);
  integer("threads", st.threads);
  scalar("dissipated", st.dissipated);
  scalar("broken_energy", st.broken_energy);
  integer("broken", st.broken);
  integer("broken_stretching", st.broken_stretching);
  integer("healed", st.healed);
  scalar("wall_force", st.wall_force);
  integer("touching_wall", st.touching_wall ? 1 : 0);
  // particles
  w.write(g + "particles/radius", st.radius);
  vec("particles/x", st.x);
  vec("particles/v", st.v);
  w.write(g + "particles/q", flat(st.q), {st.q.size(), 4});
  vec("particles/w", st.w);
  vec("particles/f", st.f);  // Verlet's first half kick uses the last loads
  vec("particles/m", st.m);
  const bool gear_history = !st.gear_g[0].empty();
  integer("gear/present", gear_history ? 1 : 0);
  for (int k = 0; gear_history && k < 4; ++k) {  // g2..g5 (the first is v, w)
    vec("gear/g" + std::to_string(k + 2), st.gear_g[k]);
    vec("gear/h" + std::to_string(k + 2), st.gear_h[k]);
  }
  // beams: every column, including the optional ones (empty when unused)
  const BeamSet& b = st.beams;
  w.write(g + "beams/i", b.i);
  w.write(g + "beams/j", b.j);
  w.write(g + "beams/rest_length", b.rest_length);
  w.write(g + "beams/frame_i", flat(b.frame_i), {b.frame_i.size(), 4});
  w.write(g + "beams/frame_j", flat(b.frame_j), {b.frame_j.size(), 4});
  w.write(g + "beams/intact", b.intact);
  w.write(g + "beams/threshold_strain", b.threshold_strain);
  w.write(g + "beams/threshold_bending", b.threshold_bending);
  w.write(g + "beams/broken_step", b.broken_step);
  w.write(g + "beams/pressed_time", b.pressed_time);
  w.write(g + "beams/heal_count", b.heal_count);
  w.write(g + "healing/dormant", st.dormant);  // broken beams heal skips until the next build
  // neighbour list as it is, so the continued run rebuilds when the uninterrupted one does
  w.write(g + "neighbours/first", st.pair_first);
  w.write(g + "neighbours/second", st.pair_second);
  vec("neighbours/reference_positions", st.reference_positions);
  integer("neighbours/builds", st.neighbour_builds);
  vec("neighbours/mean_displacement", {st.list_mean});  // the predictor's list check
  vec("neighbours/mean_step", {st.list_step});
  w.write(g + "thread_ranges", st.thread_ranges);  // the force loop's ranges (Engine::rebalance)
}

// The state write_engine_state wrote, checked against `engine` (same radii, its optional beam
// columns); errors name the file and dataset.
EngineState read_engine_state(const H5Reader& r, const std::string& group, const Engine& engine) {
  const ColumnReader c(r, group);
  const std::size_t n = engine.state().size();
  EngineState st;
  st.radius = c.doubles("particles/radius", n);
  for (std::size_t i = 0; i < n; ++i)
    if (st.radius[i] != engine.state().radius[i])
      throw Error::bad_file("fragsim", r.path(),
                            "checkpoint particle radii differ from the engine's");
  st.step = c.integer("step");
  st.time = c.scalar("time");
  st.time_step = c.scalar("time_step");
  st.stable_step = {c.scalar("stable_bound"), c.scalar("stable_translational"),
                    c.scalar("stable_rotational")};
  st.stable_step_seen = c.scalar("stable_bound_seen");
  const std::int64_t threads = c.integer("threads");
  if (threads < 1 || threads > 4096)
    throw Error::bad_file("fragsim", r.path(),
                          "checkpoint dataset " + c.path("threads") + " = " +
                              std::to_string(threads) + ", expected 1 to 4096");
  st.threads = static_cast<int>(threads);
  st.dissipated = c.scalar("dissipated");
  st.broken_energy = c.scalar("broken_energy");
  st.broken = c.integer("broken");
  st.broken_stretching = c.integer("broken_stretching");
  st.healed = c.integer("healed");
  st.wall_force = c.scalar("wall_force");
  st.touching_wall = c.integer("touching_wall") != 0;

  st.x = c.vectors("particles/x", n);
  st.v = c.vectors("particles/v", n);
  st.q = c.quats("particles/q", n);
  st.w = c.vectors("particles/w", n);
  st.f = c.vectors("particles/f", n);
  st.m = c.vectors("particles/m", n);
  if (c.integer("gear/present") != 0)
    for (int k = 0; k < 4; ++k) {
      st.gear_g[k] = c.vectors("gear/g" + std::to_string(k + 2), n);
      st.gear_h[k] = c.vectors("gear/h" + std::to_string(k + 2), n);
    }

  const std::size_t nb = c.length("beams/i");
  BeamSet& b = st.beams;
  b.i = c.ints<std::int32_t>("beams/i", nb);
  b.j = c.ints<std::int32_t>("beams/j", nb);
  for (std::size_t k = 0; k < nb; ++k)
    if (b.i[k] < 0 || b.j[k] < 0 || static_cast<std::size_t>(b.i[k]) >= n ||
        static_cast<std::size_t>(b.j[k]) >= n)
      throw Error::bad_file("fragsim", r.path(),
                            "checkpoint beam " + std::to_string(k) +
                                " joins particles outside [0, " + std::to_string(n) + ")");
  b.rest_length = c.doubles("beams/rest_length", nb);
  b.frame_i = c.quats("beams/frame_i", nb);
  b.frame_j = c.quats("beams/frame_j", nb);
  b.intact = c.ints<std::uint8_t>("beams/intact", nb);
  const std::size_t nd = engine.beam_disorder() ? nb : 0, nh = engine.beam_healing() ? nb : 0;
  b.threshold_strain = c.doubles("beams/threshold_strain", nd);
  b.threshold_bending = c.doubles("beams/threshold_bending", nd);
  b.broken_step = c.ints<std::int64_t>("beams/broken_step", nh);
  b.pressed_time = c.doubles("beams/pressed_time", nh);
  b.heal_count = c.ints<std::int32_t>("beams/heal_count", nh);
  // healing/dormant (older checkpoints: absent, i.e. none dormant, which heals the same
  // beams: a dormant beam is not pressed before the next list build, which marks anew)
  st.dormant = r.has(c.path("healing/dormant")) ? c.ints<std::uint8_t>("healing/dormant", nh)
                                                : std::vector<std::uint8_t>(nh, 0);

  const std::size_t np = c.length("neighbours/first");
  st.pair_first = c.ints<std::int32_t>("neighbours/first", np);
  st.pair_second = c.ints<std::int32_t>("neighbours/second", np);
  for (std::size_t p = 0; p < np; ++p)
    if (st.pair_first[p] < 0 || st.pair_second[p] < 0 ||
        static_cast<std::size_t>(st.pair_first[p]) >= n ||
        static_cast<std::size_t>(st.pair_second[p]) >= n)
      throw Error::bad_file("fragsim", r.path(),
                            "checkpoint neighbour pair " + std::to_string(p) +
                                " has a particle outside [0, " + std::to_string(n) + ")");
  st.reference_positions = c.vectors("neighbours/reference_positions", n);
  st.neighbour_builds = c.integer("neighbours/builds");
  if (r.has(c.path("neighbours/mean_displacement"))) {  // absent before 2026-12 (then 0)
    st.list_mean = c.vectors("neighbours/mean_displacement", 1)[0];
    st.list_step = c.vectors("neighbours/mean_step", 1)[0];
  }
  // the saved ranges when the thread count is the same (older checkpoints: none, the equal
  // split until the next neighbour-list build rebalances)
  const std::size_t nr = static_cast<std::size_t>(st.threads) + 1;
  if (r.has(c.path("thread_ranges")) && c.length("thread_ranges") == nr) {
    st.thread_ranges = c.ints<std::int32_t>("thread_ranges", nr);
    const std::vector<std::int32_t>& ranges = st.thread_ranges;
    bool ok = ranges.front() == 0 && ranges.back() == static_cast<std::int32_t>(n);
    for (std::size_t t = 1; t < ranges.size(); ++t) ok = ok && ranges[t - 1] <= ranges[t];
    if (!ok)
      throw Error::bad_file(
          "fragsim", r.path(),
          "checkpoint thread_ranges is not ascending from 0 to " + std::to_string(n));
  }
  return st;
}

void write_progress(H5Writer& w, const std::string& group, const RunProgress& p) {
  const std::string g = group + "/";
  auto scalar = [&](const char* name, double v) {
    w.write(g + name, std::span<const double>(&v, 1));
  };
  auto integer = [&](const char* name, std::int64_t v) {
    w.write(g + name, std::span<const std::int64_t>(&v, 1));
  };
  scalar("energy_input", p.energy_input);
  scalar("first_contact_time", p.first_contact_time);
  integer("quiet", p.quiet);
  integer("steps", p.steps);
  integer("beams_initial", p.beams_initial);
  scalar("wall_time", p.wall_time);
  const TimeSeries& t = p.series;
  w.write(g + "series/step", t.step);
  w.write(g + "series/time", t.time);
  w.write(g + "series/kinetic_translational", t.kinetic_translational);
  w.write(g + "series/kinetic_rotational", t.kinetic_rotational);
  w.write(g + "series/beam_elastic", t.beam_elastic);
  w.write(g + "series/contact_elastic", t.contact_elastic);
  w.write(g + "series/dissipated", t.dissipated);
  w.write(g + "series/broken_beam_energy", t.broken_beam_energy);
  w.write(g + "series/broken", t.broken);
  w.write(g + "series/healed", t.healed);
  w.write(g + "series/wall_force", t.wall_force);
  const BondLog& b = p.bond_log;
  w.write(g + "bond_log/time", b.time);
  w.write(g + "bond_log/step", b.step);
  w.write(g + "bond_log/i", b.i);
  w.write(g + "bond_log/j", b.j);
  w.write(g + "bond_log/x", b.x);
  w.write(g + "bond_log/y", b.y);
  w.write(g + "bond_log/z", b.z);
  const std::vector<std::int64_t> kind(b.kind.begin(), b.kind.end());
  w.write(g + "bond_log/kind", kind);
  if (p.stop) {  // the stop rule (stop_rule.hpp): window, undecided breaks, largest fragment
    const StopRule::State& st = *p.stop;
    const QuietWindow::State& q = st.window;
    integer("stop_rule/quiet", q.quiet);
    integer("stop_rule/frontier", q.frontier);
    w.write(g + "stop_rule/counting", q.counting);
    std::vector<std::int32_t> beam, heal_count;
    std::vector<std::int64_t> step;
    for (const QuietWindow::Pending& e : q.pending) {
      beam.push_back(e.beam);
      heal_count.push_back(e.heal_count);
      step.push_back(e.step);
    }
    w.write(g + "stop_rule/pending_beam", beam);
    w.write(g + "stop_rule/pending_heal_count", heal_count);
    w.write(g + "stop_rule/pending_step", step);
    w.write(g + "stop_rule/openings", q.openings);
    integer("stop_rule/contact", st.contact ? 1 : 0);
    w.write(g + "stop_rule/largest_fragment", st.members);
    integer("stop_rule/refreshed_step", st.refreshed_step);
    integer("stop_rule/refreshed_events", st.refreshed_events);
    if (!st.partition.empty()) {  // quiet_counts = fragments
      w.write(g + "stop_rule/partition", st.partition);
      integer("stop_rule/partition_step", st.partition_step);
      integer("stop_rule/last_event_step", st.last_event_step);
    }
  }
}

RunProgress read_progress(const H5Reader& r, const std::string& group) {
  const ColumnReader c(r, group);
  RunProgress p;
  p.energy_input = c.scalar("energy_input");
  p.first_contact_time = c.scalar("first_contact_time");
  p.quiet = c.integer("quiet");
  p.steps = c.integer("steps");
  p.beams_initial = c.integer("beams_initial");
  p.wall_time = c.scalar("wall_time");
  const std::size_t ns = c.length("series/time");
  TimeSeries& t = p.series;
  t.step = c.ints<std::int64_t>("series/step", ns);
  t.time = c.doubles("series/time", ns);
  t.kinetic_translational = c.doubles("series/kinetic_translational", ns);
  t.kinetic_rotational = c.doubles("series/kinetic_rotational", ns);
  t.beam_elastic = c.doubles("series/beam_elastic", ns);
  t.contact_elastic = c.doubles("series/contact_elastic", ns);
  t.dissipated = c.doubles("series/dissipated", ns);
  t.broken_beam_energy = c.doubles("series/broken_beam_energy", ns);
  t.broken = c.ints<std::int64_t>("series/broken", ns);
  t.healed = c.ints<std::int64_t>("series/healed", ns);
  t.wall_force = c.doubles("series/wall_force", ns);
  const std::size_t nl = c.length("bond_log/time");
  BondLog& b = p.bond_log;
  b.time = c.doubles("bond_log/time", nl);
  b.step = c.ints<std::int64_t>("bond_log/step", nl);
  b.i = c.ints<std::int32_t>("bond_log/i", nl);
  b.j = c.ints<std::int32_t>("bond_log/j", nl);
  b.x = c.doubles("bond_log/x", nl);
  b.y = c.doubles("bond_log/y", nl);
  b.z = c.doubles("bond_log/z", nl);
  b.kind = c.ints<std::int8_t>("bond_log/kind", nl);
  if (r.has(c.path("stop_rule"))) {  // older checkpoints: none (run_engine starts it afresh)
    StopRule::State st;
    QuietWindow::State& q = st.window;
    q.quiet = c.integer("stop_rule/quiet");
    q.frontier = c.integer("stop_rule/frontier");
    q.counting = c.ints<std::uint8_t>("stop_rule/counting", c.length("stop_rule/counting"));
    const std::size_t np = c.length("stop_rule/pending_beam");
    const auto beam = c.ints<std::int32_t>("stop_rule/pending_beam", np);
    const auto heal_count = c.ints<std::int32_t>("stop_rule/pending_heal_count", np);
    const auto step = c.ints<std::int64_t>("stop_rule/pending_step", np);
    for (std::size_t k = 0; k < np; ++k) q.pending.push_back({beam[k], heal_count[k], step[k]});
    q.openings = c.ints<std::int64_t>("stop_rule/openings", c.length("stop_rule/openings"));
    st.contact = c.integer("stop_rule/contact") != 0;
    st.members =
        c.ints<std::int32_t>("stop_rule/largest_fragment", c.length("stop_rule/largest_fragment"));
    st.refreshed_step = c.integer("stop_rule/refreshed_step");
    st.refreshed_events = c.integer("stop_rule/refreshed_events");
    if (r.has(c.path("stop_rule/partition"))) {
      st.partition = c.ints<std::int32_t>("stop_rule/partition", c.length("stop_rule/partition"));
      st.partition_step = c.integer("stop_rule/partition_step");
      st.last_event_step = c.integer("stop_rule/last_event_step");
    }
    p.stop = std::move(st);
  }
  return p;
}

}  // namespace

void write_checkpoint(const Engine& engine, const std::filesystem::path& path,
                      const RunProgress* progress, const Packing* packing) {
  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    w.group("checkpoint");
    w.attribute("checkpoint", "format", std::string(kFormat));
    w.attribute("checkpoint", "version", kVersion);
    w.write_string("checkpoint/scene", scene_to_toml(engine.scene(), false));
    write_engine_state(w, "checkpoint/engine", engine.state_snapshot());
    if (progress) write_progress(w, "checkpoint/run", *progress);
    if (packing) write_packing_group(*packing, w);
    w.close();
  }
  out.commit();
}

Restart read_restart(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error::missing_file("fragsim", path, "checkpoint");
  const H5Reader r(path);
  if (r.attribute_string("checkpoint", "format").value_or("") != kFormat ||
      !r.has("checkpoint/scene"))
    throw Error::bad_file(
        "fragsim", path,
        "not a fragsim checkpoint (expected group /checkpoint with attribute format = \"" +
            std::string(kFormat) + "\", written by fragsim run --checkpoint)");
  const std::int64_t version = r.attribute_int("checkpoint", "version").value_or(0);
  if (version != kVersion)
    throw Error::bad_file(
        "fragsim", path,
        "checkpoint version " + std::to_string(version) + ", expected " + std::to_string(kVersion));
  const Scene scene =
      parse_scene(r.read_string("checkpoint/scene"), path.string() + ":/checkpoint/scene");
  const ColumnReader c(r, "checkpoint/engine");
  const std::size_t n = c.length("particles/radius");
  const std::vector<double> radius = c.doubles("particles/radius", n);
  const std::vector<V3> x = c.vectors("particles/x", n);
  if (n == 0) throw Error::bad_file("fragsim", path, "checkpoint has no particles");
  Packing p;  // no bonds: the beams come from the checkpoint
  for (std::size_t i = 0; i < n; ++i) {
    p.position.push_back({x[i].x, x[i].y, x[i].z});
    p.radius.push_back(radius[i]);
  }
  Restart out{Engine(scene, p, false), std::nullopt, std::nullopt};
  out.engine.restore(read_engine_state(r, "checkpoint/engine", out.engine));
  if (r.has("checkpoint/run")) out.progress = read_progress(r, "checkpoint/run");
  if (r.has(kPackingGroup)) out.packing = read_packing_group(r);
  return out;
}

Engine read_checkpoint(const std::filesystem::path& path) {
  return std::move(read_restart(path).engine);
}

ResumedRun resume_run(const std::filesystem::path& path, const RunObserver* observer,
                      const RunControl* control) {
  return resume_run(read_restart(path), path, observer, control);
}

ResumedRun resume_run(Restart rs, const std::filesystem::path& path, const RunObserver* observer,
                      const RunControl* control) {
  if (!rs.progress || !rs.packing)
    throw Error::bad_file(
        "fragsim", path,
        "checkpoint of an engine only (no /checkpoint/run and /packing): written by "
        "write_checkpoint, not by fragsim run --checkpoint, so there is no run to continue");
  if (const auto& st = rs.progress->stop) {  // indices the stop rule will read
    const std::size_t n = rs.engine.state().size(), nb = rs.engine.beams().size();
    auto bad = [&](const char* dataset, const std::string& what) {
      throw Error::bad_file(
          "fragsim", path,
          std::string("checkpoint dataset checkpoint/run/stop_rule/") + dataset + " " + what);
    };
    for (const std::int32_t i : st->members)
      if (i < 0 || static_cast<std::size_t>(i) >= n)
        bad("largest_fragment", "has a particle outside [0, " + std::to_string(n) + ")");
    if (!st->partition.empty() && st->partition.size() != n)
      bad("partition", "has " + std::to_string(st->partition.size()) +
                           " values, expected one per particle (" + std::to_string(n) + ")");
    for (const std::int32_t i : st->partition)
      if (i < 0 || static_cast<std::size_t>(i) >= n)
        bad("partition", "has a particle outside [0, " + std::to_string(n) + ")");
    for (const QuietWindow::Pending& e : st->window.pending)
      if (e.beam < 0 || static_cast<std::size_t>(e.beam) >= nb)
        bad("pending_beam", "has a beam outside [0, " + std::to_string(nb) + ")");
    const std::int64_t after = rs.engine.step_count() - st->window.frontier;
    if (after < 0 || static_cast<std::size_t>(after) != st->window.counting.size())
      bad("counting", "has " + std::to_string(st->window.counting.size()) +
                          " values, expected step - frontier = " + std::to_string(after));
  }
  RunControl c = control ? *control : RunControl{};
  c.packing = &*rs.packing;
  ResumedRun out{{}, *rs.packing, rs.engine.scene()};
  out.result = run_engine(rs.engine, observer, &c, &*rs.progress);
  return out;
}

}  // namespace fragkit::sim
