// The only file that talks to Embree 3: the process-wide device, object BVHs, and the raw-Embree
// throughput benchmark (the limit the full renderer is measured against).
#include "render/embree_scene.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "core/angles.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/polygon.h"
#include "core/rng.h"
#include "render/renderer.h"

namespace graspcue::render {
namespace detail {
namespace {

void on_embree_error(void*, RTCError code, const char* message) {
  log_warn(std::string("embree error ") + std::to_string(static_cast<int>(code)) + ": " +
           (message ? message : ""));
}

// One device for the process: creating a device spins up Embree's internals, and a device may be
// shared by any number of threads and scenes.
RTCDevice device() {
  static RTCDevice dev = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (d == nullptr) throw RunFailure("cannot create the Embree device");
    rtcSetDeviceErrorFunction(d, on_embree_error, nullptr);
    return d;
  }();
  return dev;
}

RTCScene build_scene(const std::vector<std::array<float, 3>>& vertices,
                     const std::vector<std::array<unsigned, 3>>& triangles) {
  RTCDevice dev = device();
  RTCScene scene = rtcNewScene(dev);
  // Robust mode keeps the triangle test watertight, so rays through shared edges never leak.
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), vertices.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles.size()));
  if (vb == nullptr || ib == nullptr) {
    rtcReleaseGeometry(geom);
    rtcReleaseScene(scene);
    throw RunFailure("cannot allocate Embree geometry buffers");
  }
  for (size_t i = 0; i < vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = vertices[i][k];
  }
  for (size_t i = 0; i < triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) ib[3 * i + k] = triangles[i][k];
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  if (rtcGetDeviceError(dev) != RTC_ERROR_NONE) {
    rtcReleaseScene(scene);
    throw RunFailure("Embree failed to build a BVH");
  }
  return scene;
}

void fill_ray(RTCRay* r, const float o[3], const float d[3], float t_near, float t_far) {
  r->org_x = o[0];
  r->org_y = o[1];
  r->org_z = o[2];
  r->tnear = t_near;
  r->dir_x = d[0];
  r->dir_y = d[1];
  r->dir_z = d[2];
  r->time = 0.0f;
  r->tfar = t_far;
  r->mask = 0xFFFFFFFFu;
  r->id = 0;
  r->flags = 0;
}

}  // namespace

FootprintPlanes footprint_planes(const TriangleMesh& mesh) {
  // The vertices as the BVH holds them (float), the support computed in double.
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) {
    xy.emplace_back(static_cast<float>(v.x()), static_cast<float>(v.y()));
  }
  const Polygon2 hull = convex_hull(xy);
  std::vector<Eigen::Vector2d> normals;
  if (hull.size() >= 3 && hull.size() <= 8) {
    for (size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
      normals.push_back(Eigen::Vector2d(e.y(), -e.x()).normalized());  // outward (counterclockwise)
    }
  } else {
    const double h = std::sqrt(0.5);
    normals = {{h, h}, {-h, h}, {-h, -h}, {h, -h}};
  }
  FootprintPlanes planes;
  for (const Eigen::Vector2d& n : normals) {
    if (std::abs(n.x()) < 1e-9 || std::abs(n.y()) < 1e-9) continue;  // a side of the box
    const float nx = static_cast<float>(n.x()), ny = static_cast<float>(n.y());
    double support = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector2d& p : xy) {
      support =
          std::max(support, static_cast<double>(nx) * p.x() + static_cast<double>(ny) * p.y());
    }
    const int k = planes.count++;
    planes.nx[k] = nx;
    planes.ny[k] = ny;
    planes.c[k] = std::nextafter(static_cast<float>(support + kFootprintMarginM),
                                 std::numeric_limits<float>::infinity());
  }
  return planes;
}

struct ObjectBvh::Impl {
  RTCScene scene = nullptr;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
  }
};

ObjectBvh::ObjectBvh(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  std::vector<std::array<float, 3>> v;
  std::vector<std::array<unsigned, 3>> t;
  lo_ = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
         std::numeric_limits<float>::max()};
  hi_ = {-lo_[0], -lo_[1], -lo_[2]};
  for (const auto& p : mesh.vertices) {
    std::array<float, 3> q = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                              static_cast<float>(p.z())};
    for (int k = 0; k < 3; ++k) {
      lo_[k] = std::min(lo_[k], q[k]);
      hi_[k] = std::max(hi_[k], q[k]);
    }
    v.push_back(q);
  }
  for (const auto& tri : mesh.triangles) {
    t.push_back({static_cast<unsigned>(tri[0]), static_cast<unsigned>(tri[1]),
                 static_cast<unsigned>(tri[2])});
  }
  if (v.empty() || t.empty()) throw RunFailure("render: the object mesh is empty");
  impl_->scene = build_scene(v, t);
  footprint_ = footprint_planes(mesh);
}

ObjectBvh::~ObjectBvh() = default;

bool ObjectBvh::intersect(const float o[3], const float d[3], float t_near, float t_far,
                          RayHit* hit) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(16) RTCRayHit rh;
  fill_ray(&rh.ray, o, d, t_near, t_far);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  const float n =
      std::sqrt(rh.hit.Ng_x * rh.hit.Ng_x + rh.hit.Ng_y * rh.hit.Ng_y + rh.hit.Ng_z * rh.hit.Ng_z);
  if (!(n > 0.0f)) return false;  // degenerate triangle: treat as a miss
  hit->t = rh.ray.tfar;
  hit->normal = {rh.hit.Ng_x / n, rh.hit.Ng_y / n, rh.hit.Ng_z / n};
  return true;
}

bool ObjectBvh::occluded(const float o[3], const float d[3], float t_near, float t_far) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(16) RTCRay ray;
  fill_ray(&ray, o, d, t_near, t_far);
  rtcOccluded1(impl_->scene, &ctx, &ray);
  return ray.tfar < 0.0f;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Raw-Embree limit: the whole scene (a 2 m table quad and the posed object) in one Embree BVH, per
// sample one jittered primary ray, one shadow ray to a uniform point on the area light and one
// cosine-distributed bounce ray; no shading, no texture, no sensor. Single-threaded: callers
// measure per-core throughput.
namespace {

struct CheapRng {  // the benchmark measures rays, not random numbers
  uint64_t s;
  float next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<float>(s >> 40) * (1.0f / 16777216.0f);
  }
};

void cosine_dir(float nx, float ny, float nz, float u, float v, float out[3]) {
  // Frisvad-style orthonormal basis around n.
  const float sign = nz >= 0.0f ? 1.0f : -1.0f;
  const float a = -1.0f / (sign + nz);
  const float b = nx * ny * a;
  const float t1[3] = {1.0f + sign * nx * nx * a, sign * b, -sign * nx};
  const float t2[3] = {b, sign + ny * ny * a, -ny};
  const float r = std::sqrt(u), phi = 6.2831853f * v;
  const float x = r * std::cos(phi), y = r * std::sin(phi), z = std::sqrt(std::max(0.0f, 1 - u));
  for (int k = 0; k < 3; ++k) {
    const float nk = k == 0 ? nx : (k == 1 ? ny : nz);
    out[k] = x * t1[k] + y * t2[k] + z * nk;
  }
}

}  // namespace

RawTraceResult trace_raw_embree(const SceneDesc& scene_desc, const RenderOptions& o, uint64_t seed,
                                bool packets) {
  const unsigned csr = _mm_getcsr();
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  std::vector<std::array<float, 3>> v = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  std::vector<std::array<unsigned, 3>> t = {{0, 1, 2}, {0, 2, 3}};
  if (scene_desc.object) {
    const unsigned base = static_cast<unsigned>(v.size());
    for (const auto& p : scene_desc.object->mesh.vertices) {
      const Eigen::Vector3d w = pose_point(scene_desc.pose, p);
      v.push_back(
          {static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
    }
    for (const auto& tri : scene_desc.object->mesh.triangles) {
      t.push_back({base + tri[0], base + tri[1], base + tri[2]});
    }
  }
  RTCScene scene = detail::build_scene(v, t);
  const Camera cam(o);
  CheapRng rng{seed * 0x9E3779B97F4A7C15ULL + 1};
  RawTraceResult res;
  const float hc = static_cast<float>(cam.height_m), f = static_cast<float>(cam.focal_px);
  const float lh = static_cast<float>(o.light_height_m), ls = static_cast<float>(o.light_size_m);
  const float lx = static_cast<float>(o.light_x_m), ly = static_cast<float>(o.light_y_m);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  const auto t0 = std::chrono::steady_clock::now();
  if (!packets) {
    for (int row = 0; row < o.height; ++row) {
      for (int col = 0; col < o.width; ++col) {
        for (int s = 0; s < o.spp; ++s) {
          alignas(16) RTCRayHit rh;
          const float org[3] = {0.0f, 0.0f, hc};
          const float dir[3] = {(col + rng.next() - static_cast<float>(cam.cx)) / f,
                                -(row + rng.next() - static_cast<float>(cam.cy)) / f, -1.0f};
          detail::fill_ray(&rh.ray, org, dir, 0.0f, 1e30f);
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene, &ctx, &rh);
          ++res.rays;
          if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
          const float tt = rh.ray.tfar;
          float p[3] = {org[0] + tt * dir[0], org[1] + tt * dir[1], org[2] + tt * dir[2]};
          float n[3] = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
          const float nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          for (float& c : n) c /= nl;
          if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0) {
            for (float& c : n) c = -c;
          }
          for (int k = 0; k < 3; ++k) p[k] += 1e-4f * n[k];
          const float q[3] = {lx + (rng.next() - 0.5f) * ls, ly + (rng.next() - 0.5f) * ls, lh};
          float w[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
          alignas(16) RTCRay sh;
          detail::fill_ray(&sh, p, w, 0.0f, 0.9999f);
          rtcOccluded1(scene, &ctx, &sh);
          ++res.rays;
          res.checksum += sh.tfar < 0 ? 0.0 : 1.0;
          float b[3];
          cosine_dir(n[0], n[1], n[2], rng.next(), rng.next(), b);
          detail::fill_ray(&rh.ray, p, b, 0.0f, 1e30f);
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(scene, &ctx, &rh);
          ++res.rays;
          res.checksum += rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? 0.0 : 0.5;
        }
      }
    }
  } else {
    // 4 x 4 pixel packets, one sample index at a time.
    for (int by = 0; by < o.height; by += 4) {
      for (int bx = 0; bx < o.width; bx += 4) {
        for (int s = 0; s < o.spp; ++s) {
          alignas(64) RTCRayHit16 rh;
          alignas(64) RTCRay16 sh;
          alignas(64) int valid[16];
          float px[16], py[16], pz[16], nx[16], ny[16], nz[16];
          for (int i = 0; i < 16; ++i) {
            const int col = bx + (i & 3), row = by + (i >> 2);
            valid[i] = (col < o.width && row < o.height) ? -1 : 0;
            rh.ray.org_x[i] = 0.0f;
            rh.ray.org_y[i] = 0.0f;
            rh.ray.org_z[i] = hc;
            rh.ray.dir_x[i] = (col + rng.next() - static_cast<float>(cam.cx)) / f;
            rh.ray.dir_y[i] = -(row + rng.next() - static_cast<float>(cam.cy)) / f;
            rh.ray.dir_z[i] = -1.0f;
            rh.ray.tnear[i] = 0.0f;
            rh.ray.tfar[i] = 1e30f;
            rh.ray.time[i] = 0.0f;
            rh.ray.mask[i] = 0xFFFFFFFFu;
            rh.ray.id[i] = i;
            rh.ray.flags[i] = 0;
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
            if (valid[i]) ++res.rays;
          }
          rtcIntersect16(valid, scene, &ctx, &rh);
          for (int i = 0; i < 16; ++i) {
            if (valid[i] && rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) valid[i] = 0;
            if (!valid[i]) continue;
            const float tt = rh.ray.tfar[i];
            const float dx = rh.ray.dir_x[i], dy = rh.ray.dir_y[i], dz = rh.ray.dir_z[i];
            float n[3] = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
            const float nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (float& c : n) c /= nl;
            if (n[0] * dx + n[1] * dy + n[2] * dz > 0) {
              for (float& c : n) c = -c;
            }
            px[i] = rh.ray.org_x[i] + tt * dx + 1e-4f * n[0];
            py[i] = rh.ray.org_y[i] + tt * dy + 1e-4f * n[1];
            pz[i] = rh.ray.org_z[i] + tt * dz + 1e-4f * n[2];
            nx[i] = n[0];
            ny[i] = n[1];
            nz[i] = n[2];
            sh.org_x[i] = px[i];
            sh.org_y[i] = py[i];
            sh.org_z[i] = pz[i];
            sh.dir_x[i] = lx + (rng.next() - 0.5f) * ls - px[i];
            sh.dir_y[i] = ly + (rng.next() - 0.5f) * ls - py[i];
            sh.dir_z[i] = lh - pz[i];
            sh.tnear[i] = 0.0f;
            sh.tfar[i] = 0.9999f;
            sh.time[i] = 0.0f;
            sh.mask[i] = 0xFFFFFFFFu;
            sh.id[i] = i;
            sh.flags[i] = 0;
            ++res.rays;
          }
          rtcOccluded16(valid, scene, &ctx, &sh);
          for (int i = 0; i < 16; ++i) {
            if (!valid[i]) continue;
            res.checksum += sh.tfar[i] < 0 ? 0.0 : 1.0;
            float b[3];
            cosine_dir(nx[i], ny[i], nz[i], rng.next(), rng.next(), b);
            rh.ray.org_x[i] = px[i];
            rh.ray.org_y[i] = py[i];
            rh.ray.org_z[i] = pz[i];
            rh.ray.dir_x[i] = b[0];
            rh.ray.dir_y[i] = b[1];
            rh.ray.dir_z[i] = b[2];
            rh.ray.tnear[i] = 0.0f;
            rh.ray.tfar[i] = 1e30f;
            rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            ++res.rays;
          }
          rtcIntersect16(valid, scene, &ctx, &rh);
          for (int i = 0; i < 16; ++i) {
            if (valid[i]) res.checksum += rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? 0.0 : 0.5;
          }
        }
      }
    }
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rtcReleaseScene(scene);
  _mm_setcsr(csr);
  return res;
}

}  // namespace graspcue::render
