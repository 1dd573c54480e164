#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/studies/sweep.hpp"
#include "fragkit/studies/sweep_file.hpp"
#include "series_fake.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  fs::path p = fs::path(FRAGKIT_TEST_TMP) / "series" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

SweepParams params_3x2() {
  SweepParams p;
  p.velocities = {40, 50, 60};
  p.realizations = 2;
  p.base_seed = 1;
  p.jobs = 1;
  return p;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const fragkit::Error& e) {
    return e.what();
  }
  return "(no fragkit::Error)";
}

}  // namespace

TEST_CASE("Sweep: velocities from a list and from FROM:TO:STEP", "[sim][series]") {
  CHECK(parse_velocities("75") == std::vector<double>{75});
  CHECK(parse_velocities("60, 50,75.5") == std::vector<double>{50, 60, 75.5});
  CHECK(parse_velocities("50:60:2.5") == std::vector<double>{50, 52.5, 55, 57.5, 60});
  CHECK(parse_velocities("50:59:5") == std::vector<double>{50, 55});
  auto many = parse_velocities("0.1:1:0.1");  // i*step, no accumulated drift dropping the end
  REQUIRE(many.size() == 10);
  CHECK(many.back() == Approx(1.0));
}

TEST_CASE("Sweep: bad velocity lists are refused with the spec and the rule", "[sim][series]") {
  CHECK_THAT(message_of([] { parse_velocities("50,abc"); }),
             Catch::Contains("SweepParams::velocities = 50,abc") &&
                 Catch::Contains("'abc' is not a number"));
  CHECK_THAT(message_of([] { parse_velocities(""); }), Catch::Contains("'' is not a number"));
  CHECK_THAT(message_of([] { parse_velocities("60:50:5"); }), Catch::Contains("TO >= FROM"));
  CHECK_THAT(message_of([] { parse_velocities("50:60:0"); }), Catch::Contains("STEP > 0"));
  CHECK_THAT(message_of([] { parse_velocities("50:60"); }), Catch::Contains("FROM:TO:STEP"));
  CHECK_THAT(message_of([] { parse_velocities("50,-5"); }),
             Catch::Contains("finite and > 0 (found -5)"));
  CHECK_THAT(message_of([] { parse_velocities("50,50"); }),
             Catch::Contains("distinct velocities (50 repeats)"));
  CHECK_THAT(message_of([] { parse_velocities("1:1e9:1"); }), Catch::Contains("at most 100000"));
}

TEST_CASE("Sweep: impact names, plan order and per-impact scenes", "[sim][series]") {
  CHECK(impact_name(75, 2) == "v075_r02");
  CHECK(impact_name(62.5, 2) == "v062p5_r02");
  CHECK(impact_name(1000, 12) == "v1000_r12");
  auto p = params_3x2();
  p.base_seed = 7;
  auto plan = plan_sweep(p);
  REQUIRE(plan.size() == 6);
  CHECK(plan[3].id == 3);
  CHECK(plan[3].velocity == 50);
  CHECK(plan[3].realization == 1);
  CHECK(plan[3].seed == 8);
  CHECK(plan[3].name == "v050_r01");
  CHECK(detail::execution_order(p) == std::vector<std::size_t>{0, 2, 4, 1, 3, 5});

  Scene base;
  base.breaking.weibull_shape = 3;
  p.vary = RealizationSeed::disorder;
  p.impact_threads = 2;
  Scene s = impact_scene(base, p, plan[3]);
  CHECK(s.impact.velocity == 50);
  CHECK(s.breaking.disorder_seed == 8);
  CHECK(s.sample.seed == base.sample.seed);
  CHECK(s.integration.threads == 2);
  CHECK_FALSE(s.output.progress);
  CHECK_FALSE(s.output.final_state);
}

TEST_CASE("Sweep: invalid parameters name the field and the rule", "[sim][series]") {
  Scene scene;
  auto p = params_3x2();
  p.realizations = 0;
  CHECK_THAT(
      message_of([&] { p.validate(scene); }),
      Catch::Contains("SweepParams::realizations = 0. Violated constraint: realizations >= 1"));
  p = params_3x2();
  p.velocities = {50, 40};
  CHECK_THAT(message_of([&] { p.validate(scene); }), Catch::Contains("ascending and distinct"));
  p = params_3x2();
  p.vary = RealizationSeed::disorder;
  CHECK_THAT(message_of([&] { p.validate(scene); }), Catch::Contains("breaking.weibull_shape > 0"));
  p = params_3x2();
  scene.sample.packing_file = "sphere.txt";
  CHECK_THAT(message_of([&] { p.validate(scene); }),
             Catch::Contains("'sphere.txt'") && Catch::Contains("disorder"));
  CHECK_THAT(message_of([] { realization_seed_from_string("grain"); }),
             Catch::Contains("SweepParams::vary = grain") && Catch::Contains("packing, disorder"));
}

TEST_CASE("Sweep: one table with a sample id and name per impact, each packing built once",
          "[sim][series]") {
  series_fake::Counters c;
  Scene scene;
  const auto p = params_3x2();
  auto r = run_sweep(scene, "scene text", p, series_fake::impact_function(c),
                     series_fake::packing_function(c));
  CHECK(c.impacts == 6);
  CHECK(c.packings == 2);  // seeds 1 and 2, reused over the three velocities
  REQUIRE(r.impacts.size() == 6);
  CHECK(r.complete);
  CHECK(r.ran == 6);
  auto t = merge_fragments(r.impacts, "scene text");
  REQUIRE_NOTHROW(t.validate("merged"));
  REQUIRE(t.sample_names.size() == 6);
  CHECK(t.sample_names[0] == "v040_r00");
  CHECK(t.sample_names[5] == "v060_r01");
  CHECK(t.sample_count() == 6);
  // impact 3 = v50, realization 1, packing seed 2 (even): 50 + 30 + 20 singles = 22 fragments
  std::size_t n3 = 0;
  double mass3 = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t.sample[i] == 3) {
      ++n3;
      mass3 += t.mass[i];
    }
  CHECK(n3 == 22);
  CHECK(mass3 == Approx(r.impacts[3].fragments.m0).epsilon(1e-12));  // mass is conserved per impact
  CHECK(t.source == fragkit::Source::simulation);
  CHECK(t.configuration == "scene text");
}

TEST_CASE("Sweep: a resumed sweep skips the impacts whose part files exist", "[sim][series]") {
  const auto dir = scratch("resume");
  Scene scene;
  auto p = params_3x2();
  p.parts_dir = dir / "parts";
  series_fake::Counters c1;
  auto first =
      run_sweep(scene, "S", p, series_fake::impact_function(c1), series_fake::packing_function(c1));
  CHECK(c1.impacts == 6);
  CHECK(fs::exists(p.parts_dir / "v050_r01.h5"));

  series_fake::Counters c2;
  auto again =
      run_sweep(scene, "S", p, series_fake::impact_function(c2), series_fake::packing_function(c2));
  CHECK(c2.impacts == 0);
  CHECK(c2.packings == 0);
  CHECK(again.resumed == 6);
  CHECK(again.impacts[4].resumed);
  CHECK(again.impacts[4].steps == first.impacts[4].steps);
  CHECK(again.impacts[4].fragments.mass == first.impacts[4].fragments.mass);

  fs::remove(p.parts_dir / "v050_r01.h5");
  series_fake::Counters c3;
  auto third =
      run_sweep(scene, "S", p, series_fake::impact_function(c3), series_fake::packing_function(c3));
  CHECK(c3.impacts == 1);
  CHECK(c3.packings == 1);
  CHECK(third.resumed == 5);
  CHECK(third.ran == 1);

  // parts of another scene are refused, not mixed in
  series_fake::Counters c4;
  CHECK_THAT(message_of([&] {
               run_sweep(scene, "other scene", p, series_fake::impact_function(c4),
                         series_fake::packing_function(c4));
             }),
             Catch::Contains("v040_r00.h5") &&
                 Catch::Contains("part file of a different sweep (scene text differs)"));
  auto q = p;
  q.impact_threads = 2;
  CHECK_THAT(message_of([&] {
               run_sweep(scene, "S", q, series_fake::impact_function(c4),
                         series_fake::packing_function(c4));
             }),
             Catch::Contains("impact_threads 1 != 2"));
}

TEST_CASE("Sweep: an impact error stops the sweep, finished impacts stay resumable",
          "[sim][series]") {
  const auto dir = scratch("error");
  Scene scene;
  auto p = params_3x2();
  p.parts_dir = dir / "parts";
  series_fake::Counters c;
  CHECK_THROWS_WITH(
      run_sweep(scene, "S", p, series_fake::impact_function(c, 60),
                series_fake::packing_function(c)),
      Catch::Contains("impact v060_r00 (v0 = 60 m/s, seed 1): fake engine: blow-up at v0 = 60") &&
          Catch::Contains("finished impacts are kept in"));
  // realization-major order with one job: v40_r00 and v50_r00 finished before v60_r00 failed
  CHECK(fs::exists(p.parts_dir / "v040_r00.h5"));
  CHECK(fs::exists(p.parts_dir / "v050_r00.h5"));
  CHECK_FALSE(fs::exists(p.parts_dir / "v060_r00.h5"));
  CHECK_FALSE(fs::exists(p.parts_dir / "v040_r01.h5"));
}

TEST_CASE("Sweep: 4 worker threads write the same sweep file as 1 (except wall times)",
          "[sim][series]") {
  const auto dir = scratch("threads");
  Scene scene;
  auto p = params_3x2();
  p.velocities = {40, 50, 60, 70, 80};
  p.realizations = 3;
  series_fake::Counters c1, c4;
  auto r1 =
      run_sweep(scene, "S", p, series_fake::impact_function(c1), series_fake::packing_function(c1));
  p.jobs = 4;
  auto r4 =
      run_sweep(scene, "S", p, series_fake::impact_function(c4), series_fake::packing_function(c4));
  CHECK(c4.packings == 3);
  write_sweep_file(dir / "one.h5", r1, p, "S");
  write_sweep_file(dir / "four.h5", r4, p, "S");
  const auto a = read_sweep_file(dir / "one.h5"), b = read_sweep_file(dir / "four.h5");
  CHECK(a.fragments.mass == b.fragments.mass);
  CHECK(a.fragments.mass_rel == b.fragments.mass_rel);
  CHECK(a.fragments.sample == b.fragments.sample);
  CHECK(a.fragments.phi == b.fragments.phi);
  CHECK(a.fragments.velocity == b.fragments.velocity);
  CHECK(a.fragments.sample_names == b.fragments.sample_names);
  CHECK(a.velocity == b.velocity);
  CHECK(a.seed == b.seed);
  CHECK(a.steps == b.steps);
  CHECK(a.energy_error == b.energy_error);
  CHECK(a.m0 == b.m0);
  CHECK(a.healed == std::vector<std::int64_t>(15, 1));  // the fake reports integration.threads here
  REQUIRE(a.aggregates.size() == b.aggregates.size());
  for (std::size_t i = 0; i < a.aggregates.size(); ++i) {
    CHECK(a.aggregates[i].m_max_mean == b.aggregates[i].m_max_mean);
    CHECK(a.aggregates[i].m_2nd_err == b.aggregates[i].m_2nd_err);
  }
  CHECK(a.critical.v_c == b.critical.v_c);
  CHECK(a.critical.v_c_err == b.critical.v_c_err);
}

TEST_CASE("Sweep file: impacts, aggregates with per-impact M0, scene, fragfit reads /fragments",
          "[sim][series]") {
  const auto dir = scratch("file");
  series_fake::Counters c;
  Scene scene;
  auto p = params_3x2();
  auto r = run_sweep(scene, "[impact]\nvelocity = 50\n", p, series_fake::impact_function(c),
                     series_fake::packing_function(c));
  write_sweep_file(dir / "sweep.h5", r, p, "[impact]\nvelocity = 50\n", 50);
  const auto f = read_sweep_file(dir / "sweep.h5");
  CHECK(f.velocity == std::vector<double>{40, 40, 50, 50, 60, 60});
  CHECK(f.realization == std::vector<std::int64_t>{0, 1, 0, 1, 0, 1});
  CHECK(f.seed == std::vector<std::int64_t>{1, 2, 1, 2, 1, 2});
  CHECK(f.steps[2] == 1000 + 50 + 1);
  CHECK(f.stop_reason == std::vector<std::int64_t>(6, 0));
  CHECK(f.scene_text == "[impact]\nvelocity = 50\n");
  CHECK(f.realizations == 2);
  CHECK(f.vary == "packing");
  // the two packings differ in particle size, so M0 differs; M/M0 uses each impact's own M0
  CHECK(f.m0[0] != f.m0[1]);
  REQUIRE(f.aggregates.size() == 3);
  CHECK(f.aggregates[0].velocity == 40);
  CHECK(f.aggregates[0].realizations == 2);
  CHECK(f.aggregates[0].m_max_mean == Approx(0.80).epsilon(1e-12));
  CHECK(f.aggregates[0].m_max_err == Approx(0).margin(1e-12));
  CHECK(f.aggregates[0].m_2nd_mean == Approx(0.105).epsilon(1e-12));  // (11 + 10) / 2 / 100
  CHECK(f.aggregates[0].m_2nd_err == Approx(0.005).epsilon(1e-9));    // sd 0.00707 / sqrt 2
  CHECK(f.aggregates[1].m_2nd_mean == Approx(0.305).epsilon(1e-12));
  // symmetric peak at 50 m/s: the parabola vertex is exactly 50
  CHECK(f.critical.v_c == Approx(50).epsilon(1e-12));
  CHECK_FALSE(f.critical.at_edge);
  CHECK(f.critical.bootstrap == 50);

  const auto t = fragkit::read_table(dir / "sweep.h5");  // what fragfit does
  CHECK(t.size() == f.fragments.size());
  CHECK(t.sample_names[3] == "v050_r01");

  // an incomplete result is not written
  r.complete = false;
  CHECK_THAT(message_of([&] { write_sweep_file(dir / "bad.h5", r, p, "S"); }),
             Catch::Contains("incomplete"));
  r.complete = true;
  r.impacts.erase(r.impacts.begin() + 2);
  CHECK_THAT(message_of([&] { write_sweep_file(dir / "bad.h5", r, p, "S"); }),
             Catch::Contains("bad.h5") && Catch::Contains("impact 2 missing"));
  CHECK_FALSE(fs::exists(dir / "bad.h5"));
}

TEST_CASE("Sweep file: files that are not sweep files are refused by name", "[sim][series]") {
  const auto dir = scratch("notsweep");
  fragkit::FragmentTable t;
  t.mass = {1.0};
  t.mass_rel = {1.0};
  t.sample = {0};
  fragkit::write_table_hdf5(t, dir / "table.h5");
  CHECK_THAT(message_of([&] { read_sweep_file(dir / "table.h5"); }),
             Catch::Contains("table.h5") && Catch::Contains("no dataset /impacts/velocity"));
  CHECK_THROWS_AS(read_sweep_file(dir / "missing.h5"), fragkit::Error);
}

TEST_CASE("Sweep: MPI record messages round-trip exactly", "[sim][series]") {
  series_fake::Counters c;
  Scene scene;
  auto r = run_sweep(scene, "S", params_3x2(), series_fake::impact_function(c),
                     series_fake::packing_function(c));
  auto bytes = detail::pack_records(r.impacts);
  auto back = detail::unpack_records(bytes);
  REQUIRE(back.size() == r.impacts.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    CHECK(back[i].task.name == r.impacts[i].task.name);
    CHECK(back[i].task.seed == r.impacts[i].task.seed);
    CHECK(back[i].wall_time == r.impacts[i].wall_time);
    CHECK(back[i].fragments.mass == r.impacts[i].fragments.mass);
    CHECK(back[i].fragments.velocity == r.impacts[i].fragments.velocity);
    CHECK(back[i].fragments.m0 == r.impacts[i].fragments.m0);
  }
  bytes.pop_back();
  CHECK_THROWS_WITH(detail::unpack_records(bytes), Catch::Contains("truncated"));
}
