#pragma once
// The run store: what `experiment` and `dataset` keep on disk to survive a kill and to be split
// and merged. One place for the append-only journal, the folder lock, checkpoints, part files of
// sharded runs and the run folder's configuration check (docs/cluster.md: parts and merge;
// docs/datasets.md: resume and the lock).
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace graspcue::app {

// An append-only journal of (id, payload) records, one line each:
//   ID <tab> CHECK <tab> PAYLOAD
// with CHECK the first 16 hex digits of SHA-256(ID <tab> PAYLOAD). Neither id nor payload may hold
// a newline; the id may not hold a tab. A record is written with one write(2) before append()
// returns, so a killed process (SIGKILL) loses nothing it appended; fdatasync runs at most once
// per `sync_interval_s` (group commit), so a power loss loses at most that window. Loading stops
// at the first torn or corrupt line (bad check, or a payload `accept` refuses) and truncates the
// file there: a damaged record is redone, never trusted. Thread-safe.
class Journal {
 public:
  using Accept = std::function<bool(const std::string& payload)>;

  // Loads `path` if it exists (repairing a torn tail); opens it for appending when `writable`.
  // Throws RunFailure when the file cannot be opened, written or repaired.
  Journal(std::filesystem::path path, double sync_interval_s, bool writable, Accept accept = {});
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // The payload of the last record of `id`, if any.
  std::optional<std::string> find(const std::string& id) const;
  size_t size() const;
  // Appends one record; a later record of the same id replaces the earlier one on find().
  void append(const std::string& id, const std::string& payload);
  // fdatasync now.
  void sync();

  // The CHECK field of a record (exposed for tests of damaged journals).
  static std::string check(const std::string& id, const std::string& payload);

 private:
  void load();
  void sync_locked();

  std::filesystem::path path_;
  double sync_interval_s_;
  Accept accept_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::map<std::string, std::string> records_;
  std::chrono::steady_clock::time_point last_sync_;
};

// An exclusive flock(2) on `lock_file`, held for the lifetime of the object. The kernel drops it
// when the process dies (kill -9 included), so a lock file left behind never blocks: only a live
// holder does. Throws BadInput(busy_message) when another process holds the lock, RunFailure when
// the file cannot be opened or locked.
class FolderLock {
 public:
  FolderLock(const std::filesystem::path& lock_file, const std::string& busy_message);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

// Checkpoints: one JSON document per file, replaced atomically (a reader sees the old checkpoint
// or the new one, never half of one).
void write_checkpoint(const std::filesystem::path& file, const nlohmann::json& state);
// nullopt when `file` does not exist; BadInput("--resume: FILE: damaged checkpoint (...)") when it
// is not JSON.
std::optional<nlohmann::json> read_checkpoint(const std::filesystem::path& file);

// The state folder of an experiment's run folder (DIR/.state).
std::filesystem::path state_dir(const std::filesystem::path& out);

// Creates DIR and DIR/.state and checks DIR's config.toml: absent (it is written), equal to
// `config_toml` with `resume` (continue), else BadInput naming --out.
void prepare_run_folder(const std::filesystem::path& dir, const std::string& config_toml,
                        bool resume);

// Worker threads for --jobs N: N, or the number of cores when N is 0 (at least 1). Results never
// depend on it.
int resolve_jobs(int jobs);

// ---- Part files of sharded runs (DIR/part.json) ----------------------------------------------

// The part description of shard `shard0` (0-based) of `shards`.
nlohmann::json part_json(const std::string& config_toml, int shard0, int shards);

// A folder holds one part of one split (or the whole run): resuming it as another part would mix
// units of different shards. Throws BadInput naming --shard on a mismatch (or --out when the
// part file is damaged); then writes part.json for a sharded run.
void claim_part(const std::filesystem::path& dir, const std::string& config_toml, int shard0,
                int shards, bool resume);

// The parts given to `merge`, checked: one configuration, this program version, one split, every
// shard exactly once. Throws BadInput naming PART (or merge) otherwise.
struct PartSet {
  std::string config_toml;
  std::filesystem::path config_origin;  // the first part's config.toml
  int shard_count = 0;
};
PartSet read_parts(const std::vector<std::filesystem::path>& parts);

// A merge's target is a new (or empty) folder or a previous merge of the same configuration
// (merging again is idempotent), never a shard's folder or another run. Throws BadInput naming
// --out otherwise.
void check_merge_target(const std::filesystem::path& out, const std::string& config_toml);

}  // namespace graspcue::app
