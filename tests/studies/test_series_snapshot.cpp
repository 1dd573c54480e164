#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "../sim/engine_fixtures.hpp"
#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/io/snapshot_xdmf.hpp"
#include "fragkit/sim/render/render.hpp"
#include "fragkit/sim/simulation.hpp"
#include "fragkit/studies/sweep.hpp"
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

// Three particles in a row; beam 0-1 broken, beam 1-2 intact after one healing.
FinalState three() {
  FinalState s;
  s.x = {0, 1e-3, 2e-3};
  s.y = {0, 0, 0};
  s.z = {1e-3, 1e-3, 1e-3};
  s.vx = {1, 2, 3};
  s.vy = {0, 0, 0};
  s.vz = {-4, -5, -6};
  s.radius = {5e-4, 5e-4, 5e-4};
  s.mass = {1e-6, 1e-6, 1e-6};
  s.fragment = {0, 1, 1};
  s.beam_i = {0, 1};
  s.beam_j = {1, 2};
  s.beam_intact = {0, 1};
  s.beam_heal_count = {0, 1};
  return s;
}

std::string read(const fs::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("Snapshot: XDMF + HDF5 of a final state with particles and beam states",
          "[sim][series]") {
  const auto dir = scratch("snapshot");
  write_final_state_xdmf(three(), dir / "final.xdmf");
  fragkit::H5Reader in(dir / "final.h5");
  CHECK(in.dims("particles/position") == std::vector<std::size_t>{3, 3});
  CHECK(in.read_doubles("particles/velocity") == std::vector<double>{1, 0, -4, 2, 0, -5, 3, 0, -6});
  CHECK(in.read_ints("particles/fragment") == std::vector<std::int64_t>{0, 1, 1});
  CHECK(in.read_ints("beams/connectivity") == std::vector<std::int64_t>{0, 1, 1, 2});
  CHECK(in.read_ints("beams/state") == std::vector<std::int64_t>{0, 2});  // broken, healed
  const auto x = read(dir / "final.xdmf");
  CHECK_THAT(x, Catch::Contains("TopologyType=\"Polyvertex\" NumberOfElements=\"3\""));
  // the vertex connectivity without which Xdmf3 readers (ParaView's default) make no cells
  CHECK(in.read_ints("particles/vertex") == std::vector<std::int64_t>{0, 1, 2});
  CHECK_THAT(x, Catch::Contains(
                    "NodesPerElement=\"1\">\n    <DataItem Dimensions=\"3\" NumberType=\"Int\" "
                    "Precision=\"4\" Format=\"HDF\">final.h5:/particles/vertex</DataItem>"));
  CHECK_THAT(
      x, Catch::Contains("TopologyType=\"Polyline\" NumberOfElements=\"2\" NodesPerElement=\"2\""));
  CHECK_THAT(
      x, Catch::Contains("Dimensions=\"3 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                         "final.h5:/particles/position<"));
  CHECK_THAT(x, Catch::Contains("Name=\"velocity\" AttributeType=\"Vector\""));
  CHECK_THAT(x, Catch::Contains("final.h5:/beams/state"));
}

TEST_CASE("Snapshot: VTK PolyData files of particles (vertices) and beams (lines with state)",
          "[sim][series]") {
  const auto dir = scratch("snapshot_vtp");
  write_final_state_vtp(three(), dir / "final");
  const auto p = read(dir / "final_particles.vtp"), b = read(dir / "final_beams.vtp");
  CHECK_THAT(p, Catch::Contains("NumberOfPoints=\"3\" NumberOfVerts=\"3\""));
  CHECK_THAT(
      p,
      Catch::Contains(
          "Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n1 0 -4 2 0 -5 3 0 -6\n"));
  CHECK_THAT(p, Catch::Contains("Name=\"fragment\" format=\"ascii\">\n0 1 1\n"));
  CHECK_THAT(b, Catch::Contains("NumberOfLines=\"2\""));
  CHECK_THAT(b, Catch::Contains("Name=\"state\" format=\"ascii\">\n0 2\n"));
  CHECK_THAT(b, Catch::Contains("Name=\"connectivity\" format=\"ascii\">\n0 1 1 2\n"));
  CHECK_THAT(b, Catch::Contains("Name=\"offsets\" format=\"ascii\">\n2 4\n"));
}

TEST_CASE("Snapshot: inconsistent final states are refused naming the column", "[sim][series]") {
  const auto dir = scratch("snapshot_bad");
  CHECK_THROWS_WITH(write_final_state_xdmf(FinalState{}, dir / "a.xdmf"),
                    Catch::Contains("no final state"));
  auto s = three();
  s.radius.pop_back();
  CHECK_THROWS_WITH(write_final_state_xdmf(s, dir / "a.xdmf"),
                    Catch::Contains("column radius has 2 entries, expected 3"));
  s = three();
  s.beam_j[1] = 7;
  CHECK_THROWS_WITH(write_final_state_xdmf(s, dir / "a.xdmf"),
                    Catch::Contains("beam 1 joins particles 1 and 7, but there are 3 particles"));
  CHECK_FALSE(fs::exists(dir / "a.xdmf"));
  CHECK_FALSE(fs::exists(dir / "a.h5"));
}

TEST_CASE("Snapshot: a sweep with final_state_dir writes one snapshot per impact",
          "[sim][series]") {
  const auto dir = scratch("snapshot_sweep");
  SweepParams p;
  p.velocities = {40, 60};
  p.realizations = 1;
  p.final_state_dir = dir;
  series_fake::Counters c;
  auto r =
      run_sweep(Scene{}, "S", p, series_fake::impact_function(c), series_fake::packing_function(c));
  CHECK(r.impacts[0].final_state.x.empty());  // not kept in memory without keep_final_state
  REQUIRE(fs::exists(dir / "v040_r00.xdmf"));
  REQUIRE(fs::exists(dir / "v060_r00.h5"));
  REQUIRE(fs::exists(dir / "v060_r00_particles.vtp"));
  REQUIRE(fs::exists(dir / "v060_r00_beams.vtp"));
  fragkit::H5Reader in(dir / "v040_r00.h5");
  const auto frag = in.read_ints("particles/fragment");
  REQUIRE(frag.size() == 100);
  CHECK(frag[79] == 0);  // the largest piece holds 80 particles
  CHECK(frag[80] == 1);
  const auto state = in.read_ints("beams/state");
  CHECK(state[78] == 1);  // beam 79-80 joins the two pieces: broken
  CHECK(state[79] == 0);
}

namespace {

constexpr double kA = 2.2e-4;  // lattice spacing of the test ball [m]

// A ~200-particle ball with Weibull-disordered thresholds hitting the wall at 30 m/s (beams
// break and heal from the first steps on), 1 thread, about 620 steps;
// snapshots every ~1/4.4 of the run, so the last one is an extra one.
Scene snapshot_scene(bool snapshots) {
  Scene sc;
  sc.name = "snapshot-test";
  sc.integration.threads = 1;
  sc.impact.velocity = 30.0;
  sc.healing.healing_time = 0.0;  // broken, intact and healed beams
  sc.breaking.weibull_shape = 3.0;
  sc.breaking.disorder_seed = 11;
  sc.integration.max_time = 4e-6;
  sc.output.progress = false;
  sc.output.snapshots = snapshots;
  sc.output.snapshot_interval = 0.9e-6;
  return sc;
}
Packing ball() { return test::lattice_ball(7 * kA, kA, 0.5 * kA, 0.03, 5); }

std::vector<double> rows3(const std::vector<double>& a, const std::vector<double>& b,
                          const std::vector<double>& c) {
  std::vector<double> out;
  for (std::size_t i = 0; i < a.size(); ++i) out.insert(out.end(), {a[i], b[i], c[i]});
  return out;
}

}  // namespace

TEST_CASE(
    "Snapshot: interval snapshots of an impact go into the run file, the last one is the final "
    "state",
    "[sim][series][snapshot]") {
  const auto dir = scratch("interval");
  const Scene sc = snapshot_scene(true);
  const Packing p = ball();
  const RunResult r = run_impact_to_file(sc, p, dir / "run.h5");
  const RunSummary& sum = r.summary;
  INFO("steps " << sum.steps << ", broken " << sum.broken << ", dt " << sum.time_step);
  REQUIRE(sum.broken > 0);  // beam states change during the run
  const std::int64_t k =
      std::max<std::int64_t>(1, std::llround(sc.output.snapshot_interval / sum.time_step));
  const std::int64_t expected = sum.steps / k + 1 + (sum.steps % k != 0 ? 1 : 0);
  REQUIRE(sum.steps % k != 0);  // the case with an extra final snapshot
  CHECK(sum.snapshots == expected);
  CHECK(expected >= 5);

  fragkit::H5Reader in(dir / "run.h5");
  CHECK(in.attribute_int("snapshots", "count") == expected);
  CHECK(read_run_summary(in).snapshots == expected);
  const auto step = in.read_ints("snapshots/step");
  const auto time = in.read_doubles("snapshots/time");
  REQUIRE(step.size() == static_cast<std::size_t>(expected));
  for (std::int64_t s = 0; s + 1 < expected; ++s) CHECK(step[s] == s * k);
  CHECK(step.back() == sum.steps);
  CHECK(time.front() == 0.0);
  CHECK(time.back() == sum.simulated_time);

  const std::size_t n = p.size();
  const FinalState& f = r.final_state;
  auto ds = [](std::int64_t i, const char* name) { return snapshot_dataset(i, name); };
  CHECK(in.dims(ds(expected - 1, "position")) == std::vector<std::size_t>{n, 3});
  CHECK(in.read_doubles(ds(expected - 1, "position")) == rows3(f.x, f.y, f.z));
  CHECK(in.read_doubles(ds(expected - 1, "velocity")) == rows3(f.vx, f.vy, f.vz));
  CHECK(in.read_ints(ds(expected - 1, "fragment")) == f.fragment);
  const auto st = beam_states(f);
  CHECK(in.read_ints(ds(expected - 1, "beam_state")) ==
        std::vector<std::int64_t>(st.begin(), st.end()));
  CHECK(in.read_doubles("snapshots/radius") == f.radius);
  // the first snapshot is the sample placed on the wall, every beam intact, one fragment
  const Packing placed = place_on_wall(p);
  const auto x0 = in.read_doubles(ds(0, "position"));
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) CHECK(x0[3 * i + c] == placed.position[i][c]);
  const auto s0 = in.read_ints(ds(0, "beam_state"));
  CHECK(std::count(s0.begin(), s0.end(), 1) == static_cast<long>(p.bonds.size()));
  CHECK(in.read_ints("snapshots/fragments").front() == 1);
  const auto sl = in.read_ints(ds(expected - 1, "beam_state"));
  CHECK(std::count(sl.begin(), sl.end(), 0) ==
        std::count(f.beam_intact.begin(), f.beam_intact.end(), 0));
  CHECK(std::count(sl.begin(), sl.end(), 0) > 0);  // broken beams at the end
  CHECK(std::count(sl.begin(), sl.end(), 2) > 0);  // and healed ones
  // beam pairs are stored once while the beam count does not change
  CHECK(in.has(ds(0, "beam_pairs")));
  CHECK_FALSE(in.has(ds(1, "beam_pairs")));
}

TEST_CASE("Snapshot: the XDMF series references existing run-file datasets with their dimensions",
          "[sim][series][snapshot]") {
  const auto dir = scratch("interval_xdmf");
  const RunResult r = run_impact_to_file(snapshot_scene(true), ball(), dir / "run.h5");
  REQUIRE(fs::exists(dir / "run_snapshots.xdmf"));
  const std::string x = read(dir / "run_snapshots.xdmf");
  fragkit::H5Reader in(dir / "run.h5");
  const std::regex item(
      "<DataItem Dimensions=\"([0-9 ]+)\" NumberType=\"[A-Za-z]+\" Precision=\"[0-9]\" "
      "Format=\"HDF\">([^:<]+):/([^<]+)</DataItem>");
  std::size_t items = 0;
  for (auto it = std::sregex_iterator(x.begin(), x.end(), item); it != std::sregex_iterator();
       ++it, ++items) {
    const std::string dims = (*it)[1], file = (*it)[2], dataset = (*it)[3];
    INFO(dataset);
    CHECK(file == "run.h5");
    REQUIRE(in.has(dataset));
    std::string want;
    for (const auto d : in.dims(dataset)) {
      if (!want.empty()) want += ' ';
      want += std::to_string(d);
    }
    CHECK(dims == want);
  }
  const auto count = static_cast<std::size_t>(r.summary.snapshots);
  // per snapshot: particles (vertex ids, position, radius, velocity, fragment), beams (pairs,
  // position, state)
  CHECK(items == 8 * count);
  const std::regex time_tag("<Time Value=\"([^\"]+)\"/>");
  std::vector<double> times;
  for (auto it = std::sregex_iterator(x.begin(), x.end(), time_tag); it != std::sregex_iterator();
       ++it)
    times.push_back(std::stod((*it)[1]));
  REQUIRE(times.size() == 2 * count);  // particles and beams collections
  const auto t = in.read_doubles("snapshots/time");
  for (std::size_t k = 0; k < count; ++k) {
    CHECK(times[k] == t[k]);  // printed with 17 digits: exact
    CHECK(times[count + k] == t[k]);
  }
  CHECK_THAT(x,
             Catch::Contains(
                 "<Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">"));
  CHECK_THAT(x, Catch::Contains(
                    "<Grid Name=\"beams\" GridType=\"Collection\" CollectionType=\"Temporal\">"));
}

TEST_CASE("Snapshot: with output.snapshots false nothing is taken, stored or written",
          "[sim][series][snapshot]") {
  const auto dir = scratch("interval_off");
  const Scene sc = snapshot_scene(false);
  int calls = 0;
  RunControl c;
  c.snapshot_sink = [&](const Snapshot&) { ++calls; };
  const RunResult r = run_impact(sc, ball(), nullptr, &c);
  CHECK(calls == 0);
  CHECK(r.summary.snapshots == 0);
  run_impact_to_file(sc, ball(), dir / "run.h5");
  fragkit::H5Reader in(dir / "run.h5");
  CHECK_FALSE(in.has("snapshots"));
  CHECK(in.has("final/particles/position"));
  CHECK_FALSE(fs::exists(dir / "run_snapshots.xdmf"));
  CHECK_THROWS_WITH(write_snapshot_series_xdmf(dir / "x.xdmf", dir / "run.h5"),
                    Catch::Contains("run.h5") && Catch::Contains("no interval snapshots"));
}

TEST_CASE(
    "Snapshot: snapshots without a sink, or with checkpoints, are refused naming output.snapshots",
    "[sim][series][snapshot]") {
  const Scene sc = snapshot_scene(true);
  CHECK_THROWS_WITH(run_impact(sc, ball()), Catch::Contains("Scene::output.snapshots = true") &&
                                                Catch::Contains("a snapshot sink"));
  RunControl c;
  c.snapshot_sink = [](const Snapshot&) {};
  c.checkpoint_path = scratch("interval_ck") / "ck.h5";
  c.checkpoint_every = 1e-6;
  CHECK_THROWS_WITH(run_impact(sc, ball(), nullptr, &c),
                    Catch::Contains("Scene::output.snapshots = true") &&
                        Catch::Contains("false with checkpoints"));
  CHECK_FALSE(fs::exists(c.checkpoint_path));
}

TEST_CASE(
    "Snapshot: read_snapshot_state gives a snapshot back for fragsim picture, the last draws as "
    "the final state",
    "[sim][series][snapshot]") {
  const auto dir = scratch("interval_read");
  const RunResult r = run_impact_to_file(snapshot_scene(true), ball(), dir / "run.h5");
  const fragkit::H5Reader in(dir / "run.h5");
  const std::int64_t last = r.summary.snapshots - 1;
  double t = -1.0;
  const FinalState s = read_snapshot_state(in, last, &t);
  const FinalState& f = r.final_state;
  CHECK(t == r.summary.simulated_time);
  CHECK(s.x == f.x);
  CHECK(s.y == f.y);
  CHECK(s.z == f.z);
  CHECK(s.vz == f.vz);
  CHECK(s.radius == f.radius);
  CHECK(s.fragment == f.fragment);
  double total = 0.0;
  for (std::size_t i = 0; i < s.mass.size(); ++i) {
    total += s.mass[i];
    CHECK(s.mass[i] / s.mass[0] == Approx(std::pow(s.radius[i] / s.radius[0], 3)).epsilon(1e-12));
  }
  CHECK(total == Approx(1.0).epsilon(1e-12));
  PictureParams p;
  p.width = 300;
  p.views = PictureViews::both;
  CHECK(render_picture(s, p).rgb == render_picture(f, p).rgb);
  CHECK(read_snapshot_state(in, 0).fragment ==
        std::vector<std::int64_t>(f.x.size(), 0));  // one piece at the start
  CHECK_THROWS_WITH(read_snapshot_state(in, last + 1),
                    Catch::Contains("fragsim::--snapshot = " + std::to_string(last + 1)) &&
                        Catch::Contains("in [0, " + std::to_string(last) + "]"));
  CHECK_THROWS_WITH(read_snapshot_state(in, -1), Catch::Contains("fragsim::--snapshot = -1"));
}
