// Work-precision study: Verlet's second order on a real elastic impact of a small bonded
// ball, the study's bookkeeping (one row per setting, repeated scenes run once, errors and
// noise floor exact on a fake runner, blow-ups kept as rows), the 1/sqrt(k) fall of the
// pooled exponent's error, bad options named, outputs atomic.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "../sim/engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/gnuplot.hpp"
#include "fragkit/sim/scene_file.hpp"
#include "fragkit/studies/precision.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {

constexpr double kA = 2.2e-4;  // lattice spacing of the test ball [m]

// A real run on a jittered FCC ball of diameter 4a (about 40 particles, seed = jitter seed).
PrecisionRunner ball_runner(int* calls = nullptr) {
  return [calls](const Scene& s) {
    if (calls) ++*calls;
    RunnerResult r;
    r.result = run_impact(s, test::lattice_ball(4 * kA, kA, 0.48 * kA, 0.05, s.sample.seed, 1e-2));
    return r;
  };
}

// A fake run with exact results: M_max/M0 = 0.3 + 0.5 safety + 0.01 seed (Gear: + 0.001),
// energy error = 1e-3 safety^2, 10 + seed fragments (the largest, then equal small ones),
// wall time 1 / safety (Gear: 0.9 / safety); at a velocity other than 75 m/s (the chaos probe)
// M_max is 0.002 larger.
PrecisionRunner fake_runner(int* calls, double blow_up_safety = -1) {
  return [calls, blow_up_safety](const Scene& s) {
    ++*calls;
    const double safety = s.integration.safety;
    if (safety == blow_up_safety)
      throw fragkit::Error::numerical("run", "blow-up at step 7: particle 3 energy");
    if (safety == 0.9)
      throw fragkit::Error::parameter("IntegrationParams", "safety", 0.9, "fake refusal");
    const bool gear = s.integration.integrator == Integrator::gear5;
    const double m_max = 0.3 + 0.5 * safety + 0.01 * static_cast<double>(s.sample.seed) +
                         (gear ? 0.001 : 0.0) + (s.impact.velocity != 75.0 ? 0.002 : 0.0);
    const int n = 10 + static_cast<int>(s.sample.seed);
    RunnerResult rr;
    auto& t = rr.result.fragments;
    t.m0 = 1.0;
    t.detection_limit = 1e-3;
    for (int i = 0; i < n; ++i) {
      const double m = i == 0 ? m_max : (1.0 - m_max) / (n - 1);
      t.mass.push_back(m);
      t.mass_rel.push_back(m);
      t.sample.push_back(0);
    }
    auto& sum = rr.result.summary;
    sum.particles = s.sample.target_particles;
    sum.threads = s.integration.threads == 0 ? 2 : s.integration.threads;
    sum.steps = static_cast<std::int64_t>(100 / safety);
    sum.time_step = 1e-9 * safety;
    sum.wall_time = (gear ? 0.9 : 1.0) / safety;
    sum.energy_error = 1e-3 * safety * safety;
    rr.pack_time_s = 0.5;
    return rr;
  };
}

std::string read(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

std::size_t data_lines(const fs::path& p) {
  std::ifstream is(p);
  std::string line;
  std::size_t n = 0;
  while (std::getline(is, line)) ++n;
  return n - 1;  // header
}

PrecisionParams only_dt(std::vector<double> safety, std::vector<Integrator> integ) {
  PrecisionParams p;
  p.safety = std::move(safety);
  p.integrators = std::move(integ);
  p.noise_seeds = 2;
  p.particles.clear();
  p.realizations = 0;
  return p;
}

}  // namespace

TEST_CASE(
    "Precision: velocity Verlet's energy error falls ~4x per halved dt in an elastic impact "
    "(second order)",
    "[sim][precision]") {
  // No breaking, no damping: the energy error is the integrator's alone. Fixed end time
  // (no quiet stop), so every dt ends at the same instant after the bounce.
  Scene sc = test::unbreakable_scene();
  sc.impact.velocity = 5.0;
  sc.integration.max_time = 3e-6;
  sc.integration.quiet_steps = 1000000000;
  const PrecisionParams p = only_dt({0.4, 0.2, 0.1}, {Integrator::velocity_verlet});
  const PrecisionStudy st = run_precision_study(sc, p, ball_runner());
  REQUIRE(st.dt_runs.size() == 3);
  for (const auto& r : st.dt_runs) {
    REQUIRE(r.error.empty());
    CHECK(r.fragments == 1);
    std::printf("Verlet safety %.2f dt %.3g s: energy error %.3e\n", r.safety, r.time_step_s,
                r.energy_error);
  }
  const double e4 = std::abs(st.dt_runs[0].energy_error), e2 = std::abs(st.dt_runs[1].energy_error),
               e1 = std::abs(st.dt_runs[2].energy_error);
  // dt halves exactly between rows; a second-order method's error ratio is 2^2 = 4.
  CHECK(st.dt_runs[0].time_step_s == Approx(2 * st.dt_runs[1].time_step_s).epsilon(1e-12));
  CHECK(e4 / e2 == Approx(4.0).margin(0.8));
  CHECK(e2 / e1 == Approx(4.0).margin(0.8));
}

TEST_CASE("Precision: one row per setting, a scene met again is run once and marked reused",
          "[sim][precision]") {
  Scene sc = default_scene();  // velocity Verlet, safety 0.2, N = 2000, seed 1
  PrecisionParams p;
  p.safety = {0.1, 0.2};
  p.integrators = {Integrator::velocity_verlet, Integrator::gear5};
  p.noise_seeds = 3;
  p.particles = {500, 2000};
  p.realizations = 3;
  int calls = 0;
  int reports = 0;
  const PrecisionStudy st =
      run_precision_study(sc, p, fake_runner(&calls),
                          [&](const std::string&, const PrecisionRun&, int done, int total) {
                            ++reports;
                            CHECK(done == reports);
                            CHECK(total == 13);
                          });
  CHECK(st.dt_runs.size() == 4);
  CHECK(st.noise_runs.size() == 3);
  CHECK(st.n_runs.size() == 2);
  CHECK(st.realization_runs.size() == 3);
  CHECK(st.realizations.size() == 3);
  // unique scenes: 4 dt + noise seeds 2, 3 + chaos probe + N = 500 + realization seeds 2, 3 at
  // safety 0.2
  CHECK(calls == 10);
  REQUIRE(st.chaos_runs.size() == 1);
  CHECK(st.noise_runs[0].reused);        // = the dt reference (Verlet 0.1, seed 1)
  CHECK(st.n_runs[1].reused);            // N = 2000 = the dt run Verlet 0.2
  CHECK(st.realization_runs[0].reused);  // seed 1 = the same
  CHECK_FALSE(st.realization_runs[1].reused);
  CHECK(st.reference_integrator == "velocity_verlet");
  CHECK(st.reference_safety == 0.1);
  CHECK(st.realizations[2].cumulative_wall_time_s == Approx(3 * (1 / 0.2 + 0.5)));
  CHECK(st.realizations[2].fragments == 11 + 12 + 13);

  // errors against the reference, exact on the fake: M_max differs by the safety difference
  const PrecisionRun& ref = dt_reference(st);
  const RunErrors e = run_errors(st.dt_runs[1], ref, st.noise_runs, st.chaos_runs);  // Verlet 0.2
  CHECK(e.m_max.error == Approx(0.05));
  CHECK(e.m_max.floor == Approx(0.01));  // seeds 1, 2, 3: M_max steps of 0.01, std 0.01
  CHECK(e.m_max.above_floor);            // 0.05 > 2 x 0.01
  CHECK(e.energy.error == Approx(4e-5));
  CHECK(e.fragments_rel.error == Approx(0.0));
  CHECK(e.fragments_rel.floor == Approx(1.0 / 11.0));
  CHECK_FALSE(e.fragments_rel.above_floor);
  // Gear 0.1: +0.001 only
  const RunErrors g = run_errors(st.dt_runs[2], ref, st.noise_runs, st.chaos_runs);
  CHECK(g.m_max.error == Approx(0.001));
  CHECK_FALSE(g.m_max.above_floor);
  CHECK(g.m_max.chaos == Approx(0.002));  // the perturbed rerun of the reference
  CHECK(g.m_max.error < g.m_max.chaos);   // Gear's 0.001 is below the chaos difference
  CHECK(e.m_max.error > e.m_max.chaos);

  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "precision-rows";
  fs::remove_all(dir);
  write_precision_outputs(st, p, dir, false);
  CHECK(data_lines(dir / "precision_dt.csv") == 4);
  CHECK(data_lines(dir / "precision_noise.csv") == 4);  // 3 seeds + the chaos probe
  CHECK(data_lines(dir / "precision_n.csv") == 2);
  CHECK(data_lines(dir / "precision_realizations.csv") == 3);
  const std::string dt = read(dir / "precision_dt.csv");
  CHECK_THAT(
      dt, Catch::StartsWith("integrator,safety,seed,particles,time_step_s,steps,simulated_time_s"));
  CHECK_THAT(dt, Catch::Contains("wall_time_s"));
  CHECK_THAT(dt, Catch::Contains(
                     ",4e-05,m_max,0,2,75\n"));  // Verlet 0.2: M_max beyond the floor, M_2nd not
  const std::string md = read(dir / "precision.md");
  // Gear 0.1 is the cheapest within the floor (both 0.2 runs are off in M_max)
  CHECK_THAT(md, Catch::Contains("**Recommended: gear5 at safety 0.1**"));
  CHECK_THAT(md, Catch::Contains("Energy error of each integrator at the scene's safety 0.2"));
  CHECK_THAT(
      md,
      Catch::Contains(
          "Chaos probe: the reference rerun with the impact velocity changed by a relative 1e-06 "
          "(v0 = 75.000075 m/s"));
  CHECK(st.chaos_runs[0].velocity == 75.0 * (1 + 1e-6));
}

TEST_CASE("Precision: a blown-up run is a row with its message, other errors propagate",
          "[sim][precision]") {
  Scene sc = default_scene();
  int calls = 0;
  const PrecisionStudy st = run_precision_study(
      sc, only_dt({0.1, 0.8}, {Integrator::velocity_verlet}), fake_runner(&calls, 0.8));
  REQUIRE(st.dt_runs.size() == 2);
  CHECK(st.dt_runs[1].stop_reason == "blow-up");
  CHECK_THAT(st.dt_runs[1].error, Catch::Contains("blow-up at step 7"));
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "precision-blowup";
  fs::remove_all(dir);
  write_precision_outputs(st, only_dt({0.1, 0.8}, {Integrator::velocity_verlet}), dir, false);
  CHECK_THAT(read(dir / "precision.md"),
             Catch::Contains(
                 "| velocity_verlet | 0.8 | | | | | | | | | blow-up | run: blow-up at step 7"));
  // the reference itself failing is named
  calls = 0;
  const PrecisionStudy bad = run_precision_study(
      sc, only_dt({0.1, 0.8}, {Integrator::velocity_verlet}), fake_runner(&calls, 0.1));
  CHECK_THROWS_WITH(dt_reference(bad), Catch::Contains("the reference run (smallest dt) failed"));
  CHECK_THROWS_WITH(run_precision_study(sc, only_dt({0.1, 0.9}, {Integrator::velocity_verlet}),
                                        fake_runner(&calls)),
                    Catch::Contains("fake refusal"));
}

TEST_CASE("Precision: the pooled exponent's error falls like 1/sqrt(k) and tau is recovered",
          "[sim][precision]") {
  // Each fake impact: 400 fragments m/M0 from a pure power law F(m) ~ m^-2 above 1e-3
  // (inverse transform), seeded by the packing seed.
  PrecisionRunner runner = [](const Scene& s) {
    RunnerResult rr;
    auto& t = rr.result.fragments;
    t.m0 = 1.0;
    t.detection_limit = 1e-3;
    std::mt19937_64 rng(1000 + s.sample.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 400; ++i) {
      const double m = 1e-3 / (1.0 - u(rng));  // tau = 2: P(>m) = (m / 1e-3)^-1
      t.mass.push_back(m);
      t.mass_rel.push_back(m);
      t.sample.push_back(0);
    }
    rr.result.summary.wall_time = 2.0;
    rr.result.summary.particles = 2000;
    return rr;
  };
  PrecisionParams p;
  p.safety.clear();
  p.integrators.clear();
  p.particles.clear();
  p.realizations = 8;
  const PrecisionStudy st = run_precision_study(default_scene(), p, runner);
  REQUIRE(st.realizations.size() == 8);
  const auto& first = st.realizations.front().pooled;
  const auto& last = st.realizations.back().pooled;
  for (const auto& r : st.realizations)
    std::printf("k = %d: %s tau %.3f +- %.3f n_tail %.0f\n", r.k, r.pooled.model.c_str(),
                r.pooled.tau, r.pooled.tau_err, r.pooled.n_tail);
  REQUIRE(first.usable());
  REQUIRE(last.usable());
  std::printf("pooled tau: k = 1: %.3f +- %.3f (n_tail %.0f); k = 8: %.3f +- %.3f (n_tail %.0f)\n",
              first.tau, first.tau_err, first.n_tail, last.tau, last.tau_err, last.n_tail);
  CHECK(std::abs(last.tau - 2.0) < 3 * last.tau_err);
  // The pure power law's MLE error is (tau - 1)/sqrt(n_tail) (Clauset, Shalizi, Newman 2009,
  // Eq. 3.2): wherever that model is chosen, the pooled error follows the pooled tail size.
  const RealizationRow* first_pure = nullptr;
  for (const auto& r : st.realizations)
    if (r.pooled.model == "powerlaw") {
      CHECK(r.pooled.tau_err * std::sqrt(r.pooled.n_tail) / (r.pooled.tau - 1) ==
            Approx(1.0).epsilon(0.05));
      if (!first_pure) first_pure = &r;
    }
  REQUIRE(first_pure);
  REQUIRE(last.model == "powerlaw");
  CHECK(last.tau_err / first_pure->pooled.tau_err ==
        Approx(std::sqrt(first_pure->pooled.n_tail / last.n_tail)).epsilon(0.15));
  CHECK(last.tau_err / first.tau_err < 0.5);  // 8 x the data: about 1/sqrt(8) = 0.35
  CHECK(st.realizations[7].cumulative_wall_time_s == Approx(16.0));
}

TEST_CASE("Precision: bad options are refused with messages naming them", "[sim][precision]") {
  using Catch::Contains;
  CHECK_THROWS_WITH(parse_safety_list("0.1,1.5", "--safety"),
                    Contains("--safety = 0.1,1.5") && Contains("(1.5 is not)"));
  CHECK_THROWS_WITH(parse_safety_list("0.1,,0.2", "--safety"), Contains("'' is not a number"));
  CHECK_THROWS_WITH(parse_integrator_list("gear5,rk4", "--integrators"),
                    Contains("'rk4' is neither"));
  CHECK_THROWS_WITH(parse_particle_list("500,1e3.5", "--particles"),
                    Contains("--particles = 500,1e3.5"));
  CHECK_THROWS_WITH(parse_particle_list("1", "--particles"), Contains("[2, 1e8] (1 is not)"));
  CHECK(parse_safety_list("none", "--safety").empty());
  CHECK(parse_particle_list("500, 1000", "--particles") == std::vector<std::int64_t>{500, 1000});

  PrecisionParams p;
  p.safety = {0.1, 0.1};
  CHECK_THROWS_WITH(p.validate(), Contains("PrecisionParams::safety = 0.1,0.1") &&
                                      Contains("no safety factor repeated"));
  p = PrecisionParams{};
  p.noise_seeds = 1;
  CHECK_THROWS_WITH(p.validate(), Contains("PrecisionParams::noise_seeds = 1"));
  p = PrecisionParams{};
  p.realizations = 1;
  CHECK_THROWS_WITH(p.validate(), Contains("PrecisionParams::realizations = 1"));
  p = PrecisionParams{};
  p.integrators.clear();
  CHECK_THROWS_WITH(p.validate(),
                    Contains("PrecisionParams::integrators") && Contains("the dt axis needs both"));
  p = PrecisionParams{};
  p.chaos_perturbation = 0.5;
  CHECK_THROWS_WITH(p.validate(), Contains("PrecisionParams::chaos_perturbation = 0.5"));
  p = PrecisionParams{};
  p.particles = {500, 500};
  CHECK_THROWS_WITH(p.validate(), Contains("no particle count repeated"));
  p = PrecisionParams{};
  p.safety.clear();
  p.integrators.clear();
  p.particles.clear();
  p.realizations = 0;
  CHECK_THROWS_WITH(p.validate(), Contains("at least one axis on"));
}

TEST_CASE("Precision: outputs are written atomically, and an unwritable folder is named",
          "[sim][precision]") {
  int calls = 0;
  const PrecisionParams p = only_dt({0.1, 0.2}, {Integrator::velocity_verlet, Integrator::gear5});
  const PrecisionStudy st = run_precision_study(default_scene(), p, fake_runner(&calls));
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "precision-atomic";
  fs::remove_all(dir);
  const bool plots = fragkit::gnuplot_available();
  const auto files = write_precision_outputs(st, p, dir, plots);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);  // no temporaries left
  }
  CHECK(entries == files.size());
  CHECK(fs::exists(dir / "precision.md"));
  if (plots) {
    CHECK(fs::file_size(dir / "precision.png") > 1000);
    CHECK(fs::exists(dir / "precision.svg"));
  }
  // a folder that is a file: the error names it and nothing is left beside it
  const fs::path blocker = fs::path(FRAGKIT_TEST_TMP) / "precision-blocker";
  fs::remove_all(blocker);
  std::ofstream(blocker) << "x";
  CHECK_THROWS_WITH(write_precision_outputs(st, p, blocker, false),
                    Catch::Contains("precision-blocker"));
}

TEST_CASE("Precision: the cost model separates work per step from work per simulated time",
          "[sim][precision]") {
  // wall = a steps N + b t_sim N exactly, a = 2e-8 s, b = 0.4 s per particle and second
  auto run = [](std::int64_t steps, double t_sim, double wall) {
    PrecisionRun r;
    r.integrator = "velocity_verlet";
    r.particles = 1000;
    r.steps = steps;
    r.simulated_time_s = t_sim;
    r.wall_time_s = wall;
    return r;
  };
  auto exact = [&](std::int64_t steps, double t_sim) {
    return run(steps, t_sim, 2e-8 * steps * 1000 + 0.4 * t_sim * 1000);
  };
  std::vector<PrecisionRun> runs = {exact(4000, 2e-4), exact(2000, 2e-4), exact(1000, 2e-4),
                                    exact(2000, 1e-4)};
  PrecisionRun reused = run(1000, 2e-4, 1e3), failed = run(1000, 2e-4, 1e3),
               gear = run(1000, 2e-4, 1e3);
  reused.reused = true;
  failed.error = "blow-up";
  gear.integrator = "gear5";
  runs.insert(runs.end(), {reused, failed, gear});
  const CostModel c = fit_cost_model(runs, "velocity_verlet");
  CHECK(c.runs == 4);
  CHECK(c.per_particle_step_s == Approx(2e-8).epsilon(1e-9));
  CHECK(c.per_particle_second_s == Approx(0.4).epsilon(1e-9));
  // halving the steps at the same simulated time halves only the per-step part
  CHECK(c.cost(exact(1000, 2e-4)) / c.cost(exact(4000, 2e-4)) == Approx(0.1 / 0.16));
  // runs that cannot separate the two: everything per step
  const CostModel same = fit_cost_model({exact(2000, 2e-4), exact(2000, 2e-4)}, "velocity_verlet");
  CHECK(same.per_particle_second_s == 0.0);
  CHECK(same.per_particle_step_s == Approx((0.04 + 0.08) / 2e6));
  // a fit that would make one part negative clamps it to 0
  // (exact solution a = -1/3e6 s: more steps cost less here)
  const CostModel clamp =
      fit_cost_model({run(1000, 2e-4, 2.0), run(2000, 1e-4, 0.5)}, "velocity_verlet");
  CHECK(clamp.per_particle_step_s == 0.0);
  CHECK(clamp.per_particle_second_s == Approx((0.2 * 2.0 + 0.1 * 0.5) / (0.04 + 0.01)));
  CHECK(fit_cost_model(runs, "gear5").runs == 1);
  CHECK(fit_cost_model({}, "velocity_verlet").runs == 0);
}
