// The dataset's output folder (docs/datasets.md): checks before any work, the lock, the
// configuration identity, and the per-image done records that --resume trusts.
#include <unistd.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "app/lib/config.h"
#include "app/lib/dataset_parts.h"
#include "app/version.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/sha256.h"

namespace graspcue::app::dataset_parts {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::optional<std::string> read_if_exists(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  try {
    return read_file(p, "--out");
  } catch (const BadInput&) {
    return std::nullopt;
  }
}

std::string record_path(const fs::path& out, int index) {
  return (out / kStateDir / "done" / (dataset_image_stem(index) + ".json")).string();
}

}  // namespace

std::string identity_of(ExperimentConfig config) {
  config.render.threads = 0;
  return sha256_hex(std::string("graspcue ") + kVersion + "\n" + config_to_toml(std::move(config)));
}

void prepare_out_dir(const fs::path& out) {
  if (out.empty()) throw BadInput("--out: empty folder path");
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw BadInput("--out: " + out.string() + " exists and is not a folder");
  }
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    throw BadInput("--out: cannot create folder " + out.string() + ": " +
                   (ec ? ec.message() : std::string("not a folder")));
  }
  if (::access(out.c_str(), W_OK | X_OK) != 0) {
    throw BadInput("--out: folder " + out.string() + " is not writable");
  }
}

// The dataset folder's lock (DIR/.graspcue/lock, run_store.h), held for the lifetime of the run.
FolderLock lock_dataset(const fs::path& lock_path) {
  return FolderLock(lock_path, "--out: " + lock_path.parent_path().parent_path().string() +
                                   " is in use by another running graspcue dataset (lock " +
                                   lock_path.string() + ")");
}

void check_identity(const fs::path& out, const std::string& identity) {
  const fs::path state_file = out / kStateDir / "config.sha256";
  if (auto old = read_if_exists(state_file)) {
    std::string old_id = *old;
    while (!old_id.empty() && (old_id.back() == '\n' || old_id.back() == ' ')) old_id.pop_back();
    if (old_id != identity) {
      throw BadInput("--out: " + out.string() +
                     " holds a dataset of another configuration; choose another --out");
    }
    return;
  }
  // No state (e.g. copied without the hidden folder): the manifest tells.
  if (auto text = read_if_exists(out / "manifest.json")) {
    const json m = json::parse(*text, nullptr, false);
    if (m.is_object() && m.value("kind", "") == kKind &&
        m.value("config_identity_sha256", "") != identity) {
      throw BadInput("--out: " + out.string() +
                     " holds a dataset of another configuration; choose another --out");
    }
  }
}

// Temporary files of write_file_atomic (".NAME.tmp.XXXXXX") that a killed run left behind; safe to
// remove while we hold the lock.
void remove_stale_temporaries(const fs::path& out) {
  std::error_code ec;
  std::vector<fs::path> stale;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > 12 && name[0] == '.' && name.find(".tmp.") == name.size() - 11) {
      stale.push_back(it->path());
    }
  }
  for (const fs::path& p : stale) fs::remove(p, ec);
}

namespace {
// A JSON array of n numbers.
bool numbers(const json& j, const char* key, size_t n) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != n) return false;
  return std::all_of(j[key].begin(), j[key].end(), [](const json& x) { return x.is_number(); });
}
}  // namespace

std::optional<ImageRecord> load_record(const fs::path& out, int index, const std::string& identity,
                                       bool bop) {
  const auto text = read_if_exists(record_path(out, index));
  if (!text) return std::nullopt;
  const json j = json::parse(*text, nullptr, false);
  if (!j.is_object() || j.value("schema", 0) != kDatasetSchema ||
      j.value("image_id", -1) != index || j.value("config_identity_sha256", "") != identity ||
      !j.contains("label_row") || !j["label_row"].is_string() || !j.contains("files") ||
      !j["files"].is_object() || j["files"].empty() || !j.contains("meta") ||
      !j["meta"].is_object()) {
    return std::nullopt;
  }
  const json& meta = j["meta"];
  // What assembly reads from it must be there (a record of this configuration always has it).
  if (!meta.contains("camera") || !meta["camera"].is_object() ||
      !numbers(meta["camera"], "cam_K", 9) || !numbers(meta["camera"], "cam_R_w2c", 9) ||
      !numbers(meta["camera"], "cam_t_w2c", 3) || !meta.contains("annotations") ||
      !meta["annotations"].is_array() || meta.contains("bop_gt") != bop ||
      meta.contains("bop_gt_info") != bop ||
      (bop && (!meta["bop_gt"].is_array() || !meta["bop_gt_info"].is_array()))) {
    return std::nullopt;
  }
  ImageRecord r;
  for (const auto& [rel, sha] : j["files"].items()) {
    if (!sha.is_string()) return std::nullopt;
    const auto bytes = read_if_exists(out / rel);
    if (!bytes || sha256_hex(*bytes) != sha.get<std::string>()) return std::nullopt;
    r.files.emplace_back(rel, sha.get<std::string>());
  }
  r.label_row = j["label_row"].get<std::string>();
  r.meta = meta;
  r.done = true;
  r.resumed = true;
  return r;
}

void write_record(const fs::path& out, int index, const std::string& identity,
                  const ImageRecord& rec) {
  json r;
  r["schema"] = kDatasetSchema;
  r["image_id"] = index;
  r["config_identity_sha256"] = identity;
  r["label_row"] = rec.label_row;
  r["meta"] = rec.meta;
  json files = json::object();
  for (const auto& [rel, sha] : rec.files) files[rel] = sha;
  r["files"] = files;
  write_file_atomic(record_path(out, index), r.dump() + "\n");
}

}  // namespace graspcue::app::dataset_parts
