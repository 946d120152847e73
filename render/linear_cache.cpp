#include "render/linear_cache.h"

#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

#include "core/errors.h"
#include "core/sha256.h"

namespace graspcue::render {
namespace {

constexpr char kMagic[8] = {'G', 'C', 'L', 'I', 'N', '0', '0', '2'};

// A double as exact text: every bit of it ("%a").
std::string hex_double(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", x);
  return buf;
}

// The path-tracing options as "key=value;" text: every field of RenderOptions except the sensor
// model's (applied after the cache) and the thread count (which never changes an image).
struct KeyWriter {
  std::ostringstream out;
  static bool skipped(std::string_view key) {
    return key == "noise" || key == "photon_gain" || key == "blur_sigma_px" || key == "threads";
  }
  void field(const char* key, double& x, const char*, double, double) {
    if (!skipped(key)) out << key << '=' << hex_double(x) << ';';
  }
  void field(const char* key, int& x, const char*, int, int) {
    if (!skipped(key)) out << key << '=' << x << ';';
  }
  void field(const char* key, std::string& x, const char*, const std::vector<std::string>&) {
    out << key << '=' << x.size() << ':' << x << ';';
  }
};

// FNV-1a over the payload: catches a damaged entry (the rename makes a torn one unlikely).
uint64_t fnv1a(std::string_view bytes) {
  uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

template <class T>
void put(std::string* s, const T& x) {
  s->append(reinterpret_cast<const char*>(&x), sizeof x);
}

template <class T>
bool get(std::string_view* s, T* x) {
  if (s->size() < sizeof(T)) return false;
  std::memcpy(x, s->data(), sizeof(T));
  s->remove_prefix(sizeof(T));
  return true;
}

template <class T>
void put_pixels(std::string* s, const ImageT<T>& img) {
  put(s, static_cast<int32_t>(img.width));
  put(s, static_cast<int32_t>(img.height));
  put(s, static_cast<int32_t>(img.channels));
  s->append(reinterpret_cast<const char*>(img.data.data()), img.data.size() * sizeof(T));
}

template <class T>
bool get_pixels(std::string_view* s, ImageT<T>* img) {
  int32_t w = 0, h = 0, c = 0;
  if (!get(s, &w) || !get(s, &h) || !get(s, &c)) return false;
  if (w < 0 || h < 0 || c < 0 || w > 65536 || h > 65536 || c > 4) return false;
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(c);
  if (s->size() < n * sizeof(T)) return false;
  *img = ImageT<T>(w, h, c);
  std::memcpy(img->data.data(), s->data(), n * sizeof(T));
  s->remove_prefix(n * sizeof(T));
  return true;
}

// An object as the path tracer sees it: its triangles and albedo, then its pose.
std::string object_key(const std::string& name, const ObjectPtr& object, const Pose2D& pose) {
  std::string geometry;
  if (object) {
    for (const auto& v : object->mesh.vertices) {
      for (int k = 0; k < 3; ++k) put(&geometry, v[k]);
    }
    for (const auto& t : object->mesh.triangles) {
      for (int k = 0; k < 3; ++k) put(&geometry, static_cast<int32_t>(t[k]));
    }
    for (const float a : object->albedo) put(&geometry, a);
  }
  return name + "=" + sha256_hex(geometry) + ";pose=" + hex_double(pose.x) + "," +
         hex_double(pose.y) + "," + hex_double(pose.yaw_deg) + ";";
}

}  // namespace

std::string linear_cache_key(const RenderOptions& options, const SceneDesc& scene, uint64_t seed,
                             uint32_t exposure_index, const std::string& salt) {
  KeyWriter w;
  RenderOptions copy = options;
  copy.visit(w);
  std::string key = "graspcue-linear-render;salt=" + salt + ";" + w.out.str();
  key += "seed=" + std::to_string(seed) + ";exposure=" + std::to_string(exposure_index) + ";";
  if (scene.object) {
    key += object_key("object", scene.object, scene.pose);
    // Every further object of the scene, in hit-id order (none: the single-object key as always).
    for (size_t k = 0; k < scene.further_objects.size(); ++k) {
      const PlacedObject& po = scene.further_objects[k];
      key += object_key("further" + std::to_string(k), po.object, po.pose);
    }
  } else {
    key += "object=none;";
  }
  if (scene.camera) {
    // A camera of the image's own (datasets' tilted cameras): every number that places it.
    const Camera& c = *scene.camera;
    key += "camera=" + std::to_string(c.straight_down) + "," + std::to_string(c.width) + "," +
           std::to_string(c.height);
    for (const double x : {c.height_m, c.focal_px, c.cx, c.cy, c.tilt_deg, c.yaw_deg}) {
      key += "," + hex_double(x);
    }
    for (const double x : c.r_w2c) key += "," + hex_double(x);
    for (const double x : c.position) key += "," + hex_double(x);
    key += ";";
  }
  return key;
}

LinearCache::LinearCache(std::filesystem::path dir, std::string salt)
    : dir_(std::move(dir)), salt_(std::move(salt)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_)) {
    throw BadInput("--render-cache: cannot use " + dir_.string() + " as a folder" +
                   (ec ? ": " + ec.message() : std::string()));
  }
  if (::access(dir_.c_str(), W_OK | X_OK) != 0) {
    throw BadInput("--render-cache: folder " + dir_.string() + " is not writable");
  }
}

std::filesystem::path LinearCache::path_of(const std::string& key) const {
  const std::string h = sha256_hex(key);
  return dir_ / h.substr(0, 2) / (h + ".lin");
}

std::optional<LinearRender> LinearCache::load(const std::string& key) const {
  const std::filesystem::path path = path_of(key);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ++misses_;
    return std::nullopt;
  }
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto reject = [&]() -> std::optional<LinearRender> {
    ++rejected_;
    ++misses_;
    return std::nullopt;
  };
  std::string_view s(bytes);
  if (s.size() < sizeof kMagic + 2 * sizeof(uint64_t) ||
      std::memcmp(s.data(), kMagic, sizeof kMagic) != 0) {
    return reject();
  }
  s.remove_prefix(sizeof kMagic);
  uint64_t checksum = 0;
  get(&s, &checksum);
  if (fnv1a(s) != checksum) return reject();
  uint64_t key_size = 0;
  get(&s, &key_size);
  if (s.size() < key_size || s.substr(0, key_size) != key) return reject();
  s.remove_prefix(key_size);
  LinearRender img;
  if (!get(&s, &img.rays) || !get_pixels(&s, &img.rgb) || !get_pixels(&s, &img.depth_mm) ||
      !get_pixels(&s, &img.mask) || !get_pixels(&s, &img.hit_id) || !s.empty()) {
    return reject();
  }
  ++hits_;
  return img;
}

void LinearCache::store(const std::string& key, const LinearRender& image) const {
  std::string payload;
  put(&payload, static_cast<uint64_t>(key.size()));
  payload += key;
  put(&payload, image.rays);
  put_pixels(&payload, image.rgb);
  put_pixels(&payload, image.depth_mm);
  put_pixels(&payload, image.mask);
  put_pixels(&payload, image.hit_id);
  std::string bytes(kMagic, sizeof kMagic);
  put(&bytes, fnv1a(payload));
  bytes += payload;

  const std::filesystem::path path = path_of(key);
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  // A temporary name of its own per writer (process and thread), renamed over the entry: readers
  // see no entry or a whole one. No fsync: an entry lost to a crash only costs a render.
  thread_local std::mt19937_64 name_rng(std::random_device{}());
  const std::filesystem::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp." + std::to_string(::getpid()) +
                            "." + std::to_string(name_rng()));
  bool ok = false;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    ok = static_cast<bool>(out);
  }
  if (ok) {
    std::filesystem::rename(tmp, path, ec);
    ok = !ec;
  }
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    ++write_errors_;
  }
}

LinearCacheStats LinearCache::stats() const {
  return {hits_.load(), misses_.load(), rejected_.load(), write_errors_.load()};
}

}  // namespace graspcue::render
