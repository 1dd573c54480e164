// Work-precision study of one impact: the runs (dt axis, noise floor, N axis, realizations)
// and their errors. The F(m) fits use the fit module's pipeline (as series_fits.cpp does).
// Errors and output files: precision_output.cpp.
#include "fragkit/studies/precision.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "fragkit/error.hpp"
#include "fragkit/fit/pipeline.hpp"
#include "fragkit/sim/packer.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/largest_fragments.hpp"
#include "fragkit/studies/sweep.hpp"

namespace fragkit::sim {

namespace {

constexpr const char* kOwner = "PrecisionParams";

std::vector<std::string> split_list(const std::string& spec) {
  std::vector<std::string> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    out.push_back(b == std::string::npos ? std::string() : item.substr(b, e - b + 1));
  }
  if (!spec.empty() && spec.back() == ',') out.emplace_back();
  return out;
}

double parse_number(const std::string& item, const std::string& spec, const std::string& option) {
  char* end = nullptr;
  const double v = std::strtod(item.c_str(), &end);
  if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v))
    throw Error::parameter("fragsim precision", option, spec,
                           fmt::format("a comma list of numbers ('{}' is not a number)", item));
  return v;
}

double nan() { return std::nan(""); }

}  // namespace

const char* to_string(Integrator i) { return i == Integrator::gear5 ? "gear5" : "velocity_verlet"; }

std::vector<double> parse_safety_list(const std::string& spec, const std::string& option) {
  if (spec == "none") return {};
  std::vector<double> out;
  for (const auto& item : split_list(spec)) {
    const double v = parse_number(item, spec, option);
    if (!(v > 0 && v <= 1))
      throw Error::parameter("fragsim precision", option, spec,
                             fmt::format("safety factors in (0, 1] ({} is not)", item));
    out.push_back(v);
  }
  if (out.empty())
    throw Error::parameter("fragsim precision", option, spec,
                           "a comma list of safety factors or 'none'");
  return out;
}

std::vector<Integrator> parse_integrator_list(const std::string& spec, const std::string& option) {
  if (spec == "none") return {};
  std::vector<Integrator> out;
  for (const auto& item : split_list(spec)) {
    if (item == "velocity_verlet")
      out.push_back(Integrator::velocity_verlet);
    else if (item == "gear5")
      out.push_back(Integrator::gear5);
    else
      throw Error::parameter(
          "fragsim precision", option, spec,
          fmt::format("a comma list of velocity_verlet, gear5 or 'none' ('{}' is neither)", item));
  }
  if (out.empty())
    throw Error::parameter("fragsim precision", option, spec,
                           "a comma list of integrators or 'none'");
  return out;
}

std::vector<std::int64_t> parse_particle_list(const std::string& spec, const std::string& option) {
  if (spec == "none") return {};
  std::vector<std::int64_t> out;
  for (const auto& item : split_list(spec)) {
    const double v = parse_number(item, spec, option);
    if (!(v >= 2 && v <= 1e8 && v == std::floor(v)))
      throw Error::parameter("fragsim precision", option, spec,
                             fmt::format("whole particle counts in [2, 1e8] ({} is not)", item));
    out.push_back(static_cast<std::int64_t>(v));
  }
  if (out.empty())
    throw Error::parameter("fragsim precision", option, spec,
                           "a comma list of particle counts or 'none'");
  return out;
}

void PrecisionParams::validate() const {
  auto join = [](const auto& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + fmt::format("{}", x);
    return s;
  };
  for (double s : safety)
    if (!(s > 0 && s <= 1))
      throw Error::parameter(kOwner, "safety", join(safety), "every safety factor in (0, 1]");
  if (std::set<double>(safety.begin(), safety.end()).size() != safety.size())
    throw Error::parameter(kOwner, "safety", join(safety), "no safety factor repeated");
  if (std::set<Integrator>(integrators.begin(), integrators.end()).size() != integrators.size())
    throw Error::parameter(kOwner, "integrators", std::to_string(integrators.size()) + " entries",
                           "no integrator repeated");
  const bool dt_axis = !safety.empty() && !integrators.empty();
  if (!safety.empty() != !integrators.empty())
    throw Error::parameter(
        kOwner, safety.empty() ? "safety" : "integrators", "none",
        "both safety and integrators given, or both off (the dt axis needs both)");
  if (dt_axis && (noise_seeds < 2 || noise_seeds > 100))
    throw Error::parameter(kOwner, "noise_seeds", std::to_string(noise_seeds),
                           "2 <= noise_seeds <= 100 (a spread needs two seeds)");
  for (auto n : particles)
    if (n < 2 || n > 100000000)
      throw Error::parameter(kOwner, "particles", join(particles),
                             "every particle count in [2, 1e8]");
  if (std::set<std::int64_t>(particles.begin(), particles.end()).size() != particles.size())
    throw Error::parameter(kOwner, "particles", join(particles), "no particle count repeated");
  if (realizations < 0 || realizations == 1 || realizations > 10000)
    throw Error::parameter(kOwner, "realizations", std::to_string(realizations),
                           "0 (off) or 2 <= realizations <= 10000");
  if (!(chaos_perturbation > 0 && chaos_perturbation <= 0.01))
    throw Error::parameter(kOwner, "chaos_perturbation", chaos_perturbation,
                           "0 < chaos_perturbation <= 0.01");
  if (fit_bootstrap < 0)
    throw Error::parameter(kOwner, "fit_bootstrap", std::to_string(fit_bootstrap),
                           "fit_bootstrap >= 0");
  if (!dt_axis && particles.empty() && realizations == 0)
    throw Error::parameter(
        kOwner, "axes", "none",
        "at least one axis on (safety + integrators, particles or realizations)");
}

TauFit fit_tau(const std::vector<double>& mass_rel, double detection_limit_rel, int bootstrap,
               const std::string& name) {
  fit::disable_gsl_abort();
  // The options of series_fits.cpp (fragsim analyze), i.e. fragfit fit's defaults with the
  // table's detection limit.
  fit::FitOptions o;
  o.bootstrap = static_cast<std::size_t>(bootstrap);
  o.detection_limit = detection_limit_rel;
  o.validate();
  TauFit t;
  t.tau = t.tau_err = nan();
  if (mass_rel.empty()) {
    t.verdict = "no fragments";
    return t;
  }
  const auto d = fit::fit_dataset(mass_rel, name, o);
  t.verdict = d.verdict;
  if (const auto* c = d.chosen_fit()) {
    t.model = fit::to_string(c->model);
    t.tau = c->tau;
    t.tau_err = c->tau_err;
    t.n_tail = c->n_tail;
  }
  return t;
}

PrecisionRunner default_precision_runner() {
  // Packings are kept for the whole study: the dt axis and the noise floor reuse them.
  auto cache = std::make_shared<std::map<std::string, std::pair<Packing, double>>>();
  return [cache](const Scene& s) {
    const SampleParams& sp = s.sample;
    const std::string key = fmt::format(
        "{}|{}|{:.17g}|{:.17g}|{:.17g}|{}|{:.17g}|{}|{}|{:.17g}|{}|{:.17g}|{:.17g}", sp.seed,
        sp.target_particles, sp.sphere_diameter, sp.size_spread, sp.density, sp.packing_file,
        sp.packing_length_unit, sp.bond_file, sp.cache_dir, sp.bond_length_factor,
        static_cast<int>(sp.bonding), sp.touching_gap, sp.packer_start_fraction);
    auto it = cache->find(key);
    if (it == cache->end()) {
      PackReport rep;
      const auto t0 = std::chrono::steady_clock::now();
      Packing p = load_sample(sp, &rep, s.integration.threads);
      const double secs =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      it = cache->emplace(key, std::make_pair(std::move(p), secs)).first;
    }
    RunnerResult r;
    r.result = run_impact(s, it->second.first, nullptr);
    r.pack_time_s = it->second.second;
    return r;
  };
}

namespace {

// A scene with only the outputs the study needs; its TOML text keys the run cache.
Scene study_scene(Scene s) {
  s.output.progress = false;
  s.output.time_series = false;
  s.output.bond_log = false;
  s.output.final_state = false;
  s.output.snapshots = false;
  return s;
}

PrecisionRun record(const Scene& s, const RunnerResult& rr, int bootstrap) {
  PrecisionRun r;
  r.integrator = to_string(s.integration.integrator);
  r.safety = s.integration.safety;
  r.seed = s.sample.seed;
  r.velocity = s.impact.velocity;
  const RunSummary& m = rr.result.summary;
  r.threads = m.threads;
  r.particles = m.particles;
  r.time_step_s = m.time_step;
  r.simulated_time_s = m.simulated_time;
  r.steps = m.steps;
  r.stop_reason = to_string(m.stop_reason);
  r.wall_time_s = m.wall_time;
  r.pack_time_s = rr.pack_time_s;
  r.energy_error = m.energy_error;
  const auto& t = rr.result.fragments;
  r.fragments = static_cast<std::int64_t>(t.size());
  const auto pairs = largest_per_sample(t);
  if (!pairs.empty()) {
    r.m_max_rel = pairs[0].m_max;
    r.m_2nd_rel = pairs[0].m_2nd;
  }
  r.mass_rel = t.mass_rel;
  r.detection_limit_rel = t.detection_limit_rel();
  r.tau = fit_tau(t.mass_rel, t.detection_limit_rel(), bootstrap,
                  fmt::format("{}_s{}_N{}_seed{}", r.integrator, r.safety, r.particles, r.seed));
  return r;
}

struct Study {
  const PrecisionParams& p;
  const PrecisionRunner& runner;
  const PrecisionProgress& progress;
  std::map<std::string, PrecisionRun> done;
  int count = 0, total = 0;

  PrecisionRun run(const std::string& axis, const Scene& scene) {
    // the base scene is validated by the caller, the axes by params
    const Scene s = study_scene(scene);
    const std::string key = scene_to_toml(s, false);
    PrecisionRun r;
    if (auto it = done.find(key); it != done.end()) {
      r = it->second;
      r.reused = true;
    } else {
      try {
        r = record(s, runner(s), p.fit_bootstrap);
      } catch (const Error& e) {
        if (e.kind() != Error::Kind::numerical) throw;
        // The blow-up guard stopped the run: that is this dt's result.
        r = PrecisionRun{};
        r.integrator = to_string(s.integration.integrator);
        r.safety = s.integration.safety;
        r.seed = s.sample.seed;
        r.threads = s.integration.threads;
        r.velocity = s.impact.velocity;
        r.particles = s.sample.target_particles;
        r.stop_reason = "blow-up";
        r.error = e.what();
        r.tau.tau = r.tau.tau_err = nan();
        r.tau.verdict = "run failed";
      }
      done.emplace(key, r);
    }
    ++count;
    if (progress) progress(axis, r, count, total);
    return r;
  }
};

}  // namespace

PrecisionStudy run_precision_study(const Scene& scene, const PrecisionParams& p,
                                   const PrecisionRunner& runner,
                                   const PrecisionProgress& progress) {
  p.validate();
  const auto t0 = std::chrono::steady_clock::now();
  PrecisionStudy out;
  out.velocity = scene.impact.velocity;
  out.base_integrator = to_string(scene.integration.integrator);
  out.base_safety = scene.integration.safety;
  Study st{p, runner, progress, {}, 0, 0};
  const bool dt_axis = !p.safety.empty();
  st.total = static_cast<int>(p.safety.size() * p.integrators.size() +
                              (dt_axis ? p.noise_seeds + p.chaos_probe : 0) + p.particles.size() +
                              static_cast<std::size_t>(p.realizations));

  if (dt_axis) {
    for (Integrator integ : p.integrators)
      for (double s : p.safety) {
        Scene sc = scene;
        sc.integration.integrator = integ;
        sc.integration.safety = s;
        sc.integration.time_step.reset();  // the axis is the automatic step's safety factor
        out.dt_runs.push_back(st.run("dt", sc));
      }
    const bool has_verlet =
        std::count(p.integrators.begin(), p.integrators.end(), Integrator::velocity_verlet) > 0;
    const Integrator ref = has_verlet ? Integrator::velocity_verlet : p.integrators.front();
    out.reference_integrator = to_string(ref);
    out.reference_safety = *std::min_element(p.safety.begin(), p.safety.end());
    for (int k = 0; k < p.noise_seeds; ++k) {
      Scene sc = scene;
      sc.integration.integrator = ref;
      sc.integration.safety = out.reference_safety;
      sc.integration.time_step.reset();
      sc.sample.seed = scene.sample.seed + static_cast<std::uint64_t>(k);
      out.noise_runs.push_back(st.run("noise", sc));
    }
    if (p.chaos_probe) {
      Scene sc = scene;
      sc.integration.integrator = ref;
      sc.integration.safety = out.reference_safety;
      sc.integration.time_step.reset();
      sc.impact.velocity = scene.impact.velocity * (1 + p.chaos_perturbation);
      out.chaos_runs.push_back(st.run("chaos", sc));
    }
  }
  for (auto n : p.particles) {
    Scene sc = scene;
    sc.sample.target_particles = n;
    out.n_runs.push_back(st.run("N", sc));
  }
  if (p.realizations > 0) {
    // The impacts `fragsim sweep -v <v0> -k K` runs (packing seeds base + r), at the scene's
    // thread count.
    SweepParams sp;
    sp.velocities = {scene.impact.velocity};
    sp.realizations = p.realizations;
    sp.vary = RealizationSeed::packing;
    sp.base_seed = scene.sample.seed;
    double cumulative = 0, limit = 0;
    std::vector<double> pooled;
    int k = 0;
    for (const auto& task : plan_sweep(sp)) {
      Scene sc = impact_scene(scene, sp, task);
      sc.integration.threads = scene.integration.threads;
      PrecisionRun r = st.run("realizations", sc);
      if (!r.error.empty())
        throw Error::numerical("fragsim precision",
                               fmt::format("realization {} failed: {}", task.name, r.error));
      cumulative += r.wall_time_s + r.pack_time_s;
      pooled.insert(pooled.end(), r.mass_rel.begin(), r.mass_rel.end());
      // masses are relative to each impact's own M0; no xmin below the smallest
      // one-particle mass of the impacts pooled
      limit = k == 0 ? r.detection_limit_rel : std::min(limit, r.detection_limit_rel);
      RealizationRow row;
      row.k = ++k;
      row.cumulative_wall_time_s = cumulative;
      row.fragments = static_cast<std::int64_t>(pooled.size());
      row.pooled = fit_tau(pooled, limit, p.fit_bootstrap, fmt::format("first_{}_realizations", k));
      row.single = r.tau;
      out.realizations.push_back(row);
      out.realization_runs.push_back(std::move(r));
    }
  }
  out.total_wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace fragkit::sim
