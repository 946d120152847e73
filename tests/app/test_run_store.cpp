// The run store in-process: a torn or corrupted journal is repaired to its last good record, a
// lock file left by a dead holder never blocks while a live holder does, checkpoints round-trip
// and a damaged one is bad input, part files refuse another shard and merge needs every shard.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/lib/parallel.h"
#include "app/lib/run_store.h"
#include "app/version.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {
namespace fs = std::filesystem;

class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() /
             ("graspcue_run_store_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path path;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void spit(const fs::path& p, const std::string& bytes, bool append = false) {
  std::ofstream out(p, std::ios::binary | (append ? std::ios::app : std::ios::trunc));
  out << bytes;
}

// The message of the BadInput `f` throws ("" if it throws nothing or something else).
template <typename F>
std::string bad_input_of(F f) {
  try {
    f();
  } catch (const BadInput& e) {
    return e.what();
  } catch (...) {
    return "(another exception)";
  }
  return "";
}

TEST(Journal, CheckIsTheFirst16HexDigitsOfSha256OfIdTabPayload) {
  // sha256("a\tx") = e18369d01278972882d204b7...
  EXPECT_EQ(Journal::check("a", "x"), "e18369d012789728");
  EXPECT_EQ(Journal::check("unit-1", "1,2,3"), "d9495c30bf841b70");
}

TEST(Journal, RecordsSurviveAReopenAndTheLineFormatIsIdCheckPayload) {
  TempDir tmp("reopen");
  const fs::path file = tmp.path / "journal";
  {
    Journal j(file, 0, true);
    j.append("a", "x");
    j.append("b", "with\ttab");
    EXPECT_EQ(j.find("a").value_or(""), "x");
  }
  EXPECT_EQ(slurp(file),
            "a\te18369d012789728\tx\nb\t" + Journal::check("b", "with\ttab") + "\twith\ttab\n");
  const Journal j(file, 0, false);
  EXPECT_EQ(j.size(), 2u);
  EXPECT_EQ(j.find("a").value_or(""), "x");
  EXPECT_EQ(j.find("b").value_or(""), "with\ttab");
  EXPECT_FALSE(j.find("c").has_value());
}

TEST(Journal, ATornLastLineIsDroppedAndTruncatedAndAppendingContinues) {
  TempDir tmp("torn");
  const fs::path file = tmp.path / "journal";
  {
    Journal j(file, 1.0, true);
    j.append("u1", "row one");
    j.append("u2", "row two");
  }
  const auto good_size = fs::file_size(file);
  // Half a record, as a process killed inside write(2) could leave it: no newline.
  const std::string third = "u3\t" + Journal::check("u3", "row three") + "\trow three\n";
  spit(file, third.substr(0, third.size() / 2), true);
  ASSERT_GT(fs::file_size(file), good_size);
  {
    Journal j(file, 1.0, true);
    EXPECT_EQ(fs::file_size(file), good_size) << "truncated at the torn record";
    EXPECT_EQ(j.size(), 2u);
    EXPECT_EQ(j.find("u1").value_or(""), "row one");
    EXPECT_EQ(j.find("u2").value_or(""), "row two");
    EXPECT_FALSE(j.find("u3").has_value());
    j.append("u3", "row three");
  }
  const Journal j(file, 0, false);
  EXPECT_EQ(j.size(), 3u);
  EXPECT_EQ(j.find("u3").value_or(""), "row three");
  EXPECT_EQ(fs::file_size(file), good_size + third.size());
}

TEST(Journal, ACorruptedRecordAndEverythingAfterItAreDropped) {
  TempDir tmp("corrupt");
  const fs::path file = tmp.path / "journal";
  {
    Journal j(file, 0, true);
    j.append("u1", "alpha");
    j.append("u2", "bravo");
    j.append("u3", "charlie");
  }
  std::string text = slurp(file);
  const size_t first_end = text.find('\n') + 1;
  const size_t at = text.find("bravo");
  ASSERT_NE(at, std::string::npos);
  text[at] = 'B';  // a flipped byte: the check no longer matches
  spit(file, text);
  const Journal j(file, 0, false);
  EXPECT_EQ(j.size(), 1u);
  EXPECT_EQ(j.find("u1").value_or(""), "alpha");
  EXPECT_FALSE(j.find("u2").has_value());
  EXPECT_FALSE(j.find("u3").has_value()) << "loading stops at the first damaged record";
  EXPECT_EQ(fs::file_size(file), first_end);
}

TEST(Journal, APayloadTheOwnerRefusesCountsAsDamaged) {
  TempDir tmp("accept");
  const fs::path file = tmp.path / "journal";
  {
    Journal j(file, 0, true);
    j.append("u1", "1");
    j.append("u2", "not a number");
  }
  auto numeric = [](const std::string& p) { return p.find_first_not_of("0123456789") == p.npos; };
  const Journal j(file, 0, false, numeric);
  EXPECT_EQ(j.size(), 1u);
  EXPECT_EQ(fs::file_size(file), std::string("u1\t" + Journal::check("u1", "1") + "\t1\n").size());
}

TEST(Journal, ALaterRecordOfTheSameIdWinsAndNewlinesAreRefused) {
  TempDir tmp("later");
  const fs::path file = tmp.path / "journal";
  Journal j(file, 0, true);
  j.append("u", "old");
  j.append("u", "new");
  EXPECT_EQ(j.find("u").value_or(""), "new");
  EXPECT_THROW(j.append("u", "two\nlines"), RunFailure);
  EXPECT_THROW(j.append("a\tb", "x"), RunFailure);
  EXPECT_EQ(Journal(file, 0, false).find("u").value_or(""), "new");
}

// ---- Folder lock ---------------------------------------------------------------------------

TEST(FolderLock, ALockFileLeftBehindDoesNotBlock) {
  TempDir tmp("stale");
  const fs::path lock = tmp.path / ".lock";
  spit(lock, "left by a run that was killed\n");
  EXPECT_NO_THROW(FolderLock(lock, "busy"));
  // A holder that died (here: exits without unlocking) leaves no lock either.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      FolderLock held(lock, "busy");
      ::_exit(0);  // no destructor runs: the kernel drops the lock
    } catch (...) {
      ::_exit(3);
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "the child could not take the lock";
  EXPECT_NO_THROW(FolderLock(lock, "busy"));
}

TEST(FolderLock, ALiveHolderInAnotherProcessBlocksWithTheGivenMessage) {
  TempDir tmp("live");
  const fs::path lock = tmp.path / ".lock";
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    try {
      FolderLock held(lock, "busy");
      const char c = 'y';
      if (::write(ready[1], &c, 1) != 1) ::_exit(4);
      ::pause();  // holds the lock until killed
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  ::close(ready[1]);
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1) << "the child did not take the lock";
  ::close(ready[0]);
  const std::string busy = "--out: " + tmp.path.string() + " is in use by another graspcue process";
  EXPECT_EQ(bad_input_of([&] { FolderLock second(lock, busy); }), busy);
  ::kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_NO_THROW(FolderLock(lock, busy)) << "kill -9 releases the lock";
}

TEST(FolderLock, TwoHoldersInOneProcessAlsoExcludeEachOther) {
  TempDir tmp("same");
  const fs::path lock = tmp.path / ".lock";
  {
    FolderLock first(lock, "busy");
    EXPECT_EQ(bad_input_of([&] { FolderLock second(lock, "busy"); }), "busy");
  }
  EXPECT_NO_THROW(FolderLock(lock, "busy")) << "released by the destructor";
}

TEST(FolderLock, AnUnopenableLockFileIsARunFailure) {
  TempDir tmp("noopen");
  EXPECT_THROW(FolderLock(tmp.path / "no" / "such" / ".lock", "busy"), RunFailure);
}

// ---- Checkpoints ---------------------------------------------------------------------------

TEST(Checkpoint, RoundTripsAndIsAbsentBeforeTheFirstWrite) {
  TempDir tmp("ckpt");
  const fs::path file = tmp.path / "train-fold0.json";
  EXPECT_FALSE(read_checkpoint(file).has_value());
  const nlohmann::json state = {{"unit", "train-fold0"},
                                {"done", 7},
                                {"records", {"1,2,3\n", "4,5,6\n"}},
                                {"learner", {{"x", 0.1}, {"y", nullptr}}}};
  write_checkpoint(file, state);
  const auto back = read_checkpoint(file);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, state);
  EXPECT_EQ(back->at("done").get<int>(), 7);
  write_checkpoint(file, {{"done", 8}});
  EXPECT_EQ(read_checkpoint(file)->at("done").get<int>(), 8) << "replaced, not appended";
  EXPECT_EQ(slurp(file), "{\"done\":8}");
}

TEST(Checkpoint, ADamagedCheckpointIsBadInputNamingTheFile) {
  TempDir tmp("damaged");
  const fs::path file = tmp.path / "train-fold1.json";
  write_checkpoint(file, {{"done", 3}, {"records", nlohmann::json::array()}});
  const std::string text = slurp(file);
  spit(file, text.substr(0, text.size() / 2));  // torn
  const std::string msg = bad_input_of([&] { read_checkpoint(file); });
  EXPECT_EQ(msg.rfind("--resume: " + file.string() + ": damaged checkpoint (", 0), 0u) << msg;
}

// ---- Run folder and part files -------------------------------------------------------------

TEST(RunFolder, HoldsOneConfigurationAndNeedsResumeToContinue) {
  TempDir tmp("folder");
  const fs::path dir = tmp.path / "run";
  prepare_run_folder(dir, "a = 1\n", false);
  EXPECT_EQ(slurp(dir / "config.toml"), "a = 1\n");
  EXPECT_TRUE(fs::is_directory(state_dir(dir)));
  EXPECT_EQ(state_dir(dir), dir / ".state");
  EXPECT_NO_THROW(prepare_run_folder(dir, "a = 1\n", true));
  EXPECT_EQ(bad_input_of([&] { prepare_run_folder(dir, "a = 1\n", false); }),
            "--out: " + dir.string() +
                " already holds this run; use --resume to continue it or another --out");
  EXPECT_EQ(bad_input_of([&] { prepare_run_folder(dir, "a = 2\n", true); }),
            "--out: " + dir.string() +
                " holds a run of a different configuration (its config.toml differs); choose "
                "another --out");
}

TEST(PartFile, DescribesTheShardOneBased) {
  const nlohmann::json p = part_json("a = 1\n", 1, 3);
  EXPECT_EQ(p["shard"], 2);
  EXPECT_EQ(p["of"], 3);
  EXPECT_EQ(p["schema"], 1);
  EXPECT_EQ(p["program_version"], kVersion);
  EXPECT_EQ(p["config_sha256"].get<std::string>().size(), 64u);
}

TEST(PartFile, AFolderOfOneShardRefusesAnother) {
  TempDir tmp("part");
  const fs::path dir = tmp.path;
  claim_part(dir, "a = 1\n", 0, 2, false);
  ASSERT_TRUE(fs::exists(dir / "part.json"));
  const nlohmann::json written = nlohmann::json::parse(slurp(dir / "part.json"));
  EXPECT_EQ(written, part_json("a = 1\n", 0, 2));
  EXPECT_NO_THROW(claim_part(dir, "a = 1\n", 0, 2, true));
  EXPECT_EQ(bad_input_of([&] { claim_part(dir, "a = 1\n", 1, 2, true); }),
            "--shard: " + dir.string() + " holds shard 1/2, not 2/2");
  EXPECT_EQ(bad_input_of([&] { claim_part(dir, "a = 1\n", 0, 3, true); }),
            "--shard: " + dir.string() + " holds shard 1/2, not 1/3");
  EXPECT_EQ(bad_input_of([&] { claim_part(dir, "a = 1\n", 0, 1, true); }),
            "--shard: " + dir.string() + " holds shard 1/2, not 1/1");
  spit(dir / "part.json", "{\"shard\": 1,");
  EXPECT_EQ(bad_input_of([&] { claim_part(dir, "a = 1\n", 0, 2, true); }),
            "--out: " + (dir / "part.json").string() + " is damaged");
}

TEST(PartFile, AnUnshardedRunIsNotResumedAsAShardAndWritesNoPartFile) {
  TempDir tmp("unsharded");
  const fs::path dir = tmp.path;
  claim_part(dir, "a = 1\n", 0, 1, false);
  EXPECT_FALSE(fs::exists(dir / "part.json"));
  EXPECT_NO_THROW(claim_part(dir, "a = 1\n", 0, 1, true));
  EXPECT_EQ(bad_input_of([&] { claim_part(dir, "a = 1\n", 1, 2, true); }),
            "--shard: " + dir.string() + " holds an unsharded run");
}

TEST(Merge, NeedsEveryShardOnceOfOneConfiguration) {
  TempDir tmp("merge");
  auto make_part = [&](const std::string& name, const std::string& toml, int shard0, int of) {
    const fs::path p = tmp.path / name;
    fs::create_directories(p);
    spit(p / "config.toml", toml);
    claim_part(p, toml, shard0, of, false);
    return p;
  };
  const fs::path p1 = make_part("p1", "a = 1\n", 0, 2), p2 = make_part("p2", "a = 1\n", 1, 2);
  const PartSet set = read_parts({p2, p1});
  EXPECT_EQ(set.shard_count, 2);
  EXPECT_EQ(set.config_toml, "a = 1\n");
  EXPECT_EQ(set.config_origin, p2 / "config.toml");
  EXPECT_EQ(bad_input_of([&] { read_parts({p1}); }), "merge: 1 of 2 shards given; all are needed");
  EXPECT_EQ(bad_input_of([&] { read_parts({p1, p1}); }), "PART: shard 1 given twice");
  EXPECT_EQ(bad_input_of([&] { read_parts({}); }), "merge: no PART folders given");
  const fs::path other = make_part("other", "a = 2\n", 1, 2);
  EXPECT_EQ(bad_input_of([&] {
              read_parts({p1, other});
            }),
            "PART: " + other.string() + " was run with a different configuration");
  const fs::path three = make_part("three", "a = 1\n", 1, 3);
  EXPECT_EQ(bad_input_of([&] {
              read_parts({p1, three});
            }),
            "PART: " + three.string() + " belongs to a split into 3 shards, not 2");
}

TEST(Merge, TargetIsNewOrAPreviousMergeOfTheSameRun) {
  TempDir tmp("target");
  EXPECT_NO_THROW(check_merge_target(tmp.path / "new", "a = 1\n"));
  EXPECT_NO_THROW(check_merge_target(tmp.path, "a = 1\n")) << "empty folder";
  spit(tmp.path / "config.toml", "a = 1\n");
  EXPECT_NO_THROW(check_merge_target(tmp.path, "a = 1\n"));
  EXPECT_EQ(bad_input_of([&] { check_merge_target(tmp.path, "a = 2\n"); }),
            "--out: " + tmp.path.string() + " holds a run of a different configuration");
  spit(tmp.path / "part.json", "{}");
  EXPECT_EQ(bad_input_of([&] { check_merge_target(tmp.path, "a = 1\n"); }),
            "--out: " + tmp.path.string() + " is a shard's folder, not a merge target");
  const fs::path busy = tmp.path / "busy";
  fs::create_directories(busy);
  spit(busy / "x", "");
  EXPECT_EQ(bad_input_of([&] { check_merge_target(busy, "a = 1\n"); }),
            "--out: " + busy.string() + " is not empty");
}

// ---- Worker pool ---------------------------------------------------------------------------

TEST(ParallelFor, RunsEveryIndexExactlyOnceForAnyJobCount) {
  for (int jobs : {1, 2, 3, 8}) {
    std::vector<std::atomic<int>> hits(37);
    parallel_for(jobs, hits.size(), [&](size_t i) { hits[i]++; });
    for (size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i].load(), 1) << i << " jobs " << jobs;
  }
  int calls = 0;
  parallel_for(4, 0, [&](size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, RethrowsTheErrorAndStartsNothingAfterItOnOneWorker) {
  std::vector<int> ran;
  try {
    parallel_for(1, 10, [&](size_t i) {
      ran.push_back(static_cast<int>(i));
      if (i == 3) throw BadInput("unit 3");
    });
    FAIL() << "no exception";
  } catch (const BadInput& e) {
    EXPECT_STREQ(e.what(), "unit 3");
  }
  EXPECT_EQ(ran, (std::vector<int>{0, 1, 2, 3}));
}

}  // namespace
}  // namespace graspcue::app
