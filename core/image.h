#pragma once
// Plain image containers shared by render (producer), vision (consumer) and app (I/O).
// Row 0 is the top of the image; image angles have y up (CONTRACT.md).
#include <cstdint>
#include <string>
#include <vector>

namespace graspcue {

template <class T>
struct ImageT {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;  // row-major, interleaved channels

  ImageT() = default;
  ImageT(int w, int h, int c = 1, T fill = T{})
      : width(w), height(h), channels(c), data(static_cast<size_t>(w) * h * c, fill) {}
  T& at(int x, int y, int c = 0) {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
  const T& at(int x, int y, int c = 0) const {
    return data[(static_cast<size_t>(y) * width + x) * channels + c];
  }
  bool empty() const { return data.empty(); }
};

using Image8 = ImageT<uint8_t>;
using Image16 = ImageT<uint16_t>;
using ImageF = ImageT<float>;

// Luma (Rec. 601) of an 8-bit RGB image as float in [0, 255]; a 1-channel image is copied.
ImageF to_grey(const Image8& img);

// PNG encoding (8-bit 1 or 3 channels, RGB order; 16-bit 1 channel). Returns the file bytes.
std::string encode_png(const Image8& img);
std::string encode_png(const Image16& img);

// Reads an image file (PNG, JPEG, ...) as 8-bit. Throws BadInput("FLAG: PATH: reason") when the
// file is missing, unreadable or not a decodable image. `channels` is 1 (grey) or 3 (RGB).
Image8 read_image8(const std::string& path, const std::string& flag, int channels = 1);
// Reads a 16-bit single-channel PNG (depth maps); same errors.
Image16 read_image16(const std::string& path, const std::string& flag);

}  // namespace graspcue
