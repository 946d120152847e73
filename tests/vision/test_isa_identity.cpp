// The filter bank's hot loops are compiled for several instruction sets and picked at load time
// (vision/planes.cpp). A run must give the same bits on any x86-64 machine, so the planes computed
// here (whichever version this CPU selects) must equal those of programs built from planes.cpp for
// one instruction set only: baseline x86-64 (SSE2), AVX2 + FMA, AVX-512. A version the CPU cannot
// run is skipped (and says so); the baseline one always runs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/run_binary.h"
#include "tests/vision/planes_digest.h"
#include "tests/vision/synthetic.h"

namespace gv = graspcue::vision;

namespace {

struct Case {
  std::string name;
  graspcue::ImageF image;
};

std::vector<Case> cases() {
  return {{"rendered_320x240", gv::testing::rendered_like(320, 240, 1)},
          {"photo_320x240", gv::testing::photo_like(320, 240, 2)},
          // odd sizes: partial register blocks at the right edge, image narrower than a kernel
          {"photo_97x61", gv::testing::photo_like(97, 61, 3)},
          {"photo_13x40", gv::testing::photo_like(13, 40, 4)}};
}

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void expect_same_as_probe(const std::string& probe) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("graspcue_isa_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const Case& c : cases()) {
    const std::filesystem::path file = dir / (c.name + ".f32");
    {
      std::ofstream out(file, std::ios::binary);
      out.write(reinterpret_cast<const char*>(c.image.data.data()),
                static_cast<std::streamsize>(c.image.data.size() * sizeof(float)));
    }
    for (int salient_only : {1, 0}) {
      gv::VisionOptions o;
      o.salient_only = salient_only != 0;
      const std::string here = hex(gv::testing::planes_digest(gv::compute_planes(c.image, o)));
      const auto r = graspcue::testing::run_program(
          probe, {file.string(), std::to_string(c.image.width), std::to_string(c.image.height),
                  std::to_string(salient_only)});
      ASSERT_EQ(r.code, 0) << r.err;
      EXPECT_EQ(r.out, here + "\n") << c.name << " salient_only=" << salient_only;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(VisionIsaIdentity, BaselineBuildGivesTheSameBits) {
  expect_same_as_probe(GRASPCUE_PROBE_BASELINE);
}

TEST(VisionIsaIdentity, Avx2BuildGivesTheSameBits) {
  if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma"))
    GTEST_SKIP() << "this CPU cannot run AVX2 + FMA code";
  expect_same_as_probe(GRASPCUE_PROBE_AVX2);
}

TEST(VisionIsaIdentity, Avx512BuildGivesTheSameBits) {
  if (!__builtin_cpu_supports("avx512f")) GTEST_SKIP() << "this CPU cannot run AVX-512 code";
  expect_same_as_probe(GRASPCUE_PROBE_AVX512);
}

}  // namespace
