// `graspcue render`: one overhead image (and optionally its depth and mask) through the Embree path
// tracer and the sensor model. Everything is validated before rendering, so bad input writes no
// file.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>

#include "app/command.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/image.h"
#include "core/object.h"
#include "core/sha256.h"
#include "mesh/mesh_loader.h"
#include "render/renderer.h"

namespace graspcue::app {
namespace {

struct RenderArgs {
  std::string object;
  std::string pose = "0,0,0";
  double scale = 1.0;
  std::string up = "z";
  int width = 320;
  int height = 240;
  int spp = 16;
  double noise = 4.0;
  std::string seed = "1";  // parsed here: CLI11 would wrap "-3" into a huge unsigned number
  int threads = 0;
  std::string out, depth, mask;
  bool empty_table = false;  // the second exposure: the same table and seed without the object
  bool json = false;
};

uint64_t parse_seed(const std::string& text) {
  bool digits = !text.empty() && text.size() <= 20;
  for (char c : text) digits = digits && c >= '0' && c <= '9';
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(text.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE) {
    throw BadInput("--seed: must be an integer in [0, 2^64 - 1], got '" + text + "'");
  }
  return static_cast<uint64_t>(v);
}

void run_render(const RenderArgs& a) {
  // Sizes and counts first (cheap), then the pose, the output paths and last the object (a mesh
  // import is the most expensive check).
  render::RenderOptions opts;
  opts.width = a.width;
  opts.height = a.height;
  opts.spp = a.spp;
  opts.noise = a.noise;
  opts.threads = a.threads;
  std::string error;
  if (!opts.IsValid(&error, "--")) throw BadInput(error);  // e.g. "--spp: 0 is below 1"
  const Pose2D pose = parse_pose(a.pose, "--pose");
  const uint64_t seed = parse_seed(a.seed);
  if (a.up != "z" && a.up != "y") throw BadInput("--up: must be z or y, got '" + a.up + "'");
  check_output_path(a.out, "--out");
  if (!a.depth.empty()) check_output_path(a.depth, "--depth");
  if (!a.mask.empty()) check_output_path(a.mask, "--mask");
  if ((!a.depth.empty() && a.depth == a.out) || (!a.mask.empty() && a.mask == a.out) ||
      (!a.depth.empty() && a.depth == a.mask)) {
    throw BadInput("--out/--depth/--mask: the output paths must differ");
  }
  const ObjectPtr object = mesh::resolve_object(a.object, a.scale, a.up[0], "--object");

  const render::Renderer renderer(opts);
  // --empty-table: the exposure visual servoing differences against (docs/rendering.md,
  // "Determinism"): no object, its own path samples and sensor noise.
  const render::RenderOutput img =
      a.empty_table ? renderer.render({nullptr, pose}, seed, 0, render::kEmptyTableExposure)
                    : renderer.render({object, pose}, seed, 0, render::kSceneExposure);
  const std::string png = encode_png(img.rgb);
  write_file_atomic(a.out, png);
  if (!a.depth.empty()) write_file_atomic(a.depth, encode_png(img.depth_mm));
  if (!a.mask.empty()) write_file_atomic(a.mask, encode_png(img.mask));

  nlohmann::json out;
  out["width"] = a.width;
  out["height"] = a.height;
  out["spp"] = a.spp;
  out["noise"] = a.noise;
  out["seed"] = seed;
  out["sha256"] = sha256_hex(png);
  out["seconds"] = img.seconds;
  out["object"] = object->name;
  out["pose"] = {pose.x, pose.y, pose.yaw_deg};
  out["rays"] = img.rays;
  out["empty_table"] = a.empty_table;
  emit_result(out, a.json);
}

void add_render(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "render", "Overhead image of an object on the table (Embree path tracer + sensor noise)");
  auto a = std::make_shared<RenderArgs>();
  sub->add_option("--object", a->object,
                  "built-in name (box, cube, triangle, cylinder, l_block, t_block, hammer, arc) or "
                  "mesh file")
      ->required();
  sub->add_option("--pose", a->pose, "X,Y,YAW: centre on the table (m) and yaw (deg, ccw)")
      ->capture_default_str();
  sub->add_option("--scale", a->scale, "scale applied to a mesh file")->capture_default_str();
  sub->add_option("--up", a->up, "up axis of a mesh file: z or y")->capture_default_str();
  sub->add_option("--width", a->width, "image width, pixels")->capture_default_str();
  sub->add_option("--height", a->height, "image height, pixels")->capture_default_str();
  sub->add_option("--spp", a->spp, "path-traced samples per pixel")->capture_default_str();
  sub->add_option("--noise", a->noise, "read noise std in 8-bit grey levels (0 = noise-free)")
      ->capture_default_str();
  sub->add_option("--seed", a->seed, "random seed")->capture_default_str();
  sub->add_option("--threads", a->threads, "render threads (0 = all; output does not depend on it)")
      ->capture_default_str();
  sub->add_option("--out", a->out, "output image (PNG, RGB)")->required();
  sub->add_option("--depth", a->depth, "output depth map (16-bit PNG, mm along the optical axis)");
  sub->add_option("--mask", a->mask, "output object mask (8-bit PNG, 255 on the object)");
  sub->add_flag("--empty-table", a->empty_table,
                "write instead the second exposure servoing differences against: the same table "
                "and seed without the object, with sensor noise of its own");
  sub->add_flag("--json", a->json, "print one JSON object on stdout");
  sub->callback([a] { run_render(*a); });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_render);
}  // namespace graspcue::app
