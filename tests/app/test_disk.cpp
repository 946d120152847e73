// Disk and I/O errors (issue 8, item 2): an experiment into a full disk (a tiny tmpfs) ends with
// exit 1 and one line naming the path, leaves no half-written or temporary file behind, and
// `--resume` after freeing space ends with exactly the files of a run on a normal disk. Output
// folders that cannot be created at all fail with one line too.
//
// Mounting needs root; without it the test fails, GRASPCUE_NO_MOUNT=1 skips it explicitly.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../support/run_binary.h"

namespace {
namespace fs = std::filesystem;
using graspcue::testing::count_lines;
using graspcue::testing::ProcessResult;
using graspcue::testing::run_binary;
using graspcue::testing::slurp;

// The small configuration of test_experiment: two objects, 3 scenes each, training state,
// native grasps, the report with its plots (gnuplot).
const std::vector<std::string> kSmall = {"--set", "scene.objects=[\"box\",\"triangle\"]",
                                         "--set", "scene.trials_per_object=3",
                                         "--set", "render.spp=2",
                                         "--set", "render.width=160",
                                         "--set", "render.height=120",
                                         "--set", "render.view_width_m=0.16"};

std::vector<std::string> experiment(const fs::path& out, bool resume) {
  std::vector<std::string> args = {"experiment", "--out", out.string()};
  if (resume) args.push_back("--resume");
  args.insert(args.end(), kSmall.begin(), kSmall.end());
  return args;
}

bool skip_requested() {
  const char* v = std::getenv("GRASPCUE_NO_MOUNT");
  return v != nullptr && std::string(v) == "1";
}

fs::path fresh_dir(const std::string& name) {
  fs::path d =
      fs::temp_directory_path() / ("graspcue_disk_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A tmpfs of a given size on a folder; unmounted (and the folder removed) when destroyed.
class Tmpfs {
 public:
  Tmpfs(fs::path dir, size_t bytes, unsigned long flags = 0) : dir_(std::move(dir)) {
    const std::string opts = "size=" + std::to_string(bytes) + ",mode=755";
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", flags, opts.c_str()) != 0) {
      error_ = std::string("mount tmpfs on ") + dir_.string() + ": " + std::strerror(errno);
    } else {
      mounted_ = true;
    }
  }
  ~Tmpfs() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;

  // "Freeing space": the same filesystem, now large enough. Files stay where they are.
  std::string grow(size_t bytes) {
    const std::string opts = "size=" + std::to_string(bytes);
    if (::mount("tmpfs", dir_.c_str(), "tmpfs", MS_REMOUNT, opts.c_str()) != 0) {
      return std::string("remount: ") + std::strerror(errno);
    }
    return "";
  }
  const std::string& error() const { return error_; }

 private:
  fs::path dir_;
  bool mounted_ = false;
  std::string error_;
};

int fields(const std::string& line) {
  return 1 + static_cast<int>(std::count(line.begin(), line.end(), ','));
}

// Checks that nothing in `dir` is half-written: every JSON file parses, every CSV file consists of
// complete lines (ends with a newline, every line as many fields as the first, journal rows as many
// as the trials.csv header), no temporary file is left over. Returns the failures, one per line.
std::string check_no_partial_files(const fs::path& dir, int trial_fields) {
  std::ostringstream bad;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const fs::path& p = e.path();
    const std::string name = p.filename().string();
    if (name.find(".tmp") != std::string::npos) bad << p << ": temporary file left over\n";
    const std::string text = slurp(p);
    if (p.extension() == ".json") {
      try {
        const nlohmann::json parsed = nlohmann::json::parse(text);
        if (parsed.is_discarded()) bad << p << ": does not parse as JSON\n";
      } catch (const std::exception& ex) {
        bad << p << ": does not parse as JSON (" << ex.what() << ")\n";
      }
    } else if (p.extension() == ".csv") {
      if (text.empty() || text.back() != '\n') {
        bad << p << ": empty or its last line is incomplete\n";
        continue;
      }
      std::istringstream in(text);
      std::string line;
      int expected = -1;
      const bool journal_row = p.parent_path().filename() == ".state";
      while (std::getline(in, line)) {
        const int n = fields(line);
        if (expected < 0) expected = journal_row ? trial_fields : n;
        if (n != expected)
          bad << p << ": a line with " << n << " fields, expected " << expected << "\n";
      }
    } else if (p.extension() == ".svg" || p.extension() == ".html") {
      // Written whole or not at all: a complete document ends with its closing tag.
      const std::string end = p.extension() == ".svg" ? "</svg>" : "</html>";
      if (text.find(end) == std::string::npos) bad << p << ": truncated (no " << end << ")\n";
    }
  }
  return bad.str();
}

// What a tmpfs charges for the files of a folder (whole pages per file).
size_t tmpfs_bytes(const fs::path& dir) {
  size_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) total += (e.file_size() + 4095) / 4096 * 4096;
  }
  return total;
}

TEST(Disk, FullDiskFailsCleanlyAndResumeAfterFreeingSpaceMatchesANormalRun) {
  if (skip_requested())
    GTEST_SKIP() << "GRASPCUE_NO_MOUNT=1: the tmpfs (full disk) test is skipped on request";
  ASSERT_EQ(::geteuid(), 0u) << "this test mounts a tiny tmpfs and must run as root; "
                                "set GRASPCUE_NO_MOUNT=1 to skip it explicitly";
  const fs::path ref_root = fresh_dir("ref");
  const fs::path ref = ref_root / "run";
  const ProcessResult whole = run_binary(experiment(ref, false));
  ASSERT_EQ(whole.code, 0) << whole.err;
  const int trial_fields =
      fields(slurp(ref / "trials.csv").substr(0, slurp(ref / "trials.csv").find('\n')));
  const size_t need = tmpfs_bytes(ref);
  ASSERT_GT(need, 64u * 1024) << "the small run should write more than a few pages";

  // A disk that holds 30% of the run fills up in the middle of the journal; one that holds 90%
  // fills up while the final outputs and the report are written. Both must fail cleanly.
  for (const double fraction : {0.3, 0.9}) {
    SCOPED_TRACE("disk of " + std::to_string(fraction) + " x " + std::to_string(need) + " bytes");
    const fs::path mnt = fresh_dir("mnt" + std::to_string(static_cast<int>(fraction * 100)));
    Tmpfs disk(mnt, static_cast<size_t>(fraction * static_cast<double>(need)) / 4096 * 4096);
    ASSERT_EQ(disk.error(), "");
    const fs::path out = mnt / "run";

    const ProcessResult full = run_binary(experiment(out, false));
    EXPECT_EQ(full.code, 1) << full.err;
    // One error line naming the file and the reason. The only other lines allowed are warnings
    // that the advisory progress.json could not be updated (when the disk fills up there first).
    int errors = 0;
    std::istringstream lines(full.err);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("graspcue: error: ", 0) == 0 && line.find(out.string()) != std::string::npos &&
          line.find("No space left on device") != std::string::npos) {
        ++errors;
      } else {
        EXPECT_EQ(
            line.rfind("graspcue: warning: cannot write " + (out / "progress.json").string(), 0),
            0u)
            << "unexpected line: " << line;
      }
    }
    EXPECT_EQ(errors, 1) << full.err;
    ASSERT_TRUE(fs::exists(out / "config.toml")) << "the run started before the disk filled up";
    EXPECT_FALSE(fs::exists(out / "manifest.json")) << "an incomplete run has no manifest";
    EXPECT_EQ(check_no_partial_files(out, trial_fields), "");

    // Free space; --resume finishes the run with exactly the files of the normal-disk run.
    ASSERT_EQ(disk.grow(64u << 20), "");
    const ProcessResult resumed = run_binary(experiment(out, true));
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    for (const char* f : {"trials.csv", "results.json", "config.toml", "report.html"}) {
      EXPECT_EQ(slurp(out / f), slurp(ref / f)) << f;
    }
    EXPECT_EQ(check_no_partial_files(out, trial_fields), "");
  }
  fs::remove_all(ref_root);
}

TEST(Disk, AnOutputFolderThatCannotBeCreatedFailsWithOneLine) {
  // A path under /proc (not creatable, even by root), and a path whose parent is a regular file.
  const fs::path scratch = fresh_dir("file");
  const fs::path file = scratch / "not_a_folder";
  std::ofstream(file) << "x\n";
  for (const fs::path& out : {fs::path("/proc/graspcue_no_such_run"), file / "run", file}) {
    SCOPED_TRACE(out.string());
    const ProcessResult r = run_binary(experiment(out, false));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(file), "x\n") << "the file given as --out is not touched";
  EXPECT_FALSE(fs::exists("/proc/graspcue_no_such_run"));
  fs::remove_all(scratch);
}

TEST(Disk, AReadOnlyFilesystemFailsWithOneLine) {
  if (skip_requested())
    GTEST_SKIP() << "GRASPCUE_NO_MOUNT=1: the read-only mount test is skipped on request";
  ASSERT_EQ(::geteuid(), 0u) << "this test mounts a read-only tmpfs and must run as root; "
                                "set GRASPCUE_NO_MOUNT=1 to skip it explicitly";
  // Root ignores permission bits, so "unwritable" is a read-only mount.
  const fs::path mnt = fresh_dir("ro");
  Tmpfs disk(mnt, 1 << 20, MS_RDONLY);
  ASSERT_EQ(disk.error(), "");
  for (const fs::path& out : {mnt, mnt / "run"}) {
    SCOPED_TRACE(out.string());
    const ProcessResult r = run_binary(experiment(out, false));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(out.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(fs::is_empty(mnt));
}

}  // namespace
