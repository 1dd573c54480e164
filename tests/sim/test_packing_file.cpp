// Packing files: text from other tools (ids, millimetres, bond lists) and fragkit HDF5.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "fragkit/error.hpp"
#include "fragkit/hdf5_file.hpp"
#include "fragkit/sim/io/packing_file.hpp"

using namespace fragkit::sim;
namespace fs = std::filesystem;

namespace {
fs::path tmp(const std::string& name) {
  fs::create_directories(FRAGKIT_TEST_TMP);
  return fs::path(FRAGKIT_TEST_TMP) / name;
}
std::string fmt_line(int x, int y, int z) {
  return std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + " 0.5\n";
}
fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path p = tmp(name);
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST_CASE("Packing file: 'id x y z r' in millimetres with a bond list by id",
          "[sim][packing_file]") {
  const auto pk = write_text("pk_ids.xyzr",
                             "# gengeo export\n"
                             "380195 -21.5 -5.25 -1.75 0.5\n"
                             "\n"
                             "7 1 2 3 0.75   # comment\n"
                             "12,0,0,0,1.0\n");
  const auto bd = write_text("pk_ids.bonds", "7 380195 1\n12 7 1\n380195 7 0\n");
  const TextPacking t = read_packing_text(pk, 1e-3);
  REQUIRE(t.packing.size() == 3);
  CHECK(t.id == std::vector<std::int64_t>{380195, 7, 12});
  CHECK(t.packing.position[0][0] == Approx(-21.5e-3));
  CHECK(t.packing.position[1][2] == Approx(3e-3));
  CHECK(t.packing.radius[1] == Approx(0.75e-3));
  const auto b = read_bonds_text(bd, 3, t.id);
  REQUIRE(b.size() == 2);  // the reversed duplicate is merged
  CHECK((b[0].i == 0 && b[0].j == 1));
  CHECK((b[1].i == 1 && b[1].j == 2));
  const Packing p = read_packing(pk, 1e-3, bd);
  CHECK(p.bonds.size() == 2);
  CHECK(p.coordination_number() == Approx(4.0 / 3.0));
}

TEST_CASE("Packing file: 'x y z r' in metres, bonds by 0-based index", "[sim][packing_file]") {
  const auto pk = write_text("pk_plain.txt", "0 0 0 1e-3\n2e-3 0 0 1e-3\n");
  const auto bd = write_text("pk_plain.bonds", "0 1\n");
  const Packing p = read_packing(pk, 1.0, bd);
  REQUIRE(p.size() == 2);
  CHECK(p.position[1][0] == 2e-3);
  REQUIRE(p.bonds.size() == 1);
  CHECK(p.solid_fraction() == Approx(2.0 / 8.0));  // two spheres of r in a bounding sphere of 2r
}

TEST_CASE("Packing file: every malformed line is refused with the file name and line number",
          "[sim][packing_file]") {
  using Catch::Contains;
  const auto cols = write_text("bad_cols.txt", "0 0 0 1\n1 1 1\n");
  CHECK_THROWS_WITH(read_packing_text(cols), Contains("bad_cols.txt") && Contains("line 2") &&
                                                 Contains("expected 4 columns"));
  const auto first = write_text("bad_first.txt", "# x y\n1 2\n");
  CHECK_THROWS_WITH(
      read_packing_text(first),
      Contains("line 2") && Contains("expected 4 columns (x y z r) or 5 (id x y z r), found 2"));
  const auto num = write_text("bad_num.txt", "0 0 0 1\n0 abc 0 1\n");
  CHECK_THROWS_WITH(read_packing_text(num), Contains("line 2: y = 'abc' is not a finite number"));
  const auto rad = write_text("bad_rad.txt", "0 0 0 -1\n");
  CHECK_THROWS_WITH(read_packing_text(rad), Contains("line 1: radius -1 must be > 0"));
  const auto dup = write_text("bad_dup.txt", "5 0 0 0 1\n5 1 1 1 1\n");
  CHECK_THROWS_WITH(read_packing_text(dup), Contains("line 2: id 5 already used on line 1"));
  const auto empty = write_text("bad_empty.txt", "# nothing\n");
  CHECK_THROWS_WITH(read_packing_text(empty), Contains("no particles"));
  CHECK_THROWS_WITH(read_packing_text(tmp("does_not_exist.xyzr")),
                    Contains("does_not_exist.xyzr") && Contains("file does not exist"));
  CHECK_THROWS_WITH(read_packing_text(empty, 0.0), Contains("length_unit = 0"));

  const std::vector<std::int64_t> ids = {10, 11};
  const auto bid = write_text("bad_bond_id.bonds", "10 11\n10 99\n");
  CHECK_THROWS_WITH(
      read_bonds_text(bid, 2, ids),
      Contains("bad_bond_id.bonds") && Contains("line 2: particle id 99 is not in the packing"));
  const auto bix = write_text("bad_bond_ix.bonds", "0 2\n");
  CHECK_THROWS_WITH(read_bonds_text(bix, 2), Contains("line 1: index 2 outside [0, 2)"));
  const auto bself = write_text("bad_bond_self.bonds", "1 1\n");
  CHECK_THROWS_WITH(read_bonds_text(bself, 2), Contains("line 1: particle 1 bonded to itself"));
  const auto bcol = write_text("bad_bond_cols.bonds", "0 1\n0 1 2 3\n");
  CHECK_THROWS_WITH(read_bonds_text(bcol, 2),
                    Contains("line 2: expected 'i j' or 'i j tag', found 4 columns"));
  const auto bint = write_text("bad_bond_int.bonds", "0 1.5\n");
  CHECK_THROWS_WITH(read_bonds_text(bint, 2), Contains("line 1: '1.5' is not an integer"));
}

TEST_CASE("Packing file: HDF5 round trip is exact", "[sim][packing_file]") {
  Packing p;
  p.position = {{0, 0, 0}, {1e-3, 2e-3, -3e-3}, {0.5e-3, 0.25e-3, 1e-4}};
  p.radius = {1e-4, 2e-4, 1.5e-4};
  p.bonds = {{0, 1}, {1, 2}};
  p.seed = 42;
  p.origin = "test";
  const auto path = tmp("pk_roundtrip.h5");
  write_packing_hdf5(p, path);
  const Packing q = read_packing(path);  // dispatch by the HDF5 signature
  CHECK(q.position == p.position);
  CHECK(q.radius == p.radius);
  REQUIRE(q.bonds.size() == 2);
  CHECK((q.bonds[1].i == 1 && q.bonds[1].j == 2));
  CHECK(q.seed == 42);
  CHECK(q.origin == "test");
  const fragkit::H5Reader in(path);
  CHECK(in.attribute_double("/packing", "coordination_number").value() == Approx(4.0 / 3.0));
}

TEST_CASE("Packing file: an HDF5 file without /packing or with bad bonds is refused",
          "[sim][packing_file]") {
  const auto path = tmp("pk_nopacking.h5");
  {
    fragkit::H5Writer w(path);
    const std::vector<double> x = {1, 2};
    w.write("other/x", std::span<const double>(x));
  }
  CHECK_THROWS_WITH(read_packing_hdf5(path),
                    Catch::Contains("dataset /packing/position is missing"));
  Packing p;
  p.position = {{0, 0, 0}, {1, 0, 0}};
  p.radius = {0.5, 0.5};
  p.bonds = {{0, 5}};
  const auto bad = tmp("pk_badbond.h5");
  write_packing_hdf5(p, bad);
  CHECK_THROWS_WITH(read_packing_hdf5(bad),
                    Catch::Contains("bond 0 = (0, 5): expected 0 <= i < j < 2"));
}

TEST_CASE("Packing file: the cache path is a stable hash of the sample parameters",
          "[sim][packing_file]") {
  SampleParams a;
  a.cache_dir = "/tmp/c";
  SampleParams b = a;
  CHECK(packing_cache_path(a) == packing_cache_path(b));
  b.size_spread = 0.04;
  CHECK(packing_cache_path(a) != packing_cache_path(b));
  b = a;
  b.density = 2000;  // density does not change the geometry
  CHECK(packing_cache_path(a) == packing_cache_path(b));
  CHECK(packing_cache_path(a).parent_path() == "/tmp/c");
  CHECK(packing_cache_key(a).find("target_particles=2000") != std::string::npos);
  // the bonding rule is part of the key; the unused parameter of a rule is not
  b = a;
  b.touching_gap = 0.01;  // ignored by the delaunay rule
  CHECK(packing_cache_key(b) == packing_cache_key(a));
  b.bonding = BondingRule::touching;
  CHECK(packing_cache_key(b) != packing_cache_key(a));
  CHECK(packing_cache_key(b).find("bonding=touching touching_gap=0.01") != std::string::npos);
  SampleParams c = b;
  c.bond_length_factor = 1.2;  // ignored by the touching rule
  CHECK(packing_cache_key(c) == packing_cache_key(b));
  c.touching_gap = 0.02;
  CHECK(packing_cache_path(c) != packing_cache_path(b));
  // the packer's gas fraction: in the key only when not the default (older keys stay valid)
  CHECK(packing_cache_key(a).find("packer_start_fraction") == std::string::npos);
  b = a;
  b.packer_start_fraction = 0.635;
  CHECK(packing_cache_key(b).find("packer_start_fraction=0.63500000000000001") !=
        std::string::npos);
  CHECK(packing_cache_path(b) != packing_cache_path(a));
}

TEST_CASE("Packing: solid fraction within a ball uses exact lens volumes", "[sim][packing]") {
  Packing one;
  one.position = {{0, 0, 0}};
  one.radius = {1.0};
  CHECK(one.solid_fraction_within(2.0) == Approx(1.0 / 8.0));  // whole sphere inside
  CHECK(one.solid_fraction_within(0.5) == Approx(1.0));        // ball inside the sphere
  CHECK(one.solid_fraction() == Approx(1.0));
  // Two spheres of radius R centred on the ball's surface: each lens of two equal spheres
  // at distance R is 5 pi R^3 / 12, so the fraction is 2 (5/12) / (4/3) = 0.625.
  Packing two;
  two.position = {{-1, 0, 0}, {1, 0, 0}};
  two.radius = {1.0, 1.0};
  CHECK(two.solid_fraction_within(1.0) == Approx(0.625));
  CHECK(two.solid_fraction_within(0.0) == 0.0);
  CHECK(two.solid_fraction_within(10.0) == Approx(2.0 / 1000.0));
  CHECK(two.solid_fraction() == Approx(2.0 / 8.0));
}

#include "fragkit/sim/packer.hpp"

TEST_CASE("Packing file: a scene's packing_file without bonds is bonded along Delaunay edges",
          "[sim][packing_file]") {
  // 3 x 3 x 3 cubic lattice in millimetres, touching spheres: 3 n^2 (n-1) = 54 lattice bonds.
  std::string text;
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 3; ++x) text += fmt_line(x, y, z);
  const auto path = write_text("lattice_mm.xyzr", text);
  SampleParams s;
  s.packing_file = path.string();
  s.bond_length_factor = 1.2;
  s.packing_length_unit = 1e-3;
  PackReport rep;
  const Packing p = load_sample(s, &rep);
  REQUIRE(p.size() == 27);
  CHECK(p.bonds.size() == 54);
  CHECK(p.position[26][2] == Approx(2e-3));
  CHECK(rep.coordination_number == Approx(4.0));
  // with a bond file, those bonds are used instead
  const auto bonds = write_text("lattice_mm.bonds", "0 1\n1 2\n");
  s.bond_file = bonds.string();
  CHECK(load_sample(s).bonds.size() == 2);
  s.packing_file = (fs::path(FRAGKIT_TEST_TMP) / "no_such_packing.xyzr").string();
  CHECK_THROWS_WITH(load_sample(s), Catch::Contains("no_such_packing.xyzr") &&
                                        Catch::Contains("file does not exist"));
}
