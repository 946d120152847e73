// `graspcue experiment [CONFIG.toml] [--set KEY=VALUE]... [--out DIR] [--resume] [--jobs N]
//  [--shard I/N] [--json]` and `graspcue merge --out DIR PART...`.
#include <unistd.h>

#include <ctime>
#include <memory>
#include <string>

#include "app/command.h"
#include "app/lib/config.h"
#include "app/lib/experiment.h"
#include "app/lib/run_store.h"
#include "app/version.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/sha256.h"
#include "render/linear_cache.h"

namespace graspcue::app {
namespace {

struct ExperimentArgs : RunArgs {
  std::string shard;
  std::string render_cache;
};

// What identifies this build for the render cache (render/linear_cache.h): the program version
// and the SHA-256 of the executable's bytes, so a rebuilt renderer never reads another build's
// images.
std::string build_id() {
  return std::string(kVersion) + "/" +
         sha256_hex(read_file("/proc/self/exe", "--render-cache (the program's own executable)"));
}

nlohmann::json summary_json(const RunSummary& s, const std::string& out) {
  nlohmann::json j = {{"out", out},
                      {"complete", s.complete},
                      {"grasps", s.grasps},
                      {"grasps_run", s.grasps_run},
                      {"seconds", s.seconds}};
  if (s.render_cache.hits + s.render_cache.misses > 0) {
    j["render_cache"] = {{"hits", s.render_cache.hits},
                         {"misses", s.render_cache.misses},
                         {"rejected", s.render_cache.rejected},
                         {"write_errors", s.render_cache.write_errors}};
  }
  if (!s.results.is_null()) {
    j["summary"] = s.results["summary"];
    j["controllers"] = s.results["controllers"];
  }
  return j;
}

void add_experiment(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "experiment",
      "Run an experiment (online, crossval or native); without CONFIG the built-in default");
  auto a = std::make_shared<ExperimentArgs>();
  add_run_options(
      sub, a.get(),
      {"run folder (default runs/<name>-<timestamp>)", "continue an interrupted run in --out",
       "independent units (folds, scenes) run in parallel (default: all cores); the "
       "results do not depend on it"})
      .jobs->check(CLI::Range(1, 256));
  sub->add_option("--shard", a->shard, "run only part I of N (1-based), for merge");
  sub->add_option("--render-cache", a->render_cache,
                  "folder of path-traced images shared between runs (created if needed); the "
                  "results do not depend on it");
  sub->callback([a] {
    const ExperimentConfig config = resolve_run_config(*a).config;
    RunOptions opt;
    parse_shard(a->shard.empty() ? "1/1" : a->shard, &opt.shard_index, &opt.shard_count);
    if (a->out.empty()) {
      if (a->resume) throw BadInput("--resume: needs --out DIR of the run to continue");
      char stamp[32];
      const std::time_t now = std::time(nullptr);
      std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
      a->out = "runs/" + config.name + "-" + stamp;
    }
    opt.out_dir = a->out;
    opt.resume = a->resume;
    opt.jobs = resolve_jobs(a->jobs);
    if (!a->render_cache.empty()) {
      opt.render_cache = std::make_shared<const render::LinearCache>(a->render_cache, build_id());
    }
    opt.progress_line = ::isatty(2) && log_level() >= LogLevel::kWarn;
    const RunSummary s = run_experiment(config, config_to_toml(config), opt);
    log_info("experiment finished in ", s.seconds, " s: ", a->out);
    nlohmann::json result = summary_json(s, a->out);
    result["jobs"] = opt.jobs;
    emit_result(result, a->json);
  });
}

struct MergeArgs {
  std::string out;
  std::vector<std::string> parts;
  bool json = false;
};

void add_merge(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "merge", "Combine the folders of `experiment --shard I/N` runs into the unsharded results");
  auto a = std::make_shared<MergeArgs>();
  sub->add_option("--out", a->out, "merged run folder")->required();
  sub->add_option("PART", a->parts, "shard run folders")->required();
  sub->add_flag("--json", a->json, "print one JSON object on stdout");
  sub->callback([a] {
    std::vector<std::filesystem::path> parts(a->parts.begin(), a->parts.end());
    const RunSummary s = merge_parts(parts, a->out);
    emit_result(summary_json(s, a->out), a->json);
  });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_experiment);
GRASPCUE_REGISTER_COMMAND(add_merge);
}  // namespace graspcue::app
