// The Slurm scripts for real: a single-node Slurm cluster (Debian's slurm-wlm + munge) is started
// on this machine by scripts/slurm-local-cluster.sh, scripts/slurm/submit.sh submits a 3-task job
// array and the dependent merge job with sbatch, and the merged results must be byte-identical to
// an unsharded run of the same configuration. The daemons are stopped in every case.
//
// Needs root and the packages (GRASPCUE_WITH_SLURM=1 bash scripts/install-deps.sh). Without them
// the test fails; GRASPCUE_NO_SLURM=1 skips it explicitly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../support/run_binary.h"

namespace {
namespace fs = std::filesystem;
using graspcue::testing::ProcessResult;
using graspcue::testing::run_binary;
using graspcue::testing::slurp;

const fs::path kSource = GRASPCUE_SOURCE_DIR;

// One object, three scenes of the default cross-validation (vision + native controllers), tiny
// images: every shard has work (2 training folds with their tests, plus native grasps).
const std::vector<std::string> kTinySet = {"--set", "scene.objects=[\"box\"]",
                                           "--set", "scene.trials_per_object=3",
                                           "--set", "render.spp=2",
                                           "--set", "render.width=160",
                                           "--set", "render.height=120",
                                           "--set", "render.view_width_m=0.16"};
constexpr int kShards = 3;

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct ShellResult {
  int code = -1;
  std::string output;  // stdout and stderr
};

// Runs `command` with /bin/sh; stderr goes to `output` too unless `stderr_too` is false (then it
// goes to the test's stderr).
ShellResult sh(const std::string& command, bool stderr_too = true) {
  ShellResult r;
  FILE* pipe = ::popen((stderr_too ? command + " 2>&1" : command).c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool on_path(const std::string& tool) {
  return sh("command -v " + shell_quote(tool) + " >/dev/null").code == 0;
}

std::string tail_of(const fs::path& p, size_t max_chars = 3000) {
  const std::string s = slurp(p);
  return s.size() > max_chars ? "..." + s.substr(s.size() - max_chars) : s;
}

// Starts the cluster in `dir`; stops it when destroyed, also after a failed start (stop is
// idempotent and kills whatever daemons left pid files).
class LocalCluster {
 public:
  explicit LocalCluster(fs::path dir) : dir_(std::move(dir)) {
    start_ = sh("bash " + shell_quote((kSource / "scripts/slurm-local-cluster.sh").string()) +
                " start " + shell_quote(dir_.string()));
  }
  ~LocalCluster() {
    const ShellResult stop =
        sh("bash " + shell_quote((kSource / "scripts/slurm-local-cluster.sh").string()) + " stop " +
           shell_quote(dir_.string()));
    if (stop.code != 0) ADD_FAILURE() << "stopping the cluster failed: " << stop.output;
  }
  LocalCluster(const LocalCluster&) = delete;
  LocalCluster& operator=(const LocalCluster&) = delete;

  const ShellResult& start_result() const { return start_; }
  fs::path conf() const { return dir_ / "slurm.conf"; }
  std::string logs() const {
    return "--- slurmctld.log\n" + tail_of(dir_ / "slurmctld.log") + "\n--- slurmd.log\n" +
           tail_of(dir_ / "slurmd.log");
  }

 private:
  fs::path dir_;
  ShellResult start_;
};

// "JobState=X" of every record `scontrol show job -o ID` prints (one per array task).
std::vector<std::string> job_states(const std::string& id) {
  const ShellResult r = sh("scontrol show job -o " + id);
  std::vector<std::string> states;
  std::istringstream in(r.output);
  std::string line;
  while (std::getline(in, line)) {
    const auto at = line.find("JobState=");
    if (at == std::string::npos) continue;
    const auto end = line.find(' ', at);
    states.push_back(line.substr(at + 9, end == std::string::npos ? end : end - at - 9));
  }
  return states;
}

bool is_final(const std::string& state) {
  return state == "COMPLETED" || state == "FAILED" || state == "CANCELLED" || state == "TIMEOUT" ||
         state == "NODE_FAIL" || state == "OUT_OF_MEMORY" || state == "BOOT_FAIL" ||
         state == "DEADLINE" || state == "PREEMPTED";
}

// Removes a folder when destroyed; declared before the cluster so that it runs after the daemons
// (whose pid files live inside it) are stopped.
struct RemoveWhenDone {
  fs::path dir;
  ~RemoveWhenDone() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

TEST(Cluster, SlurmArrayAndDependentMergeEqualTheUnshardedRun) {
  const char* no_slurm = std::getenv("GRASPCUE_NO_SLURM");
  if (no_slurm != nullptr && std::string(no_slurm) == "1") {
    GTEST_SKIP() << "GRASPCUE_NO_SLURM=1: the local Slurm cluster test is skipped on request";
  }
  ASSERT_EQ(::geteuid(), 0u)
      << "this test starts slurmctld, slurmd and munged and must run as root; "
         "set GRASPCUE_NO_SLURM=1 to skip it explicitly";
  for (const char* tool :
       {"sbatch", "scontrol", "sinfo", "slurmctld", "slurmd", "munged", "mungekey", "runuser"}) {
    ASSERT_TRUE(on_path(tool))
        << tool << " not found: install Debian's slurm-wlm and munge with "
        << "GRASPCUE_WITH_SLURM=1 bash scripts/install-deps.sh, or set GRASPCUE_NO_SLURM=1 to skip";
  }

  const fs::path base =
      fs::temp_directory_path() / ("graspcue_cluster_" + std::to_string(::getpid()));
  fs::remove_all(base);
  fs::create_directories(base);
  const RemoveWhenDone cleanup{base};
  const fs::path ref = base / "unsharded", outroot = base / "array";

  // The reference first, so that it does not compete with the array tasks for the CPUs.
  std::vector<std::string> args = {"experiment", "--out", ref.string()};
  args.insert(args.end(), kTinySet.begin(), kTinySet.end());
  const ProcessResult whole = run_binary(args);
  ASSERT_EQ(whole.code, 0) << whole.err;

  // Own ports, so a cluster someone else runs on the default ports is not disturbed.
  const int port = 17000 + 2 * (::getpid() % 4000);
  ::setenv("GRASPCUE_SLURMCTLD_PORT", std::to_string(port).c_str(), 1);
  ::setenv("GRASPCUE_SLURMD_PORT", std::to_string(port + 1).c_str(), 1);
  LocalCluster cluster(base / "slurm");
  ASSERT_EQ(cluster.start_result().code, 0) << cluster.start_result().output;
  ::setenv("SLURM_CONF", cluster.conf().c_str(), 1);
  ::setenv("GRASPCUE_BIN", GRASPCUE_BINARY, 1);

  std::string submit = "bash " + shell_quote((kSource / "scripts/slurm/submit.sh").string()) +
                       " - " + shell_quote(outroot.string()) + " " + std::to_string(kShards);
  for (const std::string& a : kTinySet) submit += " " + shell_quote(a);
  const ShellResult submitted = sh(submit, /*stderr_too=*/false);  // stdout: "ARRAY MERGE"
  ASSERT_EQ(submitted.code, 0) << submitted.output;
  std::string array_job, merge_job;
  std::istringstream(submitted.output) >> array_job >> merge_job;
  ASSERT_FALSE(array_job.empty() || merge_job.empty()) << submitted.output;

  // Wait for the merge job (Slurm cancels it if a task fails: --kill-on-invalid-dep).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  std::string merge_state;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::vector<std::string> s = job_states(merge_job);
    merge_state = s.empty() ? "" : s.front();
    if (is_final(merge_state)) break;
    // MinJobAge (600 s) keeps finished jobs visible, so an unknown job is an error, not "done".
    ASSERT_FALSE(s.empty()) << "scontrol does not know merge job '" << merge_job << "'";
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  std::string logs;
  for (int i = 1; i <= kShards; ++i) {
    logs += "--- shard " + std::to_string(i) + "\n" +
            tail_of(outroot / "logs" / ("shard-" + std::to_string(i) + ".out")) + "\n";
  }
  logs += "--- merge\n" + tail_of(outroot / "logs" / "merge.out") + "\n" + cluster.logs();
  ASSERT_EQ(merge_state, "COMPLETED") << "merge job " << merge_job << "\n" << logs;
  const std::vector<std::string> tasks = job_states(array_job);
  ASSERT_EQ(tasks.size(), static_cast<size_t>(kShards)) << logs;
  for (const std::string& t : tasks) EXPECT_EQ(t, "COMPLETED") << logs;

  // Each task ran its own shard: SLURM_ARRAY_TASK_ID I -> --shard I/N in parts/I.
  for (int i = 1; i <= kShards; ++i) {
    const fs::path part = outroot / "parts" / std::to_string(i);
    const auto desc = nlohmann::json::parse(slurp(part / "part.json"));
    EXPECT_EQ(desc["shard"], i);
    EXPECT_EQ(desc["of"], kShards);
    EXPECT_NE(slurp(outroot / "logs" / ("shard-" + std::to_string(i) + ".out"))
                  .find("task " + std::to_string(i) + "/" + std::to_string(kShards)),
              std::string::npos);
    EXPECT_FALSE(fs::exists(part / "trials.csv")) << "a shard writes no final results";
  }
  for (const char* f : {"trials.csv", "results.json", "config.toml"}) {
    ASSERT_TRUE(fs::exists(outroot / "merged" / f)) << f << "\n" << logs;
    EXPECT_EQ(slurp(outroot / "merged" / f), slurp(ref / f)) << f;
  }
  // Sanity of the reference itself: the tiny run has grasps of all three controllers.
  EXPECT_GT(graspcue::testing::count_lines(slurp(ref / "trials.csv")), kShards);
}

}  // namespace
