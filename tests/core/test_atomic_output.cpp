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
    // the result is not lost: it stays under its temporary name, which the message gives
    const std::string w = e.what();
    const auto at = w.find("kept as '");
    REQUIRE(at != std::string::npos);
    const fs::path kept = w.substr(at + 9, w.size() - at - 10);
    CHECK(fs::exists(kept));
    std::ifstream k(kept, std::ios::binary);
    CHECK(std::string((std::istreambuf_iterator<char>(k)), std::istreambuf_iterator<char>()) ==
          text);
  }
}

namespace {
// A folder in which no file can be created: a read-only one, or /sys for root (who may
// write anywhere a mode forbids).
fs::path unwritable_folder() {
  const fs::path d = fs::path(FRAGKIT_TEST_TMP) / "atomic_ro";
  fs::create_directories(d);
  fs::permissions(d, fs::perms::owner_read | fs::perms::owner_exec);
  const fs::path probe = d / "probe";
  if (!std::ofstream(probe)) return d;
  fs::remove(probe);
  return "/sys";
}
std::string refusal(const fs::path& p, bool folder) {
  try {
    if (folder)
      fragkit::check_output_folder(p, "prog", "--out");
    else
      fragkit::check_output_file(p, "prog", "--out");
  } catch (const fragkit::Error& e) {
    CHECK(e.kind() == fragkit::Error::Kind::output);
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("Output check: a writable path passes and leaves nothing behind", "[table][output]") {
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "check_ok";
  fs::remove_all(dir);
  fs::create_directories(dir);
  CHECK(refusal(dir / "t.csv", false).empty());
  CHECK(refusal(dir / "new" / "deeper" / "t.csv", false).empty());  // creatable: the writer does
  CHECK(refusal(dir / "new_folder", true).empty());
  CHECK(refusal(dir, true).empty());
  std::ofstream(dir / "old.csv") << "x";
  CHECK(refusal(dir / "old.csv", false).empty());  // replaced when the new one is complete
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator()) == 1);
}

TEST_CASE("Output check: a folder, an uncreatable folder and an unwritable one are refused",
          "[table][output][errors]") {
  const fs::path dir = fs::path(FRAGKIT_TEST_TMP) / "check_bad";
  fs::remove_all(dir);
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "file.txt") << "x";
  std::string e = refusal(dir / "sub", false);
  CHECK_THAT(e, Catch::StartsWith("prog --out: cannot write '") && Catch::Contains("sub'") &&
                    Catch::Contains("it is a folder, expected a file name"));
  e = refusal(dir / "file.txt" / "deeper" / "t.csv", false);
  CHECK_THAT(e, Catch::Contains("file.txt/deeper' cannot be created") &&
                    Catch::Contains("file.txt' is not a folder"));
  e = refusal(dir / "file.txt" / "t.csv", false);
  CHECK_THAT(e, Catch::Contains("file.txt' is not a folder"));
  const fs::path ro = unwritable_folder();
  e = refusal(ro / "t.csv", false);
  CHECK_THAT(e, Catch::Contains("t.csv") &&
                    Catch::Contains("no file can be created in the folder '" + ro.string() + "'"));
  e = refusal(ro / "new" / "t.csv", false);
  CHECK_THAT(e, Catch::Contains("cannot be created in '" + ro.string() + "'"));
  e = refusal(dir / "file.txt", true);
  CHECK_THAT(e, Catch::Contains("it exists and is not a folder"));
  e = refusal(ro, true);
  CHECK_THAT(e, Catch::Contains("no file can be created in the folder"));
  CHECK_THAT(refusal("", false), Catch::Contains("expected a file name"));
  fs::permissions(fs::path(FRAGKIT_TEST_TMP) / "atomic_ro", fs::perms::owner_all);
}
