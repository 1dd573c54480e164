// Run file: a synthetic RunResult written and read back dataset by dataset.
#include <catch2/catch.hpp>
#include <filesystem>

#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/packing_file.hpp"
#include "fragkit/sim/io/run_file.hpp"
#include "fragkit/sim/scene_file.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {

Packing three_particles() {
  Packing p;
  p.position = {{0, 0, 1e-3}, {1e-3, 0, 1e-3}, {0, 1e-3, 1e-3}};
  p.radius = {5e-4, 5e-4, 5e-4};
  p.bonds = {{0, 1}, {0, 2}};
  return p;
}

RunResult synthetic_result() {
  RunResult r;
  auto& t = r.fragments;
  t.mass = {2e-7, 1e-7};
  t.m0 = 3e-7;
  t.mass_rel = {2.0 / 3.0, 1.0 / 3.0};
  t.sample = {0, 0};
  t.n_particles = {2, 1};
  t.velocity = {{0, 0, 10}, {1, 0, -2}};
  t.phi = {0.1, 2.5};
  t.source = fragkit::Source::simulation;
  t.detection_limit = 1e-7;
  t.program = "fragsim";
  auto& s = r.series;
  s.step = {0, 10};
  s.time = {0, 1e-7};
  s.kinetic_translational = {1.0, 0.5};
  s.kinetic_rotational = {0, 0.1};
  s.beam_elastic = {0, 0.2};
  s.contact_elastic = {0, 0.1};
  s.dissipated = {0, 0.05};
  s.broken_beam_energy = {0, 0.05};
  s.broken = {0, 1};
  s.healed = {0, 0};
  s.wall_force = {0, 12.5};
  auto& b = r.bond_log;
  b.time = {5e-8};
  b.step = {5};
  b.i = {0};
  b.j = {2};
  b.x = {0};
  b.y = {5e-4};
  b.z = {1e-3};
  b.kind = {static_cast<std::int8_t>(BondEventKind::broken_bending)};
  auto& f = r.final_state;
  f.x = {0, 1e-3, 0};
  f.y = {0, 0, 2e-3};
  f.z = {1e-3, 1e-3, 1e-3};
  f.vx = {0, 0, 1};
  f.vy = {0, 0, 0};
  f.vz = {10, 10, -2};
  f.qw = {1, 1, 1};
  f.qx = f.qy = f.qz = {0, 0, 0};
  f.wx = f.wy = {0, 0, 0};
  f.wz = {0, 0, 3};
  f.radius = {5e-4, 5e-4, 5e-4};
  f.mass = {1e-7, 1e-7, 1e-7};
  f.fragment = {0, 0, 1};
  f.beam_i = {0, 0};
  f.beam_j = {1, 2};
  f.beam_intact = {1, 0};
  f.beam_rest_length = {1e-3, 1e-3};
  f.beam_heal_count = {0, 0};
  auto& m = r.summary;
  m.steps = 10;
  m.simulated_time = 1e-7;
  m.wall_time = 0.5;
  m.time_step = 1e-8;
  m.stable_time_step = 5e-8;
  m.stop_reason = StopReason::quiet;
  m.quiet_window_steps = 1000;
  m.quiet_window_time = 1e-5;
  m.quiet_counts = "openings";
  m.quiet_steps_at_end = 1000;
  m.energy_input = 1.0;
  m.energy_error = 1e-4;
  m.beams_initial = 2;
  m.broken = 1;
  m.particles = 3;
  m.threads = 2;
  m.integrator = "velocity_verlet";
  return r;
}

fs::path tmp(const std::string& name) {
  fs::create_directories(FRAGKIT_TEST_TMP);
  return fs::path(FRAGKIT_TEST_TMP) / name;
}

}  // namespace

TEST_CASE("Run file: every group round-trips through HDF5", "[sim][run_file]") {
  Scene scene = default_scene();
  scene.name = "synthetic";
  const Packing p = three_particles();
  const RunResult r = synthetic_result();
  const fs::path path = tmp("run_roundtrip.h5");
  write_run_file(path, scene, p, r);
  const fragkit::H5Reader in(path);

  const Scene back = parse_scene(in.read_string("scene"));
  CHECK(back.name == "synthetic");
  CHECK(*back.healing.healing_time == 0.0);

  const Packing q = read_packing_group(in);
  CHECK(q.position == p.position);
  CHECK(q.bonds.size() == 2);

  CHECK(in.dims("final/particles/position") == std::vector<std::size_t>{3, 3});
  CHECK(in.read_doubles("final/particles/position")[7] == 2e-3);  // row 2, y
  CHECK(in.dims("final/particles/orientation") == std::vector<std::size_t>{3, 4});
  CHECK(in.read_doubles("final/particles/angular_velocity")[8] == 3.0);
  CHECK(in.read_ints("final/particles/fragment") == std::vector<std::int64_t>{0, 0, 1});
  CHECK(in.read_ints("final/beams/pairs") == std::vector<std::int64_t>{0, 1, 0, 2});
  CHECK(in.read_ints("final/beams/intact") == std::vector<std::int64_t>{1, 0});

  const auto t = fragkit::read_table_group(in);
  CHECK(t.mass == r.fragments.mass);
  CHECK(t.source == fragkit::Source::simulation);
  CHECK(t.m0 == 3e-7);

  CHECK(in.read_doubles("time_series/wall_force") == std::vector<double>{0, 12.5});
  CHECK(in.read_ints("time_series/broken") == std::vector<std::int64_t>{0, 1});
  CHECK(in.read_ints("bond_log/kind") == std::vector<std::int64_t>{1});
  CHECK(in.read_doubles("bond_log/position") == std::vector<double>{0, 5e-4, 1e-3});

  const RunSummary s = read_run_summary(in);
  CHECK(s.steps == 10);
  CHECK(s.stop_reason == StopReason::quiet);
  CHECK(s.quiet_window_steps == 1000);
  CHECK(s.quiet_window_time == 1e-5);
  CHECK(s.quiet_counts == "openings");
  CHECK(s.quiet_steps_at_end == 1000);
  CHECK(s.stable_time_step == 5e-8);
  CHECK(s.integrator == "velocity_verlet");
  CHECK(s.threads == 2);

  // fragfit reads the run file as a fragment table (HDF5 by signature)
  CHECK(fragkit::read_table(path).size() == 2);

  const std::string report = run_file_report(path);
  CHECK(report.find("fragments     2") != std::string::npos);
  CHECK(report.find("largest       2e-07 kg  (0.6667 m0)") != std::string::npos);
  CHECK(report.find("second        1e-07 kg  (0.3333 m0)") != std::string::npos);
  CHECK(report.find("stop: quiet") != std::string::npos);
  CHECK(report.find("stop rule     quiet window full: window 1000 steps = 10 us without openings "
                    "(largest fragment off the wall), 1000 counted at the end") !=
        std::string::npos);
  CHECK(report.find("sample        coordination 1.3333") != std::string::npos);
}

TEST_CASE("Run file: only what [output] asks for is written", "[sim][run_file]") {
  Scene scene = default_scene();
  scene.output.time_series = false;
  scene.output.bond_log = false;
  scene.output.final_state = false;
  const fs::path path = tmp("run_minimal.h5");
  write_run_file(path, scene, three_particles(), synthetic_result());
  const fragkit::H5Reader in(path);
  CHECK_FALSE(in.has("time_series"));
  CHECK_FALSE(in.has("bond_log"));
  CHECK_FALSE(in.has("final"));
  CHECK(in.has("fragments/mass"));
  CHECK(in.has("packing/position"));
}

TEST_CASE("Run file: no partial file is left when writing fails, and non-run files are refused",
          "[sim][run_file]") {
  RunResult bad = synthetic_result();
  bad.fragments.mass_rel = {0.5, 0.5};  // inconsistent with mass / m0: the table writer refuses
  const fs::path path = tmp("run_failed.h5");
  fs::remove(path);
  CHECK_THROWS(write_run_file(path, default_scene(), three_particles(), bad));
  CHECK_FALSE(fs::exists(path));
  for (const auto& e : fs::directory_iterator(path.parent_path()))
    CHECK(e.path().filename().string().rfind("run_failed.h5.tmp", 0) != 0);

  const fs::path pk = tmp("run_not_a_run.h5");
  write_packing_hdf5(three_particles(), pk);
  CHECK_THROWS_WITH(run_file_report(pk), Catch::Contains("not a fragsim run file"));
  CHECK_THROWS_WITH(run_file_report(tmp("no_such_run.h5")), Catch::Contains("file does not exist"));
}
