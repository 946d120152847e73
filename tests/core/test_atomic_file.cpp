#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace graspcue {
namespace {
namespace fs = std::filesystem;

fs::path temp_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("graspcue_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(AtomicFile, WritesAndOverwritesWithoutLeftovers) {
  fs::path d = temp_dir("atomic");
  write_file_atomic(d / "a.txt", "first");
  write_file_atomic(d / "a.txt", "second, longer");
  EXPECT_EQ(read_file(d / "a.txt", "test"), "second, longer");
  int n = 0;
  for (auto& e : fs::directory_iterator(d)) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 1) << "temporary files must not be left behind";
  fs::remove_all(d);
}

TEST(AtomicFile, MissingFolderIsRunFailureNamingThePath) {
  fs::path p = fs::temp_directory_path() / "graspcue_no_such_dir_xyz" / "out.txt";
  try {
    write_file_atomic(p, "x");
    FAIL() << "expected RunFailure";
  } catch (const RunFailure& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
}

TEST(AtomicFile, FailedWriteLeavesOldContent) {
  if (::geteuid() == 0) {
    // root ignores permission bits; use /dev/full instead, which fails every write with ENOSPC.
    ASSERT_THROW(write_file_atomic("/dev/full/x", "data"), RunFailure);
    return;
  }
  fs::path d = temp_dir("ro");
  write_file_atomic(d / "a.txt", "old");
  ::chmod(d.c_str(), 0555);
  EXPECT_THROW(write_file_atomic(d / "a.txt", "new"), RunFailure);
  ::chmod(d.c_str(), 0755);
  EXPECT_EQ(read_file(d / "a.txt", "test"), "old");
  fs::remove_all(d);
}

TEST(AtomicFile, CheckOutputPath) {
  fs::path d = temp_dir("check");
  EXPECT_NO_THROW(check_output_path(d / "x.png", "--out"));
  EXPECT_THROW(check_output_path(d, "--out"), BadInput);                   // a folder
  EXPECT_THROW(check_output_path(d / "no" / "x.png", "--out"), BadInput);  // missing folder
  EXPECT_THROW(check_output_path("", "--out"), BadInput);
  try {
    check_output_path(d / "no" / "x.png", "--mask");
  } catch (const BadInput& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--mask", 0), 0u) << "message starts with the flag";
  }
  fs::remove_all(d);
}

TEST(AtomicFile, ReadFileErrors) {
  EXPECT_THROW(read_file("/nonexistent/file.toml", "CONFIG"), BadInput);
  EXPECT_THROW(read_file(fs::temp_directory_path(), "CONFIG"), BadInput);
}

}  // namespace
}  // namespace graspcue
