// Centring accuracy of visual servoing as it really is (docs/physics.md, "Centring accuracy"): for
// each built-in object and read-noise level, `poses` random poses (the experiment's 2 cm disc, yaw
// uniform), each observed as a trial does (scene exposure, empty-table exposure, segmentation by
// differencing), the hand centre compared with the true mask's centroid and with the pose centre.
// Prints a Markdown table of median and 95th percentile (mm).
// Usage: centring_accuracy [poses (20)] [seed (1)]
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "app/trial/observe.h"
#include "core/object.h"
#include "render/renderer.h"
#include "tests/app/trial/centring_error.h"

int main(int argc, char** argv) {
  using namespace graspcue;
  const int poses = argc > 1 ? std::atoi(argv[1]) : 20;
  const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  if (poses < 1) {
    std::fprintf(stderr, "usage: centring_accuracy [poses >= 1] [seed]\n");
    return 2;
  }
  std::printf(
      "| object | noise | found | vs mask: median | vs mask: p95 | vs pose: median | vs pose: "
      "p95 |\n|---|---:|---:|---:|---:|---:|---:|\n");
  for (const char* name : {"box", "triangle", "cylinder"}) {
    const ObjectPtr object = make_builtin_object(name);
    for (const double noise : {0.0, 4.0, 8.0, 16.0, 32.0}) {
      render::RenderOptions o;  // the experiment's defaults but for the noise
      o.noise = noise;
      const render::Renderer renderer(o);
      std::vector<double> vs_mask, vs_pose;
      int found = 0;
      for (int i = 0; i < poses; ++i) {
        const trial::TrialScene scene{
            seed, i, object, trial::testing::random_pose(seed, static_cast<uint64_t>(i)), nullptr};
        const trial::testing::CentringError e = trial::testing::centring_error(renderer, scene);
        found += e.found;
        vs_mask.push_back(e.vs_mask_mm);
        vs_pose.push_back(e.vs_pose_mm);
      }
      std::printf("| %s | %.0f | %d/%d | %.2f | %.2f | %.2f | %.2f |\n", name, noise, found, poses,
                  trial::testing::quantile(vs_mask, 0.5), trial::testing::quantile(vs_mask, 0.95),
                  trial::testing::quantile(vs_pose, 0.5), trial::testing::quantile(vs_pose, 0.95));
      std::fflush(stdout);
    }
  }
  return 0;
}
