#include "core/image.h"

#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace graspcue {

ImageF to_grey(const Image8& img) {
  ImageF out(img.width, img.height, 1);
  const size_t n = static_cast<size_t>(img.width) * img.height;
  if (img.channels == 1) {
    for (size_t i = 0; i < n; ++i) out.data[i] = img.data[i];
  } else {
    for (size_t i = 0; i < n; ++i) {
      const uint8_t* p = &img.data[i * img.channels];
      out.data[i] = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
    }
  }
  return out;
}

namespace {
std::string encode(const cv::Mat& m) {
  std::vector<uchar> buf;
  // Fixed settings, so the same pixels always give the same bytes: zlib's run-length strategy at
  // level 1. The sensor noise leaves a camera image almost no longer repeats to find, so this is
  // about 2.8x faster than the default search and no larger (docs/performance.md, "Several
  // objects per scene").
  if (!cv::imencode(".png", m, buf,
                    {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                     cv::IMWRITE_PNG_STRATEGY_RLE})) {
    throw RunFailure("PNG encoding failed");
  }
  return std::string(buf.begin(), buf.end());
}
}  // namespace

std::string encode_png(const Image8& img) {
  if (img.channels == 3) {
    cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.data.data()));
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    return encode(bgr);
  }
  cv::Mat m(img.height, img.width, CV_8UC1, const_cast<uint8_t*>(img.data.data()));
  return encode(m);
}

std::string encode_png(const Image16& img) {
  cv::Mat m(img.height, img.width, CV_16UC1, const_cast<uint16_t*>(img.data.data()));
  return encode(m);
}

namespace {
cv::Mat decode(const std::string& path, const std::string& flag, int mode) {
  const std::string bytes = read_file(path, flag);
  if (bytes.empty()) throw BadInput(flag + ": " + path + ": empty file, not an image");
  std::vector<uchar> buf(bytes.begin(), bytes.end());
  cv::Mat m;
  try {
    m = cv::imdecode(buf, mode);
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty())
    throw BadInput(flag + ": " + path + ": not a readable image (corrupt or unknown format)");
  return m;
}
}  // namespace

Image8 read_image8(const std::string& path, const std::string& flag, int channels) {
  cv::Mat m = decode(path, flag, channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (m.depth() != CV_8U) m.convertTo(m, CV_8U);
  if (channels == 3) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
  Image8 out(m.cols, m.rows, channels);
  for (int y = 0; y < m.rows; ++y) {
    std::memcpy(&out.data[static_cast<size_t>(y) * m.cols * channels], m.ptr(y),
                static_cast<size_t>(m.cols) * channels);
  }
  return out;
}

Image16 read_image16(const std::string& path, const std::string& flag) {
  cv::Mat m = decode(path, flag, cv::IMREAD_UNCHANGED);
  if (m.type() != CV_16UC1)
    throw BadInput(flag + ": " + path + ": not a 16-bit single-channel image");
  Image16 out(m.cols, m.rows, 1);
  for (int y = 0; y < m.rows; ++y) {
    std::memcpy(&out.data[static_cast<size_t>(y) * m.cols], m.ptr(y),
                static_cast<size_t>(m.cols) * 2);
  }
  return out;
}

}  // namespace graspcue
