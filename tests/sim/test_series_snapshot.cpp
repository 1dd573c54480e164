#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/snapshot_xdmf.hpp"
#include "fragkit/sim/sweep.hpp"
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

TEST_CASE("Snapshot: XDMF + HDF5 of a final state with particles and beam states", "[sim][series]") {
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
  CHECK_THAT(x, Catch::Contains("TopologyType=\"Polyline\" NumberOfElements=\"2\" NodesPerElement=\"2\""));
  CHECK_THAT(x, Catch::Contains("Dimensions=\"3 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
                                "final.h5:/particles/position<"));
  CHECK_THAT(x, Catch::Contains("Name=\"velocity\" AttributeType=\"Vector\""));
  CHECK_THAT(x, Catch::Contains("final.h5:/beams/state"));
}

TEST_CASE("Snapshot: VTK PolyData files of particles (vertices) and beams (lines with state)", "[sim][series]") {
  const auto dir = scratch("snapshot_vtp");
  write_final_state_vtp(three(), dir / "final");
  const auto p = read(dir / "final_particles.vtp"), b = read(dir / "final_beams.vtp");
  CHECK_THAT(p, Catch::Contains("NumberOfPoints=\"3\" NumberOfVerts=\"3\""));
  CHECK_THAT(p, Catch::Contains("Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n1 0 -4 2 0 -5 3 0 -6\n"));
  CHECK_THAT(p, Catch::Contains("Name=\"fragment\" format=\"ascii\">\n0 1 1\n"));
  CHECK_THAT(b, Catch::Contains("NumberOfLines=\"2\""));
  CHECK_THAT(b, Catch::Contains("Name=\"state\" format=\"ascii\">\n0 2\n"));
  CHECK_THAT(b, Catch::Contains("Name=\"connectivity\" format=\"ascii\">\n0 1 1 2\n"));
  CHECK_THAT(b, Catch::Contains("Name=\"offsets\" format=\"ascii\">\n2 4\n"));
}

TEST_CASE("Snapshot: inconsistent final states are refused naming the column", "[sim][series]") {
  const auto dir = scratch("snapshot_bad");
  CHECK_THROWS_WITH(write_final_state_xdmf(FinalState{}, dir / "a.xdmf"), Catch::Contains("no final state"));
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

TEST_CASE("Snapshot: a sweep with final_state_dir writes one snapshot per impact", "[sim][series]") {
  const auto dir = scratch("snapshot_sweep");
  SweepParams p;
  p.velocities = {40, 60};
  p.realizations = 1;
  p.final_state_dir = dir;
  series_fake::Counters c;
  auto r = run_sweep(Scene{}, "S", p, series_fake::impact_function(c), series_fake::packing_function(c));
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
