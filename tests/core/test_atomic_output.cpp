#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fragkit/atomic_output.hpp"
#include "fragkit/error.hpp"

namespace fs = std::filesystem;

TEST_CASE("AtomicOutput: the final name appears only after commit", "[table][output]") {
  fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "atomic";
  fs::remove_all(dir);
  fs::path final = dir / "sub" / "out.txt";
  {
    fragkit::AtomicOutput out(final);
    std::ofstream(out.temp_path()) << "hello";
    CHECK_FALSE(fs::exists(final));
    out.commit();
  }
  CHECK(fs::exists(final));
  std::ifstream in(final);
  std::string s;
  in >> s;
  CHECK(s == "hello");
  CHECK(std::distance(fs::directory_iterator(dir / "sub"), fs::directory_iterator()) == 1);
}

TEST_CASE("AtomicOutput: an abandoned output leaves nothing behind", "[table][output]") {
  fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "atomic2";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::path final = dir / "out.txt";
  std::ofstream(final) << "old";
  try {
    fragkit::AtomicOutput out(final);
    std::ofstream(out.temp_path()) << "half-written";
    throw std::runtime_error("simulated failure");
  } catch (const std::runtime_error&) {
  }
  std::ifstream in(final);
  std::string s;
  in >> s;
  CHECK(s == "old");  // the previous complete file is kept
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
}

TEST_CASE("AtomicOutput: commit without writing is an error naming the file", "[table][output]") {
  fragkit::AtomicOutput out(fs::path(FRAGKIT_TEST_TMP) / "atomic3" / "x.h5");
  CHECK_THROWS_WITH(out.commit(),
                    Catch::Contains("x.h5") && Catch::Contains("nothing was written"));
}

TEST_CASE("AtomicOutput: write_file_atomically writes exactly the bytes and names a bad path",
          "[table]") {
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "atomic_text";
  fs::remove_all(dir);
  const std::string text("a,b\n1,2\n\0tail", 13);
  fragkit::write_file_atomically(dir / "t.csv", text, "test");
  std::ifstream f(dir / "t.csv", std::ios::binary);
  const std::string back((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  CHECK(back == text);
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) ==
        1);  // no temporary left
  fs::create_directories(dir / "is_a_dir");
  try {
    fragkit::write_file_atomically(dir / "is_a_dir", text, "test");
    FAIL("no error");
  } catch (const fragkit::Error& e) {
    CHECK(std::string(e.what()).find("is_a_dir") != std::string::npos);
  }
}
