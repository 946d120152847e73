// `graspcue dataset [CONFIG.toml] [--set KEY=VALUE]... --out DIR [--resume] [--jobs N] [--json]`:
// a labelled image dataset (images, depth, masks, labels.csv, coco.json, manifest.json) for other
// tools. The work is in app/lib/dataset.*; layout and columns in docs/datasets.md.
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/lib/config.h"
#include "app/lib/dataset.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {

void run_dataset(const RunArgs& a) {
  if (a.jobs < 0 || a.jobs > 1024) throw BadInput("--jobs: must be in [0, 1024] (0 = all cores)");
  if (a.out.empty()) throw BadInput("--out: empty folder path");
  const RunConfig run = resolve_run_config(a);
  DatasetRequest req;
  req.config = run.config;
  req.config_toml = config_to_toml(req.config);
  req.config_origin = run.source.origin;
  req.out = a.out;
  req.resume = a.resume;
  req.jobs = a.jobs;
  const DatasetSummary s = write_dataset(req);

  nlohmann::json out;
  out["images"] = s.images;
  out["out"] = a.out;
  out["seconds"] = s.seconds;
  out["written"] = s.written;
  out["resumed"] = s.resumed;
  out["annotations"] = s.annotations;
  out["grasps"] = s.grasps;
  out["jobs"] = s.jobs;
  out["images_per_second"] = s.seconds > 0 ? s.written / s.seconds : 0.0;
  out["render_seconds"] = s.render_seconds;
  out["grasp_seconds"] = s.grasp_seconds;
  emit_result(out, a.json);
}

void add_dataset(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "dataset",
      "Write a labelled image dataset (images, depth, masks, labels.csv, COCO coco.json, "
      "manifest.json); without CONFIG, for the built-in default experiment's scenes");
  auto a = std::make_shared<RunArgs>();
  const RunOptionHandles opts = add_run_options(
      sub, a.get(),
      {"output folder (created if missing)",
       "continue an interrupted dataset in --out, keeping every finished image",
       "scenes processed in parallel (0 = all cores); the output does not depend on it"});
  opts.out->required();
  opts.jobs->capture_default_str();
  sub->callback([a] { run_dataset(*a); });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_dataset);
}  // namespace graspcue::app
