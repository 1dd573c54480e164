#include "fragkit/studies/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "fragkit/error.hpp"
#include "fragkit/sim/io/snapshot_xdmf.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/studies/sweep_file.hpp"

namespace fragkit::sim {

namespace {

constexpr const char* kOwner = "SweepParams";

double parse_number(const std::string& token, const std::string& spec) {
  std::string t = token;
  t.erase(0, t.find_first_not_of(" \t"));
  t.erase(t.find_last_not_of(" \t") + 1);
  double v = 0;
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || p != t.data() + t.size())
    throw Error::parameter(
        kOwner, "velocities", spec,
        fmt::format("a comma list of speeds or FROM:TO:STEP in m/s ('{}' is not a number)", t));
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    auto pos = s.find(sep, start);
    out.push_back(s.substr(start, pos - start));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return out;
}

}  // namespace

std::vector<double> parse_velocities(const std::string& spec) {
  constexpr std::size_t kMaxValues = 100000;
  std::vector<double> v;
  if (spec.find(':') != std::string::npos) {
    auto parts = split(spec, ':');
    if (parts.size() != 3)
      throw Error::parameter(kOwner, "velocities", spec, "a range has the form FROM:TO:STEP");
    const double from = parse_number(parts[0], spec), to = parse_number(parts[1], spec),
                 step = parse_number(parts[2], spec);
    if (!(step > 0) || !std::isfinite(step))
      throw Error::parameter(kOwner, "velocities", spec, "STEP > 0 in FROM:TO:STEP");
    if (!(to >= from))
      throw Error::parameter(kOwner, "velocities", spec, "TO >= FROM in FROM:TO:STEP");
    const double count = std::floor((to - from) / step + 1e-9) + 1;
    if (count > static_cast<double>(kMaxValues))
      throw Error::parameter(kOwner, "velocities", spec, "at most 100000 velocities");
    // from + i*step, not repeated addition, so that 50:100:0.1 has no drift
    for (std::size_t i = 0; i < static_cast<std::size_t>(count); ++i)
      v.push_back(from + static_cast<double>(i) * step);
  } else {
    for (auto& tok : split(spec, ',')) v.push_back(parse_number(tok, spec));
    if (v.size() > kMaxValues)
      throw Error::parameter(kOwner, "velocities", spec, "at most 100000 velocities");
  }
  for (double x : v)
    if (!(x > 0) || !std::isfinite(x))
      throw Error::parameter(kOwner, "velocities", spec,
                             fmt::format("every velocity finite and > 0 (found {})", x));
  std::sort(v.begin(), v.end());
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i] == v[i - 1])
      throw Error::parameter(kOwner, "velocities", spec,
                             fmt::format("distinct velocities ({} repeats)", v[i]));
  return v;
}

const char* to_string(RealizationSeed v) {
  return v == RealizationSeed::packing ? "packing" : "disorder";
}

RealizationSeed realization_seed_from_string(const std::string& s) {
  if (s == "packing") return RealizationSeed::packing;
  if (s == "disorder") return RealizationSeed::disorder;
  throw Error::parameter(kOwner, "vary", s, "one of packing, disorder");
}

void SweepParams::validate(const Scene& scene) const {
  if (velocities.empty())
    throw Error::parameter(kOwner, "velocities", "(none)", "at least one velocity");
  for (std::size_t i = 0; i < velocities.size(); ++i) {
    if (!(velocities[i] > 0) || !std::isfinite(velocities[i]))
      throw Error::parameter(kOwner, "velocities", velocities[i],
                             "every velocity finite and > 0 [m/s]");
    if (i > 0 && !(velocities[i] > velocities[i - 1]))
      throw Error::parameter(kOwner, "velocities", velocities[i], "ascending and distinct");
  }
  if (realizations < 1)
    throw Error::parameter(kOwner, "realizations", std::to_string(realizations),
                           "realizations >= 1");
  if (jobs < 0)
    throw Error::parameter(kOwner, "jobs", std::to_string(jobs), "jobs >= 0 (0 = all cores)");
  if (impact_threads < 1)
    throw Error::parameter(kOwner, "impact_threads", std::to_string(impact_threads),
                           "impact_threads >= 1");
  if (vary == RealizationSeed::disorder && !(scene.breaking.weibull_shape > 0))
    throw Error::parameter(
        kOwner, "vary", "disorder",
        "breaking.weibull_shape > 0 (without threshold disorder all realizations are identical)");
  if (vary == RealizationSeed::packing && realizations > 1 && !scene.sample.packing_file.empty())
    throw Error::parameter(
        kOwner, "vary", "packing",
        fmt::format("no sample.packing_file ('{}' gives the same packing for every seed; "
                    "use vary = disorder)",
                    scene.sample.packing_file));
}

std::string impact_name(double velocity, int realization) {
  std::string v;
  if (velocity == std::round(velocity) && velocity < 1e15) {
    v = fmt::format("{:03d}", static_cast<long long>(velocity));
  } else {
    v = fmt::format("{}", velocity);  // shortest round-trip form
    auto dot = v.find('.');
    if (dot != std::string::npos && dot < 3) v.insert(0, 3 - dot, '0');
    std::replace(v.begin(), v.end(), '.', 'p');
  }
  return fmt::format("v{}_r{:02d}", v, realization);
}

std::vector<ImpactTask> plan_sweep(const SweepParams& p) {
  std::vector<ImpactTask> tasks;
  for (std::size_t iv = 0; iv < p.velocities.size(); ++iv)
    for (int r = 0; r < p.realizations; ++r) {
      ImpactTask t;
      t.id = static_cast<std::int64_t>(tasks.size());
      t.velocity = p.velocities[iv];
      t.realization = r;
      t.seed = p.base_seed + static_cast<std::uint64_t>(r);
      t.name = impact_name(t.velocity, r);
      tasks.push_back(t);
    }
  return tasks;
}

Scene impact_scene(const Scene& base, const SweepParams& p, const ImpactTask& t) {
  Scene s = base;
  s.impact.velocity = t.velocity;
  if (p.vary == RealizationSeed::packing)
    s.sample.seed = t.seed;
  else
    s.breaking.disorder_seed = t.seed;
  s.integration.threads = p.impact_threads;
  s.output.progress = false;
  s.output.time_series = false;
  s.output.bond_log = false;
  s.output.snapshots = false;
  s.output.final_state = p.keep_final_state || !p.final_state_dir.empty();
  return s;
}

ImpactFunction default_impact_function() {
  return [](const Scene& s, const Packing& p) { return run_impact(s, p, nullptr); };
}

PackingFunction default_packing_function() {
  return [](const SampleParams& s, int threads) { return load_sample(s, nullptr, threads); };
}

namespace detail {

std::vector<std::size_t> execution_order(const SweepParams& p) {
  std::vector<std::size_t> order;
  const auto K = static_cast<std::size_t>(p.realizations);
  for (std::size_t r = 0; r < K; ++r)
    for (std::size_t iv = 0; iv < p.velocities.size(); ++iv) order.push_back(iv * K + r);
  return order;
}

namespace {

// All HDF5 calls of a sweep go through this lock: Debian's libhdf5 is not thread-safe.
std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

ImpactRecord make_record(const ImpactTask& task, RunResult&& run) {
  ImpactRecord rec;
  rec.task = task;
  rec.steps = run.summary.steps;
  rec.wall_time = run.summary.wall_time;
  rec.stop_reason = static_cast<std::int8_t>(run.summary.stop_reason);
  rec.energy_error = run.summary.energy_error;
  rec.particles = run.summary.particles;
  rec.broken = run.summary.broken;
  rec.healed = run.summary.healed;
  rec.fragments = std::move(run.fragments);
  std::fill(rec.fragments.sample.begin(), rec.fragments.sample.end(), 0);
  rec.fragments.sample_names = {task.name};
  rec.final_state = std::move(run.final_state);
  return rec;
}

// Packings by seed, built once (one at a time, with all threads) and dropped after the
// last impact that needs them.
class PackingCache {
 public:
  PackingCache(const PackingFunction& f, int threads) : build_(f), threads_(threads) {}
  void expect(std::uint64_t key) { ++remaining_[key]; }
  std::shared_ptr<const Packing> get(std::uint64_t key, const SampleParams& sample) {
    std::shared_future<std::shared_ptr<const Packing>> fut;
    std::promise<std::shared_ptr<const Packing>> promise;
    bool builder = false;
    {
      std::lock_guard lock(mutex_);
      auto it = slots_.find(key);
      if (it == slots_.end()) {
        fut = promise.get_future().share();
        slots_[key] = fut;
        builder = true;
      } else {
        fut = it->second;
      }
    }
    if (builder) {
      try {
        std::lock_guard build_lock(build_mutex_);
        std::lock_guard h5(hdf5_mutex());  // the packer may read or write its cache file
        promise.set_value(std::make_shared<const Packing>(build_(sample, threads_)));
      } catch (...) {
        promise.set_exception(std::current_exception());
      }
    }
    return fut.get();
  }
  void release(std::uint64_t key) {
    std::lock_guard lock(mutex_);
    if (--remaining_[key] == 0) slots_.erase(key);
  }

 private:
  const PackingFunction& build_;
  int threads_;
  std::mutex mutex_, build_mutex_;
  std::map<std::uint64_t, std::shared_future<std::shared_ptr<const Packing>>> slots_;
  std::map<std::uint64_t, int> remaining_;
};

// The error of impact `task` named (impact, v0, seed; where the finished ones are kept), of
// the kind of a fragkit::Error.
Error impact_error(const std::exception& e, const ImpactTask& task, const SweepParams& params) {
  const auto* fe = dynamic_cast<const Error*>(&e);
  return Error(
      fe ? fe->kind() : Error::Kind::numerical,
      fmt::format(
          "impact {} (v0 = {} m/s, seed {}): {}{}", task.name, task.velocity, task.seed, e.what(),
          params.parts_dir.empty()
              ? ""
              : fmt::format(" [finished impacts are kept in {}]", params.parts_dir.string())));
}

// Resume: reads the finished impacts of this share (ids) from the part files into result and
// have; returns the ids still to run.
std::vector<std::size_t> resume_parts(const std::vector<ImpactTask>& plan,
                                      const SweepParams& params, const std::string& scene_text,
                                      const std::vector<std::size_t>& ids, SweepResult& result,
                                      std::vector<char>& have) {
  if (params.parts_dir.empty()) return ids;
  std::vector<std::size_t> todo;
  std::lock_guard h5(hdf5_mutex());
  for (auto id : ids) {
    auto path = part_path(params.parts_dir, plan[id]);
    if (std::filesystem::exists(path)) {
      result.impacts[id] = read_part_file(path, plan[id], params, scene_text);
      have[id] = 1;
      ++result.resumed;
    } else {
      todo.push_back(id);
    }
  }
  return todo;
}

}  // namespace

SweepResult run_sweep_subset(const Scene& scene, const std::string& scene_text,
                             const SweepParams& params, const std::vector<std::size_t>& ids,
                             const ImpactFunction& impact, const PackingFunction& packing,
                             const ProgressFunction& progress) {
  params.validate(scene);
  const auto t0 = std::chrono::steady_clock::now();
  auto seconds_since_start = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const auto plan = plan_sweep(params);
  SweepResult result;
  result.impacts.resize(plan.size());
  std::vector<char> have(plan.size(), 0);

  const std::vector<std::size_t> todo = resume_parts(plan, params, scene_text, ids, result, have);

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  int jobs = params.jobs > 0
                 ? params.jobs
                 : std::max(1, static_cast<int>(cores) / std::max(1, params.impact_threads));
  jobs = std::max(1, std::min<int>(jobs, static_cast<int>(todo.size())));

  auto seed_of = [&](std::size_t id) {
    return params.vary == RealizationSeed::packing ? plan[id].seed : scene.sample.seed;
  };
  PackingCache cache(packing, static_cast<int>(cores));
  for (auto id : todo) cache.expect(seed_of(id));

  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex result_mutex;
  std::exception_ptr first_error;
  SweepProgress prog;
  prog.total = todo.size();
  prog.resumed = result.resumed;

  auto worker = [&] {
    while (!stop) {
      const std::size_t k = next++;
      if (k >= todo.size()) return;
      const std::size_t id = todo[k];
      try {
        const Scene s = impact_scene(scene, params, plan[id]);
        auto pk = cache.get(seed_of(id), s.sample);
        ImpactRecord rec = make_record(plan[id], impact(s, *pk));
        pk.reset();
        cache.release(seed_of(id));
        {
          std::lock_guard h5(hdf5_mutex());
          if (!params.final_state_dir.empty()) {
            write_final_state_xdmf(rec.final_state,
                                   params.final_state_dir / (rec.task.name + ".xdmf"));
            write_final_state_vtp(rec.final_state, params.final_state_dir / rec.task.name);
          }
          if (!params.parts_dir.empty())
            write_part_file(part_path(params.parts_dir, plan[id]), rec, params, scene_text);
        }
        if (!params.keep_final_state) rec.final_state = FinalState{};
        std::lock_guard lock(result_mutex);
        prog.done++;
        prog.last = rec.task.name;
        prog.last_wall_time = rec.wall_time;
        prog.elapsed_seconds = seconds_since_start();
        prog.eta_seconds = prog.elapsed_seconds / static_cast<double>(prog.done) *
                           static_cast<double>(prog.total - prog.done);
        result.impacts[id] = std::move(rec);
        have[id] = 1;
        if (progress) progress(prog);
      } catch (const std::exception& e) {
        const Error named = impact_error(e, plan[id], params);
        std::lock_guard lock(result_mutex);
        if (!first_error) first_error = std::make_exception_ptr(named);
        stop = true;
      }
    }
  };
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (first_error) std::rethrow_exception(first_error);

  result.ran = prog.done;
  result.wall_time = seconds_since_start();
  result.complete = std::all_of(have.begin(), have.end(), [](char c) { return c != 0; });
  if (!result.complete) {
    // keep only this share, in id order
    std::vector<ImpactRecord> share;
    for (std::size_t id = 0; id < plan.size(); ++id)
      if (have[id]) share.push_back(std::move(result.impacts[id]));
    result.impacts = std::move(share);
  }
  return result;
}

}  // namespace detail

SweepResult run_sweep(const Scene& scene, const std::string& scene_text, const SweepParams& params,
                      const ImpactFunction& impact, const PackingFunction& packing,
                      const ProgressFunction& progress) {
  return detail::run_sweep_subset(scene, scene_text, params, detail::execution_order(params),
                                  impact, packing, progress);
}

FragmentTable merge_fragments(const std::vector<ImpactRecord>& impacts,
                              const std::string& scene_text) {
  FragmentTable t;
  t.source = Source::simulation;
  t.program = "fragsim sweep";
  t.configuration = scene_text;
  if (impacts.empty()) return t;
  const bool sim_columns = !impacts.front().fragments.n_particles.empty();
  double m0_sum = 0;
  double detection = 0;
  for (const auto& rec : impacts) {
    const auto& f = rec.fragments;
    if (f.n_particles.empty() == sim_columns)
      throw Error::data(
          "fragsim sweep",
          fmt::format("impact {} {} the simulation columns (n_particles, velocity, phi) unlike "
                      "impact {}",
                      rec.task.name, sim_columns ? "lacks" : "has", impacts.front().task.name));
    if (sim_columns && (f.n_particles.size() != f.size() || f.velocity.size() != f.size() ||
                        f.phi.size() != f.size()))
      throw Error::data("fragsim sweep",
                        fmt::format("impact {}: n_particles, velocity and phi need one entry per "
                                    "fragment ({} fragments, {}, {}, {} entries)",
                                    rec.task.name, f.size(), f.n_particles.size(),
                                    f.velocity.size(), f.phi.size()));
    m0_sum += f.m0;
    if (f.detection_limit > 0 && (detection == 0 || f.detection_limit < detection))
      detection = f.detection_limit;
    t.version = f.version;
  }
  t.m0 = m0_sum / static_cast<double>(impacts.size());
  t.detection_limit = detection;
  t.sample_names.resize(impacts.size());
  for (const auto& rec : impacts) {
    const auto& f = rec.fragments;
    const auto id = rec.task.id;
    if (static_cast<std::size_t>(id) >= t.sample_names.size())
      t.sample_names.resize(static_cast<std::size_t>(id) + 1);
    t.sample_names[static_cast<std::size_t>(id)] = rec.task.name;
    for (std::size_t i = 0; i < f.size(); ++i) {
      t.mass.push_back(f.mass[i]);
      t.mass_rel.push_back(f.mass[i] / t.m0);
      t.sample.push_back(id);
      if (sim_columns) {
        t.n_particles.push_back(f.n_particles[i]);
        t.velocity.push_back(f.velocity[i]);
        t.phi.push_back(f.phi[i]);
      }
    }
  }
  return t;
}

}  // namespace fragkit::sim
