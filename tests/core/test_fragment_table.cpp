#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <limits>

#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/hdf5_file.hpp"

using fragkit::Error;
using fragkit::FragmentTable;
namespace fs = std::filesystem;

namespace {

fs::path tmp(const std::string& name) {
  fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "table";
  fs::create_directories(dir);
  return dir / name;
}

void write_text(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

FragmentTable imaging_table() {
  FragmentTable t;
  t.source = fragkit::Source::experiment;
  t.m0 = 3.0159289474462014e-05;  // a 4 mm PP sphere [kg]
  t.detection_limit = 1.234567890123e-12;
  t.mass = {1.5e-6, 3.25e-7, 1.0 / 3.0 * 1e-8, 2.2e-10};
  for (double m : t.mass) t.mass_rel.push_back(m / t.m0);
  t.sample = {0, 0, 1, 1};
  t.sample_names = {"scan_a", "scan,b"};
  t.label = {1, 2, 1, 7};
  t.area_px = {1200, 300, 12, 1};
  t.area_m2 = {1200 * 1.79e-9, 300 * 1.79e-9, 12 * 1.79e-9, 1.79e-9};
  t.cx_px = {10.5, 200.25, 3.0, 0.0};
  t.cy_px = {4.0, 5.125, 6.0, 1e-3};
  t.sqrt_I1_I2 = {1.0, 1.9, 2.5, 1.0};
  t.touches_border = {0, 1, 0, 1};
  t.program = "fragscan";
  t.configuration = "dpi = 600\nthreshold = auto";
  return t;
}

FragmentTable simulation_table() {
  FragmentTable t;
  t.source = fragkit::Source::simulation;
  t.m0 = 1.0e-3;
  t.detection_limit = 1e-7;
  t.mass = {9e-4, 5e-5, 4e-5, 1e-5};
  for (double m : t.mass) t.mass_rel.push_back(m / t.m0);
  t.sample = {0, 0, 0, 0};
  t.n_particles = {9000, 500, 400, 100};
  t.velocity = {{{0.1, -0.2, 3.0}}, {{1.0 / 3.0, 2.0, -1.0}}, {{0, 0, 0}}, {{-5, 4, 1e-9}}};
  t.phi = {0.1, 1.2, 0.0, 3.0};
  return t;
}

void require_equal(const FragmentTable& a, const FragmentTable& b) {
  CHECK(a.mass == b.mass);
  CHECK(a.mass_rel == b.mass_rel);
  CHECK(a.sample == b.sample);
  CHECK(a.label == b.label);
  CHECK(a.area_px == b.area_px);
  CHECK(a.area_m2 == b.area_m2);
  CHECK(a.cx_px == b.cx_px);
  CHECK(a.cy_px == b.cy_px);
  CHECK(a.sqrt_I1_I2 == b.sqrt_I1_I2);
  CHECK(a.touches_border == b.touches_border);
  CHECK(a.n_particles == b.n_particles);
  CHECK(a.velocity == b.velocity);
  CHECK(a.phi == b.phi);
  CHECK(a.sample_names == b.sample_names);
  CHECK(a.source == b.source);
  CHECK(a.m0 == b.m0);
  CHECK(a.detection_limit == b.detection_limit);
  CHECK(a.program == b.program);
  CHECK(a.configuration == b.configuration);
}

}  // namespace

TEST_CASE("Table: HDF5 write and read round-trip exactly", "[table]") {
  for (auto t : {imaging_table(), simulation_table()}) {
    auto p = tmp("roundtrip.h5");
    fragkit::write_table_hdf5(t, p);
    auto back = fragkit::read_table(p);
    require_equal(t, back);
  }
}

TEST_CASE("Table: CSV write and read round-trip exactly", "[table]") {
  for (auto t : {imaging_table(), simulation_table()}) {
    auto p = tmp("roundtrip.csv");
    fragkit::write_table_csv(t, p);
    auto back = fragkit::read_table(p);
    require_equal(t, back);
  }
}

TEST_CASE("Table: CSV header of an imaging table starts with the issue's columns", "[table]") {
  auto p = tmp("header.csv");
  fragkit::write_table_csv(imaging_table(), p);
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line) && line[0] == '#') {
  }
  CHECK(line == "image,label,area_px,area_m2,cx,cy,sqrt_I1_I2,touches_border,mass,mass_rel,sample");
}

TEST_CASE("Table: plain text, one mass a line, with comments and attributes", "[table]") {
  auto p = tmp("masses.txt");
  write_text(p,
             "# my masses\n# m0: 2.0\n# detection_limit: 0.01\n1.0\n\n 0.5 \n2e-1\n# trailing\n");
  auto t = fragkit::read_table(p);
  REQUIRE(t.size() == 3);
  CHECK(t.mass == std::vector<double>{1.0, 0.5, 0.2});
  CHECK(t.mass_rel[0] == 0.5);
  CHECK(t.m0 == 2.0);
  CHECK(t.detection_limit_rel() == Approx(0.005));
  CHECK(t.source == fragkit::Source::user);
}

TEST_CASE("Table: a CSV with only mass_rel gets mass = mass_rel * m0", "[table]") {
  auto p = tmp("rel.csv");
  write_text(p, "# m0: 4\nmass_rel,comment\n0.25,big\n0.125,small\n");
  auto t = fragkit::read_table(p);
  CHECK(t.mass == std::vector<double>{1.0, 0.5});
  CHECK(t.sample == std::vector<std::int64_t>{0, 0});
}

TEST_CASE("Table: append shifts sample ids and keeps names", "[table]") {
  auto a = imaging_table();
  a.append(imaging_table());
  CHECK(a.size() == 8);
  CHECK(a.sample_count() == 4);
  CHECK(a.sample[4] == 2);
  CHECK(a.sample_names.size() == 4);
  CHECK(a.sample_names[3] == "scan,b");
  auto one = a.select_sample(3);
  CHECK(one.size() == 2);
  CHECK(one.mass[1] == 2.2e-10);
  CHECK_THROWS_WITH(a.append(simulation_table()),
                    Catch::Contains("cannot append a 'simulation' table"));
}

TEST_CASE("Table: bad files give errors naming the file and the problem", "[table][errors]") {
  using Catch::Contains;
  SECTION("missing file") {
    CHECK_THROWS_WITH(fragkit::read_table(tmp("nope.h5")),
                      Contains("nope.h5") && Contains("file does not exist"));
  }
  SECTION("a directory") { CHECK_THROWS_WITH(fragkit::read_table(tmp("")), Contains("directory")); }
  SECTION("empty text file") {
    auto p = tmp("empty.txt");
    write_text(p, "# nothing here\n\n");
    CHECK_THROWS_WITH(fragkit::read_table(p), Contains("empty.txt") && Contains("empty sample"));
  }
  SECTION("negative, zero and NaN masses in text") {
    for (std::string bad : {"-1", "0", "nan", "inf"}) {
      auto p = tmp("bad.txt");
      write_text(p, "1.0\n" + bad + "\n");
      CHECK_THROWS_WITH(fragkit::read_table(p), Contains("bad.txt") && Contains("line 2") &&
                                                    Contains("not a finite mass > 0"));
    }
  }
  SECTION("garbage in text") {
    auto p = tmp("garbage.txt");
    write_text(p, "1.0\n2.0 kg\n");
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("line 2") && Contains("expected one mass per line"));
  }
  SECTION("CSV without a mass column") {
    auto p = tmp("nomass.csv");
    write_text(p, "area,label\n1,2\n");
    CHECK_THROWS_WITH(fragkit::read_table(p), Contains("no 'mass' or 'mass_rel' column"));
  }
  SECTION("CSV with a short row") {
    auto p = tmp("short.csv");
    write_text(p, "mass,sample\n1,0\n2\n");
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("line 3") && Contains("1 fields, expected 2"));
  }
  SECTION("CSV with a non-number in a known column") {
    auto p = tmp("text.csv");
    write_text(p, "mass,sample\n1,zero\n");
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("column 'sample'") && Contains("'zero' is not a number"));
  }
  SECTION("CSV with NaN mass") {
    auto p = tmp("nan.csv");
    write_text(p, "mass\n1\nnan\n");
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("column 'mass' row 1") && Contains("not a finite mass"));
  }
  SECTION("CSV with inconsistent mass and mass_rel") {
    auto p = tmp("inconsistent.csv");
    write_text(p, "# m0: 2\nmass,mass_rel\n1,0.5\n1,0.6\n");
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("column 'mass_rel' row 1") && Contains("differs from mass/m0"));
  }
  SECTION("HDF5 without /fragments") {
    auto p = tmp("other.h5");
    {
      fragkit::H5Writer w(p);
      std::vector<double> x{1, 2};
      w.write("something/else", x);
    }
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("other.h5") && Contains("no group '/fragments'"));
  }
  SECTION("HDF5 with a missing dataset") {
    auto p = tmp("nosample.h5");
    {
      fragkit::H5Writer w(p);
      std::vector<double> x{1, 2};
      w.write("fragments/mass", x);
      w.write("fragments/mass_rel", x);
      w.attribute("fragments", "m0", 1.0);
    }
    CHECK_THROWS_WITH(fragkit::read_table(p), Contains("missing dataset /fragments/sample"));
  }
  SECTION("HDF5 with a dataset of the wrong type") {
    auto p = tmp("wrongtype.h5");
    {
      fragkit::H5Writer w(p);
      std::vector<std::int64_t> k{1, 2};
      std::vector<double> x{1, 2};
      w.write("fragments/mass", k);
      w.write("fragments/mass_rel", x);
      w.write("fragments/sample", k);
      w.attribute("fragments", "m0", 1.0);
    }
    CHECK_THROWS_WITH(fragkit::read_table(p), Contains("/fragments/mass has the wrong type"));
  }
  SECTION("HDF5 with a dataset of the wrong length") {
    auto p = tmp("wronglen.h5");
    {
      fragkit::H5Writer w(p);
      std::vector<std::int64_t> k{0};
      std::vector<double> x{1, 2};
      w.write("fragments/mass", x);
      w.write("fragments/mass_rel", x);
      w.write("fragments/sample", k);
      w.attribute("fragments", "m0", 1.0);
    }
    CHECK_THROWS_WITH(fragkit::read_table(p),
                      Contains("column 'sample' has 1 entries, expected 2"));
  }
  SECTION("truncated HDF5") {
    auto p = tmp("full.h5");
    fragkit::write_table_hdf5(simulation_table(), p);
    auto size = fs::file_size(p);
    auto q = tmp("truncated.h5");
    fs::copy_file(p, q, fs::copy_options::overwrite_existing);
    fs::resize_file(q, size / 3);
    CHECK_THROWS_WITH(fragkit::read_table(q), Contains("truncated.h5"));
  }
}

TEST_CASE("Table: validate names the column, row and value", "[table][errors]") {
  using Catch::Contains;
  auto t = simulation_table();
  t.mass[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(t.validate("here"), Contains("here") && Contains("column 'mass' row 2"));
  t = simulation_table();
  t.phi.pop_back();
  CHECK_THROWS_WITH(t.validate("here"), Contains("column 'phi' has 3 entries, expected 4"));
  t = simulation_table();
  t.m0 = 0;
  CHECK_THROWS_WITH(t.validate("here"), Contains("'m0' = 0"));
  FragmentTable empty;
  CHECK_THROWS_WITH(empty.validate("x.h5"), Contains("empty sample"));
  CHECK_THROWS_AS(fragkit::write_table_hdf5(empty, tmp("never.h5")), Error);
  CHECK_FALSE(fs::exists(tmp("never.h5")));
}
