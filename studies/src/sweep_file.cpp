#include "fragkit/studies/sweep_file.hpp"

#include <fmt/format.h>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"

namespace fragkit::sim {

namespace {

template <class T, class F>
std::vector<T> column(const std::vector<ImpactRecord>& impacts, F get) {
  std::vector<T> out;
  out.reserve(impacts.size());
  for (const auto& r : impacts) out.push_back(static_cast<T>(get(r)));
  return out;
}

}  // namespace

FragmentTable SweepFile::fragments_relative_to_impact() const {
  FragmentTable t = fragments;
  for (std::size_t i = 0; i < t.size(); ++i)
    t.mass_rel[i] = t.mass[i] / m0[static_cast<std::size_t>(t.sample[i])];
  return t;
}

SweepAggregates aggregate_sweep(const FragmentTable& rel, const std::vector<double>& velocity,
                                int bootstrap, std::uint64_t seed) {
  SweepAggregates a;
  a.by_velocity = average_by_velocity(rel, velocity);
  a.critical = critical_velocity(rel, velocity, bootstrap, seed);
  return a;
}

void write_sweep_file(const std::filesystem::path& path, const SweepResult& result,
                      const SweepParams& params, const std::string& scene_text, int bootstrap) {
  const auto& im = result.impacts;
  if (!result.complete || im.empty())
    throw Error::output("fragsim sweep", path,
                        "the sweep is incomplete (only this rank's share, or no impacts)");
  for (std::size_t i = 0; i < im.size(); ++i)
    if (im[i].task.id != static_cast<std::int64_t>(i))
      throw Error::output("fragsim sweep", path,
                          fmt::format("the sweep is incomplete (impact {} missing)", i));
  auto table = merge_fragments(im, scene_text);
  auto velocity = column<double>(im, [](const ImpactRecord& r) { return r.task.velocity; });
  auto m0 = column<double>(im, [](const ImpactRecord& r) { return r.fragments.m0; });
  auto rel = table;
  for (std::size_t i = 0; i < rel.size(); ++i)
    rel.mass_rel[i] = rel.mass[i] / m0[static_cast<std::size_t>(rel.sample[i])];
  const auto agg = aggregate_sweep(rel, velocity, bootstrap, params.base_seed);

  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    write_table_group(table, w);
    w.write("impacts/velocity", velocity);
    w.write("impacts/realization",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.task.realization; }));
    w.write("impacts/seed",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.task.seed; }));
    w.write("impacts/steps",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.steps; }));
    w.write("impacts/wall_time",
            column<double>(im, [](const ImpactRecord& r) { return r.wall_time; }));
    w.write("impacts/stop_reason",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.stop_reason; }));
    w.write("impacts/energy_error",
            column<double>(im, [](const ImpactRecord& r) { return r.energy_error; }));
    w.write("impacts/m0", m0);
    w.write("impacts/particles",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.particles; }));
    w.write("impacts/broken",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.broken; }));
    w.write("impacts/healed",
            column<std::int64_t>(im, [](const ImpactRecord& r) { return r.healed; }));
    w.attribute(
        "/impacts", "units",
        std::string("velocity: m/s; wall_time: s; m0: kg; stop_reason: 0 quiet, 1 max_time; "
                    "energy_error: relative"));
    const auto& bv = agg.by_velocity;
    auto acol = [&](auto get) {
      std::vector<double> v;
      for (const auto& a : bv) v.push_back(get(a));
      return v;
    };
    w.write("aggregates/velocity", acol([](const VelocityAverage& a) { return a.velocity; }));
    std::vector<std::int64_t> k;
    for (const auto& a : bv) k.push_back(a.realizations);
    w.write("aggregates/realizations", k);
    w.write("aggregates/m_max_mean", acol([](const VelocityAverage& a) { return a.m_max_mean; }));
    w.write("aggregates/m_max_err", acol([](const VelocityAverage& a) { return a.m_max_err; }));
    w.write("aggregates/m_2nd_mean", acol([](const VelocityAverage& a) { return a.m_2nd_mean; }));
    w.write("aggregates/m_2nd_err", acol([](const VelocityAverage& a) { return a.m_2nd_err; }));
    w.attribute("/aggregates", "v_c", agg.critical.v_c);
    w.attribute("/aggregates", "v_c_err", agg.critical.v_c_err);
    w.attribute("/aggregates", "v_c_at_edge", static_cast<std::int64_t>(agg.critical.at_edge));
    w.attribute("/aggregates", "bootstrap", static_cast<std::int64_t>(agg.critical.bootstrap));
    w.attribute(
        "/aggregates", "units",
        std::string("velocity, v_c, v_c_err: m/s; m_*: mass of the impact's largest (2nd largest) "
                    "fragment / its sphere mass, mean and standard error over realizations"));
    w.write_string("scene", scene_text);
    w.attribute("/", "program", std::string("fragsim sweep"));
    w.attribute("/", "realizations", static_cast<std::int64_t>(params.realizations));
    w.attribute("/", "vary", std::string(to_string(params.vary)));
    w.attribute("/", "base_seed", static_cast<std::int64_t>(params.base_seed));
    w.attribute("/", "impact_threads", static_cast<std::int64_t>(params.impact_threads));
    w.close();
  }
  out.commit();
}

SweepFile read_sweep_file(const std::filesystem::path& path) {
  H5Reader in(path);
  SweepFile f;
  for (const char* ds : {"impacts/velocity", "impacts/m0", "scene"})
    if (!in.has(ds))
      throw Error::bad_file(
          "fragsim analyze", path,
          fmt::format("no dataset /{} (not a sweep file written by fragsim sweep?)", ds));
  f.fragments = read_table_group(in);
  f.velocity = in.read_doubles("impacts/velocity");
  f.m0 = in.read_doubles("impacts/m0");
  auto ints = [&](const char* ds) {
    return in.has(ds) ? in.read_ints(ds) : std::vector<std::int64_t>{};
  };
  auto doubles = [&](const char* ds) {
    return in.has(ds) ? in.read_doubles(ds) : std::vector<double>{};
  };
  f.realization = ints("impacts/realization");
  f.seed = ints("impacts/seed");
  f.steps = ints("impacts/steps");
  f.wall_time = doubles("impacts/wall_time");
  f.stop_reason = ints("impacts/stop_reason");
  f.energy_error = doubles("impacts/energy_error");
  f.particles = ints("impacts/particles");
  f.broken = ints("impacts/broken");
  f.healed = ints("impacts/healed");
  f.scene_text = in.read_string("scene");
  f.realizations = in.attribute_int("/", "realizations").value_or(0);
  f.vary = in.attribute_string("/", "vary").value_or("");
  std::int64_t max_id = -1;
  for (auto s : f.fragments.sample) max_id = std::max(max_id, s);
  const auto n = static_cast<std::size_t>(max_id + 1);
  if (f.velocity.size() < n || f.m0.size() != f.velocity.size())
    throw Error::bad_file(
        "fragsim analyze", path,
        fmt::format("/impacts/velocity has {} and /impacts/m0 {} entries, but /fragments/sample "
                    "has ids up to {}",
                    f.velocity.size(), f.m0.size(), max_id));
  for (std::size_t i = 0; i < f.m0.size(); ++i)
    if (!(f.m0[i] > 0))
      throw Error::bad_file("fragsim analyze", path,
                            fmt::format("/impacts/m0[{}] = {}: expected > 0", i, f.m0[i]));
  if (in.has("aggregates/velocity")) {
    auto v = in.read_doubles("aggregates/velocity");
    auto k = in.read_ints("aggregates/realizations");
    auto a = in.read_doubles("aggregates/m_max_mean"), ae = in.read_doubles("aggregates/m_max_err");
    auto b = in.read_doubles("aggregates/m_2nd_mean"), be = in.read_doubles("aggregates/m_2nd_err");
    for (std::size_t i = 0; i < v.size(); ++i)
      f.aggregates.push_back(
          {v[i], static_cast<int>(k.at(i)), a.at(i), ae.at(i), b.at(i), be.at(i)});
    f.critical.v_c = in.attribute_double("/aggregates", "v_c").value_or(0);
    f.critical.v_c_err = in.attribute_double("/aggregates", "v_c_err").value_or(0);
    f.critical.at_edge = in.attribute_int("/aggregates", "v_c_at_edge").value_or(0) != 0;
    f.critical.bootstrap =
        static_cast<int>(in.attribute_int("/aggregates", "bootstrap").value_or(0));
  }
  return f;
}

std::filesystem::path part_path(const std::filesystem::path& dir, const ImpactTask& task) {
  return dir / (task.name + ".h5");
}

void write_part_file(const std::filesystem::path& path, const ImpactRecord& r,
                     const SweepParams& params, const std::string& scene_text) {
  AtomicOutput out(path);
  {
    H5Writer w(out.temp_path());
    write_table_group(r.fragments, w);
    w.group("impact");
    w.attribute("/impact", "id", r.task.id);
    w.attribute("/impact", "velocity", r.task.velocity);
    w.attribute("/impact", "realization", static_cast<std::int64_t>(r.task.realization));
    w.attribute("/impact", "seed", static_cast<std::int64_t>(r.task.seed));
    w.attribute("/impact", "vary", std::string(to_string(params.vary)));
    w.attribute("/impact", "impact_threads", static_cast<std::int64_t>(params.impact_threads));
    w.attribute("/impact", "steps", r.steps);
    w.attribute("/impact", "wall_time", r.wall_time);
    w.attribute("/impact", "stop_reason", static_cast<std::int64_t>(r.stop_reason));
    w.attribute("/impact", "energy_error", r.energy_error);
    w.attribute("/impact", "particles", r.particles);
    w.attribute("/impact", "broken", r.broken);
    w.attribute("/impact", "healed", r.healed);
    w.write_string("scene", scene_text);
    w.close();
  }
  out.commit();
}

ImpactRecord read_part_file(const std::filesystem::path& path, const ImpactTask& task,
                            const SweepParams& params, const std::string& scene_text) {
  H5Reader in(path);
  auto need_d = [&](const char* name) {
    auto v = in.attribute_double("/impact", name);
    if (!v)
      throw Error::bad_file("fragsim sweep", path,
                            fmt::format("part file lacks attribute /impact@{}", name));
    return *v;
  };
  auto need_i = [&](const char* name) {
    auto v = in.attribute_int("/impact", name);
    if (!v)
      throw Error::bad_file("fragsim sweep", path,
                            fmt::format("part file lacks attribute /impact@{}", name));
    return *v;
  };
  auto stale = [&](const std::string& what) {
    return Error::bad_file(
        "fragsim sweep", path,
        fmt::format("part file of a different sweep ({}); delete it or choose another parts "
                    "folder",
                    what));
  };
  if (!in.has("scene") || in.read_string("scene") != scene_text) throw stale("scene text differs");
  if (need_d("velocity") != task.velocity)
    throw stale(fmt::format("velocity {} != {}", need_d("velocity"), task.velocity));
  if (static_cast<std::uint64_t>(need_i("seed")) != task.seed)
    throw stale(fmt::format("seed {} != {}", need_i("seed"), task.seed));
  if (in.attribute_string("/impact", "vary").value_or("") != to_string(params.vary))
    throw stale(fmt::format("vary {} != {}", in.attribute_string("/impact", "vary").value_or(""),
                            to_string(params.vary)));
  if (need_i("impact_threads") != params.impact_threads)
    throw stale(
        fmt::format("impact_threads {} != {}", need_i("impact_threads"), params.impact_threads));
  ImpactRecord r;
  r.task = task;
  r.fragments = read_table_group(in);
  r.steps = need_i("steps");
  r.wall_time = need_d("wall_time");
  r.stop_reason = static_cast<std::int8_t>(need_i("stop_reason"));
  r.energy_error = need_d("energy_error");
  r.particles = need_i("particles");
  r.broken = need_i("broken");
  r.healed = need_i("healed");
  r.resumed = true;
  return r;
}

}  // namespace fragkit::sim
