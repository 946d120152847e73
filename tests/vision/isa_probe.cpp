// Not a test by itself: test_isa_identity runs this program, built from vision/planes.cpp for one
// instruction set (GRASPCUE_VISION_NO_CLONES plus the target's -m flags), on an image file it
// wrote, and compares the digest with the library's own.
// Usage: vision_isa_probe IMAGE.f32 WIDTH HEIGHT SALIENT_ONLY -> prints the digest (hex).
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "tests/vision/planes_digest.h"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: vision_isa_probe IMAGE.f32 WIDTH HEIGHT SALIENT_ONLY\n");
    return 2;
  }
  graspcue::ImageF img;
  img.width = std::atoi(argv[2]);
  img.height = std::atoi(argv[3]);
  img.channels = 1;
  img.data.resize(static_cast<size_t>(img.width) * img.height);
  std::ifstream in(argv[1], std::ios::binary);
  in.read(reinterpret_cast<char*>(img.data.data()),
          static_cast<std::streamsize>(img.data.size() * sizeof(float)));
  if (!in) {
    std::fprintf(stderr, "vision_isa_probe: cannot read %s\n", argv[1]);
    return 2;
  }
  graspcue::vision::VisionOptions o;
  o.salient_only = std::atoi(argv[4]) != 0;
  const auto planes = graspcue::vision::compute_planes(img, o);
  std::printf("%016llx\n",
              static_cast<unsigned long long>(graspcue::vision::testing::planes_digest(planes)));
  return 0;
}
