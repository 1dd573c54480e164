// Readers refuse a file that declares more than the machine can hold, before allocating.
#include <hdf5.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "fragkit/error.hpp"
#include "fragkit/fragment_table.hpp"
#include "fragkit/memory.hpp"

namespace fs = std::filesystem;

TEST_CASE("Memory: the available memory is known and formatted for messages", "[table][memory]") {
  CHECK(fragkit::available_memory_bytes() > 1000000);  // Linux: /proc/meminfo
  CHECK(fragkit::format_bytes(8e11) == "800 GB");
  CHECK(fragkit::format_bytes(999) == "999 B");
}

TEST_CASE("HDF5 table: a dataset declared with 1e11 elements is refused, naming it and the size",
          "[table][memory][errors]") {
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "memory";
  fs::create_directories(dir);
  const fs::path path = dir / "declares_too_much.h5";
  fragkit::FragmentTable t;
  t.source = fragkit::Source::user;
  t.m0 = 1;
  t.mass = t.mass_rel = {0.1, 0.2, 0.3};
  t.sample = {0, 0, 0};
  fragkit::write_table_hdf5(t, path);
  // Replace mass_rel by a chunked dataset of 1e11 doubles with a fill value: a few kB on
  // disk, 800 GB when read.
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  REQUIRE(H5Ldelete(f, "/fragments/mass_rel", H5P_DEFAULT) >= 0);
  const hsize_t dims[1] = {100000000000ull}, chunk[1] = {1024};
  const hid_t space = H5Screate_simple(1, dims, nullptr);
  const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(plist, 1, chunk);
  const double fill = 0.5;
  H5Pset_fill_value(plist, H5T_NATIVE_DOUBLE, &fill);
  const hid_t ds =
      H5Dcreate2(f, "/fragments/mass_rel", H5T_IEEE_F64LE, space, H5P_DEFAULT, plist, H5P_DEFAULT);
  REQUIRE(ds >= 0);
  H5Dclose(ds);
  H5Pclose(plist);
  H5Sclose(space);
  H5Fclose(f);
  CHECK(fs::file_size(path) < 100000);
  CHECK_THROWS_WITH(fragkit::read_table(path),
                    Catch::Contains("declares_too_much.h5") &&
                        Catch::Contains("dataset /fragments/mass_rel (declared with 100000000000 "
                                        "elements) needs 800 GB") &&
                        Catch::Contains("of memory available"));
}
