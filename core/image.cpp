#include "core/image.h"

#include <zlib.h>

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

void put_u32(std::string* out, uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8)
    out->push_back(static_cast<char>((v >> shift) & 0xFF));
}

void put_chunk(std::string* out, const char type[4], const std::string& data) {
  put_u32(out, static_cast<uint32_t>(data.size()));
  const size_t start = out->size();
  out->append(type, 4);
  out->append(data);
  const auto* bytes = reinterpret_cast<const Bytef*>(out->data() + start);
  put_u32(out, static_cast<uint32_t>(crc32(0L, bytes, static_cast<uInt>(out->size() - start))));
}

// A single-channel 8-bit image (the masks) as a greyscale PNG whose rows are not filtered: a mask
// is runs of two values, which zlib's run-length strategy codes as well without libpng's per-row
// filter search, in about a seventh of the time (docs/performance.md, "Several objects per scene").
std::string encode_grey_png(const Image8& img) {
  std::string raw;
  raw.reserve(static_cast<size_t>(img.height) * (img.width + 1));
  for (int y = 0; y < img.height; ++y) {
    raw.push_back('\0');  // filter type None
    raw.append(reinterpret_cast<const char*>(&img.data[static_cast<size_t>(y) * img.width]),
               static_cast<size_t>(img.width));
  }
  z_stream zs{};
  if (deflateInit2(&zs, 1, Z_DEFLATED, 15, 8, Z_RLE) != Z_OK)
    throw RunFailure("PNG encoding failed");
  std::string idat(deflateBound(&zs, static_cast<uLong>(raw.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(raw.data());
  zs.avail_in = static_cast<uInt>(raw.size());
  zs.next_out = reinterpret_cast<Bytef*>(idat.data());
  zs.avail_out = static_cast<uInt>(idat.size());
  const int rc = deflate(&zs, Z_FINISH);
  idat.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw RunFailure("PNG encoding failed");
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32(&ihdr, static_cast<uint32_t>(img.width));
  put_u32(&ihdr, static_cast<uint32_t>(img.height));
  // 8 bits, greyscale, deflate, filter method 0, no interlace.
  ihdr += std::string("\x08\x00\x00\x00\x00", 5);
  put_chunk(&png, "IHDR", ihdr);
  put_chunk(&png, "IDAT", idat);
  put_chunk(&png, "IEND", "");
  return png;
}
}  // namespace

std::string encode_png(const Image8& img) {
  if (img.channels == 1) return encode_grey_png(img);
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
