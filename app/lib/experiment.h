#pragma once
// The experiment: the one event loop of a run (docs/architecture.md). Every kind (online,
// crossval, native) runs through it. Work is split into units (run_plan.h: a fold's training
// stream with its checkpoint; single test or native grasps), run by run_units.h through the trial
// pipeline (app/trial: observe -> perceive -> recommend -> act -> learn), each committed durably
// (run_store.h) before the next, so a run can be resumed, sharded and merged with identical
// results.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/records.h"
#include "render/linear_cache.h"

namespace graspcue::app {

struct RunOptions {
  std::filesystem::path out_dir;
  bool resume = false;
  int jobs = 1;
  int shard_index = 0;  // 0-based
  int shard_count = 1;
  bool progress_line = false;    // one updating line on stderr (a terminal)
  int checkpoint_every = 5;      // training trials between learner checkpoints
  double sync_interval_s = 1.0;  // journal fdatasync at most this often (group commit)
  // Observations kept for later units of the same scene (observation_cache.h); beyond it they
  // are recomputed. Never changes a result.
  size_t observation_cache_bytes = size_t{256} << 20;
  // Path-traced images shared with other runs (--render-cache, render/linear_cache.h); null =
  // none. Never changes a result.
  std::shared_ptr<const render::LinearCache> render_cache;
};

struct RunSummary {
  bool complete = false;  // all units of this run (or shard) are done and outputs written
  int grasps = 0;         // grasps recorded (including resumed ones)
  int grasps_run = 0;     // grasps run by this process
  double seconds = 0;
  nlohmann::json results;                 // results.json (complete unsharded runs)
  render::LinearCacheStats render_cache;  // this process's lookups (with --render-cache)
};

// Parses "I/N" (1-based I); throws BadInput naming --shard.
void parse_shard(const std::string& text, int* index0, int* count);

// Runs (or resumes) an experiment into options.out_dir. `config_toml` is config_to_toml(config),
// saved as config.toml and compared on --resume. Throws BadInput for bad input (a folder holding
// another configuration, a live lock, unknown objects), RunFailure for I/O errors.
RunSummary run_experiment(const ExperimentConfig& config, const std::string& config_toml,
                          const RunOptions& options);

// Combines shard folders into out_dir: byte-identical to the unsharded run. Throws BadInput when
// the parts differ in configuration or program version, overlap, or leave units missing.
RunSummary merge_parts(const std::vector<std::filesystem::path>& parts,
                       const std::filesystem::path& out_dir);

}  // namespace graspcue::app
