#include "app/lib/run_store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>
#include <thread>

#include "app/version.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/sha256.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// ---- Journal -----------------------------------------------------------------------------------

Journal::Journal(fs::path path, double sync_interval_s, bool writable, Accept accept)
    : path_(std::move(path)), sync_interval_s_(sync_interval_s), accept_(std::move(accept)) {
  std::error_code ec;
  if (fs::exists(path_, ec)) load();
  if (writable) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw RunFailure("cannot write " + path_.string() + ": " + std::strerror(errno));
    last_sync_ = Clock::now();
  }
}

Journal::~Journal() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

std::string Journal::check(const std::string& id, const std::string& payload) {
  return sha256_hex(id + "\t" + payload).substr(0, 16);
}

std::optional<std::string> Journal::find(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = records_.find(id);
  if (it == records_.end()) return std::nullopt;
  return it->second;
}

size_t Journal::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_.size();
}

void Journal::append(const std::string& id, const std::string& payload) {
  if (id.find_first_of("\t\n") != std::string::npos || payload.find('\n') != std::string::npos) {
    throw RunFailure("journal " + path_.string() + ": a record may not hold a newline");
  }
  if (fd_ < 0) throw RunFailure("journal " + path_.string() + " is open read-only");
  const std::string line = id + "\t" + check(id, payload) + "\t" + payload + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  const char* p = line.data();
  size_t left = line.size();
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw RunFailure("cannot write " + path_.string() + ": " + std::strerror(errno));
    p += n;
    left -= static_cast<size_t>(n);
  }
  records_[id] = payload;
  if (std::chrono::duration<double>(Clock::now() - last_sync_).count() >= sync_interval_s_) {
    sync_locked();
  }
}

void Journal::sync() {
  std::lock_guard<std::mutex> lock(mutex_);
  sync_locked();
}

void Journal::sync_locked() {
  if (fd_ < 0) return;
  if (::fdatasync(fd_) != 0) {
    throw RunFailure("cannot write " + path_.string() + ": " + std::strerror(errno));
  }
  last_sync_ = Clock::now();
}

void Journal::load() {
  const std::string text = read_file(path_, "--resume");
  size_t pos = 0;
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    bool ok = nl != std::string::npos;
    if (ok) {
      const std::string line = text.substr(pos, nl - pos);
      const size_t t1 = line.find('\t');
      const size_t t2 = t1 == std::string::npos ? t1 : line.find('\t', t1 + 1);
      ok = t2 != std::string::npos;
      if (ok) {
        const std::string id = line.substr(0, t1);
        const std::string sum = line.substr(t1 + 1, t2 - t1 - 1);
        const std::string payload = line.substr(t2 + 1);
        ok = sum == check(id, payload) && (!accept_ || accept_(payload));
        if (ok) records_[id] = payload;
      }
    }
    if (!ok) {
      log_warn(path_.string(), ": dropping a torn or damaged record at byte ", pos,
               " (the unit is redone)");
      if (::truncate(path_.c_str(), static_cast<off_t>(pos)) != 0) {
        throw RunFailure("cannot repair " + path_.string() + ": " + std::strerror(errno));
      }
      return;
    }
    pos = nl + 1;
  }
}

// ---- Folder lock -------------------------------------------------------------------------------

FolderLock::FolderLock(const fs::path& lock_file, const std::string& busy_message) {
  fd_ = ::open(lock_file.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw RunFailure("cannot open lock file " + lock_file.string() + ": " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) throw BadInput(busy_message);
    throw RunFailure("cannot lock " + lock_file.string() + ": " + std::strerror(err));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

// ---- Checkpoints and the run folder ------------------------------------------------------------

void write_checkpoint(const fs::path& file, const nlohmann::json& state) {
  write_file_atomic(file, state.dump());
}

std::optional<nlohmann::json> read_checkpoint(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  try {
    return nlohmann::json::parse(read_file(file, "--resume"));
  } catch (const nlohmann::json::exception& e) {
    throw BadInput("--resume: " + file.string() + ": damaged checkpoint (" + e.what() + ")");
  }
}

fs::path state_dir(const fs::path& out) { return out / ".state"; }

void prepare_run_folder(const fs::path& dir, const std::string& config_toml, bool resume) {
  make_dirs(dir);
  make_dirs(state_dir(dir));
  const fs::path cfg = dir / "config.toml";
  std::error_code ec;
  if (fs::exists(cfg, ec)) {
    const std::string existing = read_file(cfg, "--out");
    if (existing != config_toml) {
      throw BadInput("--out: " + dir.string() +
                     " holds a run of a different configuration (its config.toml differs); "
                     "choose another --out");
    }
    if (!resume) {
      throw BadInput("--out: " + dir.string() +
                     " already holds this run; use --resume to continue it or another --out");
    }
  } else {
    write_file_atomic(cfg, config_toml);
  }
}

int resolve_jobs(int jobs) {
  if (jobs > 0) return jobs;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// ---- Part files --------------------------------------------------------------------------------

nlohmann::json part_json(const std::string& config_toml, int shard0, int shards) {
  return {{"schema", 1},
          {"program_version", kVersion},
          {"config_sha256", sha256_hex(config_toml)},
          {"shard", shard0 + 1},
          {"of", shards}};
}

void claim_part(const fs::path& dir, const std::string& config_toml, int shard0, int shards,
                bool resume) {
  const fs::path part_file = dir / "part.json";
  const nlohmann::json want = part_json(config_toml, shard0, shards);
  std::error_code ec;
  if (fs::exists(part_file, ec)) {
    nlohmann::json have;
    try {
      have = nlohmann::json::parse(read_file(part_file, "--out"));
    } catch (const nlohmann::json::exception&) {
      throw BadInput("--out: " + part_file.string() + " is damaged");
    }
    if (have.value("shard", 0) != want["shard"] || have.value("of", 0) != want["of"]) {
      throw BadInput("--shard: " + dir.string() + " holds shard " +
                     std::to_string(have.value("shard", 0)) + "/" +
                     std::to_string(have.value("of", 0)) + ", not " + std::to_string(shard0 + 1) +
                     "/" + std::to_string(shards));
    }
  } else if (shards > 1 && resume) {
    throw BadInput("--shard: " + dir.string() + " holds an unsharded run");
  }
  if (shards > 1) write_file_atomic(part_file, want.dump(2) + "\n");
}

PartSet read_parts(const std::vector<fs::path>& parts) {
  if (parts.empty()) throw BadInput("merge: no PART folders given");
  PartSet set;
  std::set<int> shards_seen;
  for (const fs::path& p : parts) {
    const std::string toml = read_file(p / "config.toml", "PART");
    nlohmann::json part;
    try {
      part = nlohmann::json::parse(read_file(p / "part.json", "PART"));
    } catch (const nlohmann::json::exception&) {
      throw BadInput("PART: " + (p / "part.json").string() + " is not valid JSON");
    }
    if (set.config_toml.empty()) {
      set.config_toml = toml;
      set.config_origin = p / "config.toml";
      set.shard_count = part.value("of", 0);
    } else if (toml != set.config_toml) {
      throw BadInput("PART: " + p.string() + " was run with a different configuration");
    }
    if (part.value("program_version", std::string()) != kVersion) {
      throw BadInput("PART: " + p.string() + " was written by graspcue " +
                     part.value("program_version", std::string("?")) + ", this is " + kVersion);
    }
    if (part.value("of", 0) != set.shard_count) {
      throw BadInput("PART: " + p.string() + " belongs to a split into " +
                     std::to_string(part.value("of", 0)) + " shards, not " +
                     std::to_string(set.shard_count));
    }
    if (!shards_seen.insert(part.value("shard", 0)).second) {
      throw BadInput("PART: shard " + std::to_string(part.value("shard", 0)) + " given twice");
    }
  }
  if (static_cast<int>(shards_seen.size()) != set.shard_count) {
    throw BadInput("merge: " + std::to_string(shards_seen.size()) + " of " +
                   std::to_string(set.shard_count) + " shards given; all are needed");
  }
  return set;
}

void check_merge_target(const fs::path& out, const std::string& config_toml) {
  std::error_code ec;
  const fs::path cfg = out / "config.toml";
  if (fs::exists(cfg, ec) && read_file(cfg, "--out") != config_toml) {
    throw BadInput("--out: " + out.string() + " holds a run of a different configuration");
  }
  if (fs::exists(out / "part.json", ec)) {
    throw BadInput("--out: " + out.string() + " is a shard's folder, not a merge target");
  }
  if (!fs::exists(cfg, ec) && fs::is_directory(out, ec) && !fs::is_empty(out, ec)) {
    throw BadInput("--out: " + out.string() + " is not empty");
  }
}

}  // namespace graspcue::app
