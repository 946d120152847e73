#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/image.h"

namespace graspcue {
namespace {
namespace fs = std::filesystem;

TEST(Image, PngRoundTrip8And16Bit) {
  fs::path d = fs::temp_directory_path() / ("graspcue_img_" + std::to_string(::getpid()));
  fs::create_directories(d);
  Image8 rgb(5, 4, 3);
  for (size_t i = 0; i < rgb.data.size(); ++i) rgb.data[i] = static_cast<uint8_t>(i * 7);
  write_file_atomic(d / "rgb.png", encode_png(rgb));
  Image8 back = read_image8((d / "rgb.png").string(), "--image", 3);
  EXPECT_EQ(back.data, rgb.data) << "RGB order survives (OpenCV stores BGR internally)";
  Image16 depth(3, 2, 1);
  depth.data = {0, 1, 1000, 65535, 42, 7};
  write_file_atomic(d / "d.png", encode_png(depth));
  EXPECT_EQ(read_image16((d / "d.png").string(), "--depth").data, depth.data);
  // Grey of an RGB image is its luma.
  ImageF g = to_grey(rgb);
  EXPECT_NEAR(g.at(0, 0),
              0.299 * rgb.at(0, 0, 0) + 0.587 * rgb.at(0, 0, 1) + 0.114 * rgb.at(0, 0, 2), 1e-3);
  fs::remove_all(d);
}

// Single-channel 8-bit images (masks) have their own writer: every value and size decodes back
// exactly through OpenCV's reader (libpng), which also checks each chunk's CRC.
TEST(Image, GreyPngRoundTripsEveryValueAndSize) {
  fs::path d = fs::temp_directory_path() / ("graspcue_img3_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const int sizes[][2] = {{1, 1}, {320, 240}, {317, 3}, {3, 317}, {256, 256}};
  for (const auto& wh : sizes) {
    Image8 grey(wh[0], wh[1], 1);
    for (size_t i = 0; i < grey.data.size(); ++i) {
      grey.data[i] = static_cast<uint8_t>((i * 131) >> (i % 3));  // every value, no long runs
    }
    for (int x = 0; x < wh[0] / 2; ++x) grey.at(x, 0) = 255;  // and a run
    const std::string png = encode_png(grey);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    write_file_atomic(d / "g.png", png);
    const Image8 back = read_image8((d / "g.png").string(), "--image", 1);
    ASSERT_EQ(back.width, wh[0]);
    ASSERT_EQ(back.height, wh[1]);
    EXPECT_EQ(back.data, grey.data) << wh[0] << " x " << wh[1];
  }
  // A damaged byte inside the compressed data is refused by the reader.
  Image8 mask(40, 30, 1, 0);
  for (int y = 10; y < 20; ++y) {
    for (int x = 5; x < 25; ++x) mask.at(x, y) = 255;
  }
  std::string png = encode_png(mask);
  png[png.size() - 20] = static_cast<char>(png[png.size() - 20] ^ 0x5A);
  write_file_atomic(d / "bad.png", png);
  EXPECT_THROW(read_image8((d / "bad.png").string(), "--image", 1), BadInput);
  fs::remove_all(d);
}

TEST(Image, CorruptOrMissingImagesAreBadInput) {
  fs::path d = fs::temp_directory_path() / ("graspcue_img2_" + std::to_string(::getpid()));
  fs::create_directories(d);
  write_file_atomic(d / "junk.png", "junk");
  write_file_atomic(d / "empty.png", "");
  Image8 rgb(8, 8, 1, 100);
  std::string png = encode_png(rgb);
  write_file_atomic(d / "trunc.png", png.substr(0, png.size() / 2));
  for (const char* f : {"junk.png", "empty.png", "trunc.png", "missing.png"}) {
    EXPECT_THROW(read_image8((d / f).string(), "--image"), BadInput) << f;
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace graspcue
