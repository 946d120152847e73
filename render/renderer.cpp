// The path tracer. The table is the plane z = 0 and is intersected analytically (it cannot occlude
// anything: every shadow ray goes up to the light); only the objects live in Embree BVHs, each
// built once per object in its own frame and shared by all poses: rays are moved into the object
// frame (a rotation about z and a shift), which is exactly what an Embree instance does, minus the
// per-render top-level scene. Rays that miss an object's bounding box never reach its BVH. A scene
// with several objects (SceneDesc::further_objects) tests them in hit-id order, each against the
// ray up to the nearest hit so far.
#include "render/renderer.h"

#include <pmmintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/angles.h"
#include "core/errors.h"
#include "core/rng.h"
#include "render/embree_scene.h"
#include "render/linear_cache.h"
#include "render/table_texture.h"

namespace graspcue::render {

// ---------------------------------------------------------------------------------------------
// Options and camera.

bool RenderOptions::IsValid(std::string* error, const std::string& prefix) const {
  if (!check_ranges(*this, prefix, error)) return false;
  const double samples = static_cast<double>(width) * height * spp;
  if (samples > 2.0e9) {
    if (error) {
      *error = prefix + "spp: " + prefix + "width x " + prefix + "height x " + prefix +
               "spp = " + option_value_text(samples) + " is above 2e9 samples (hours of work)";
    }
    return false;
  }
  return true;
}

namespace {
const RenderOptions& checked(const RenderOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw BadInput(error);
  return o;
}
}  // namespace

Camera::Camera(const RenderOptions& o)
    : height_m(o.camera_height_m),
      focal_px(o.width * o.camera_height_m / o.view_width_m),
      cx(0.5 * o.width + o.principal_dx_px),
      cy(0.5 * o.height + o.principal_dy_px),
      width(o.width),
      height(o.height) {}

Camera Camera::looking_at_table(const RenderOptions& o, double tilt_deg, double yaw_deg) {
  Camera cam(o);
  if (tilt_deg == 0.0 && yaw_deg == 0.0) return cam;
  cam.straight_down = false;
  cam.tilt_deg = tilt_deg;
  cam.yaw_deg = yaw_deg;
  const double yaw = deg_to_rad(yaw_deg), tilt = deg_to_rad(tilt_deg);
  // Image right and image up on the table after the yaw; the tilt moves the camera away from
  // image up (so it looks up the image) about the horizontal axis `right` through the origin.
  const double right[3] = {std::cos(yaw), std::sin(yaw), 0.0};
  const double up[3] = {-std::sin(yaw), std::cos(yaw), 0.0};
  const double h = o.camera_height_m;
  for (int k = 0; k < 3; ++k) {
    cam.position[k] = h * (std::cos(tilt) * (k == 2 ? 1.0 : 0.0) - std::sin(tilt) * up[k]);
  }
  double forward[3];
  for (int k = 0; k < 3; ++k) forward[k] = -cam.position[k] / h;
  // Camera y (image down) = z x x, so (x, y, z) is right-handed.
  const double down[3] = {forward[1] * right[2] - forward[2] * right[1],
                          forward[2] * right[0] - forward[0] * right[2],
                          forward[0] * right[1] - forward[1] * right[0]};
  for (int k = 0; k < 3; ++k) {
    cam.r_w2c[k] = right[k];
    cam.r_w2c[3 + k] = down[k];
    cam.r_w2c[6 + k] = forward[k];
  }
  return cam;
}

void Camera::to_camera(double x, double y, double z, double c[3]) const {
  const double d[3] = {x - position[0], y - position[1], z - position[2]};
  for (int r = 0; r < 3; ++r) {
    c[r] = r_w2c[3 * r] * d[0] + r_w2c[3 * r + 1] * d[1] + r_w2c[3 * r + 2] * d[2];
  }
}

std::array<double, 3> Camera::t_w2c() const {
  std::array<double, 3> t{};
  for (int r = 0; r < 3; ++r) {
    t[r] = -(r_w2c[3 * r] * position[0] + r_w2c[3 * r + 1] * position[1] +
             r_w2c[3 * r + 2] * position[2]);
  }
  return t;
}

void Camera::project(double x, double y, double z, double* u, double* v) const {
  if (straight_down) {
    const double depth = height_m - z;
    *u = cx + focal_px * x / depth;
    *v = cy - focal_px * y / depth;
    return;
  }
  double c[3];
  to_camera(x, y, z, c);
  *u = cx + focal_px * c[0] / c[2];
  *v = cy + focal_px * c[1] / c[2];
}

void Camera::pixel_to_table(double col, double row, double* x, double* y) const {
  if (straight_down) {
    *x = (col + 0.5 - cx) * height_m / focal_px;
    *y = -(row + 0.5 - cy) * height_m / focal_px;
    return;
  }
  const double a = (col + 0.5 - cx) / focal_px, b = (row + 0.5 - cy) / focal_px;
  double d[3];  // the ray's world direction: R_w2c^T (a, b, 1)
  for (int k = 0; k < 3; ++k) d[k] = r_w2c[k] * a + r_w2c[3 + k] * b + r_w2c[6 + k];
  const double t = d[2] < -1e-9 ? -position[2] / d[2] : 1e3;
  *x = position[0] + t * d[0];
  *y = position[1] + t * d[1];
}

// ---------------------------------------------------------------------------------------------
// The tracer.
namespace {

constexpr float kInvPi = 0.31830988618f;
constexpr float kTwoPi = 6.28318530718f;
constexpr float kEps = 1e-5f;  // ray origin offset along the normal, metres

struct V3 {
  float x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(float s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 normalize(V3 a) { return (1.0f / std::sqrt(dot(a, a))) * a; }

// The random numbers of one path sample: a counter-based stream, number k of sample s in a pixel is
// a hash of (pixel key, s, k) with the pixel key from graspcue::stream_key(seed, 0, kRender,
// exposure_stream_index(exposure, pixel)). Stateless per number, so a sample's k-th number never
// depends on how many numbers other samples or other images used.
class SampleStream {
 public:
  SampleStream(uint64_t pixel_key, uint64_t sample)
      : key_(splitmix(pixel_key ^ (0xA24BAED4963EE407ULL * (sample + 1)))) {}
  // Uniform in [0, 1) (24 bits: never rounds up to 1).
  float next() {
    return static_cast<float>(splitmix(key_ + 0x9E3779B97F4A7C15ULL * ++k_) >> 40) *
           (1.0f / 16777216.0f);
  }

  // The SplitMix64 finaliser (as graspcue::mix64), inline for the inner loop.
  static uint64_t splitmix(uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  }

 private:
  uint64_t key_;
  uint64_t k_ = 0;
};
inline float uf(SampleStream& r) { return r.next(); }

// Orthonormal basis around a unit vector n (Duff et al. 2017).
inline void basis(V3 n, V3* t1, V3* t2) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float b = n.x * n.y * a;
  *t1 = {1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x};
  *t2 = {b, sign + n.y * n.y * a, -n.y};
}

inline V3 around(V3 n, float cos_t, float phi) {
  V3 t1, t2;
  basis(n, &t1, &t2);
  const float sin_t = std::sqrt(std::max(0.0f, 1.0f - cos_t * cos_t));
  return (sin_t * std::cos(phi)) * t1 + (sin_t * std::sin(phi)) * t2 + cos_t * n;
}

struct Hit {
  float t = 0.0f;
  V3 p{}, n{};  // world point and unit normal facing the incoming ray
  bool object = false;
  int id = 0;  // the hit id: 0 = the table, k = the scene's object k - 1
};

struct Material {
  std::array<float, 3> albedo;
  float gloss = 0.0f;     // weight of the Phong lobe
  float exponent = 1.0f;  // Phong exponent
};

struct Span;

// One object of a scene at its pose: its BVH (object frame), bounds and material.
struct Body {
  const detail::ObjectBvh* bvh = nullptr;
  float c = 1.0f, s = 0.0f, tx = 0.0f, ty = 0.0f;      // object pose: world = R(yaw) p + t
  std::array<float, 3> lo{}, hi{};                     // object-frame bounds
  const detail::FootprintPlanes* footprint = nullptr;  // and the vertical planes about it
  float radius = 0.0f, top = 0.0f;  // bounding cylinder about the object's z axis
  Material material;

  void to_object(V3 o, V3 d, float* oo, float* dd) const {
    const float x = o.x - tx, y = o.y - ty;
    oo[0] = c * x + s * y;
    oo[1] = -s * x + c * y;
    oo[2] = o.z;
    dd[0] = c * d.x + s * d.y;
    dd[1] = -s * d.x + c * d.y;
    dd[2] = d.z;
  }
  // Does o + t d, t in [t0, t1], touch the object's bounds: its box, then the footprint's planes
  // (object frame)? Only rays that pass reach Embree.
  bool in_bounds(const float* o, const float* d, float t0, float t1) const {
    for (int k = 0; k < 3; ++k) {
      const float inv = 1.0f / d[k];
      float a = (lo[k] - o[k]) * inv, b = (hi[k] - o[k]) * inv;
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);  // NaN (o on a slab face, d parallel) keeps t0
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    return footprint->clip(o, d, &t0, &t1);
  }

  bool far_given(const Span& span) const;  // the far test below, for this object alone
};

// The part of a ray between the planes z = 0 and z = top, clipped to [0, t_max]: its midpoint's
// x and y and half its horizontal length, computed once per ray for every object (one division,
// no rotation).
struct Span {
  bool exact = false;  // nearly horizontal: the exact test decides
  bool empty = false;  // no part of the ray is that low: it misses every object
  float x = 0.0f, y = 0.0f, half = 0.0f;
};

inline Span span_of(V3 o, V3 d, float top, float t_max) {
  Span sp;
  if (std::fabs(d.z) < 1e-3f) {
    sp.exact = true;
    return sp;
  }
  const float inv = 1.0f / d.z;
  float ta = -o.z * inv, tb = (top - o.z) * inv;
  if (ta > tb) std::swap(ta, tb);
  ta = std::max(ta, 0.0f);
  tb = std::min(tb, t_max);
  if (ta > tb) {
    sp.empty = true;
    return sp;
  }
  const float tm = 0.5f * (ta + tb);
  sp.x = o.x + tm * d.x;
  sp.y = o.y + tm * d.y;
  sp.half = 0.5f * (tb - ta) * std::sqrt(d.x * d.x + d.y * d.y);
  return sp;
}

// A cheap world-space reject before the exact test in the object frame: the part of the ray
// between the planes z = 0 and z = the tallest object's top (the Span) stays farther than an
// object's bounding-cylinder radius from its vertical axis. Most rays (primary rays off the
// objects, shadow and bounce rays from the table) end here. The test runs for four objects at once
// (SSE, the x86-64 baseline): in a scene of several objects every ray would otherwise pay it once
// per object. Its arithmetic is the scalar test's, operation for operation, so which objects it
// keeps does not depend on how many share a group.
struct CylinderLanes {
  alignas(16) float x[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // the axes' world x and y
  alignas(16) float y[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  alignas(16) float radius[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  unsigned used = 0;  // bit j set: lane j holds an object
};

// Bit j set: the span may come within reach of lane j's object (the exact test decides).
inline unsigned near_lanes(const Span& span, const CylinderLanes& g) {
  if (span.exact) return g.used;
  const __m128 mx = _mm_sub_ps(_mm_set1_ps(span.x), _mm_load_ps(g.x));
  const __m128 my = _mm_sub_ps(_mm_set1_ps(span.y), _mm_load_ps(g.y));
  const __m128 reach = _mm_add_ps(_mm_load_ps(g.radius), _mm_set1_ps(span.half));
  const __m128 far =
      _mm_cmpgt_ps(_mm_add_ps(_mm_mul_ps(mx, mx), _mm_mul_ps(my, my)), _mm_mul_ps(reach, reach));
  return ~static_cast<unsigned>(_mm_movemask_ps(far)) & g.used;
}

inline bool Body::far_given(const Span& span) const {
  if (span.exact) return false;
  const float mx = span.x - tx, my = span.y - ty;
  const float reach = radius + span.half;
  return mx * mx + my * my > reach * reach;
}

// Everything one render needs, immutable during the render.
struct Scene {
  const detail::TableTexture* texture = nullptr;
  float light_x, light_y, light_z, light_size, light_area, light_radiance, ambient, exposure;
  float camera_z, inv_focal, cx, cy;
  // A camera other than the straight-down one (Camera::straight_down false): its centre and its
  // axes in world coordinates (right, down, forward = the rows of R_w2c).
  bool general_camera = false;
  V3 cam_pos{0.0f, 0.0f, 0.0f}, cam_right{1.0f, 0.0f, 0.0f}, cam_down{0.0f, -1.0f, 0.0f},
      cam_forward{0.0f, 0.0f, -1.0f};
  int max_bounces;
  // The objects, in hit-id order (bodies[k] has hit id k + 1); empty = the empty table.
  std::vector<Body> bodies;
  std::vector<CylinderLanes> cylinders;  // bodies[4 g + j] is lane j of cylinders[g]
  float top = 0.0f;                      // the tallest object's bounding-cylinder top (Body::top)

  void add_body(const Body& b) {
    const size_t j = bodies.size() % 4;
    if (j == 0) cylinders.emplace_back();
    CylinderLanes& g = cylinders.back();
    g.x[j] = b.tx;
    g.y[j] = b.ty;
    g.radius[j] = b.radius;
    g.used |= 1u << j;
    bodies.push_back(b);
    top = std::max(top, b.top);
  }

  // The primary ray through continuous image point (px, py) (pixel column + offset, row +
  // offset); the straight-down camera keeps the formula it always had.
  V3 primary(float px, float py) const {
    if (!general_camera) return normalize({(px - cx) * inv_focal, -(py - cy) * inv_focal, -1.0f});
    return normalize(((px - cx) * inv_focal) * cam_right + ((py - cy) * inv_focal) * cam_down +
                     cam_forward);
  }
  // Depth along the optical axis of a hit point, millimetres.
  float depth_mm(V3 p) const {
    if (!general_camera) return (camera_z - p.z) * 1000.0f;
    return dot(p - cam_pos, cam_forward) * 1000.0f;
  }

  // Object k's exact test (object frame) against the ray up to the nearest hit so far, which it
  // replaces when it is nearer.
  void nearer_hit(size_t k, V3 o, V3 d, float* t_best, int* best, detail::RayHit* best_rh) const {
    const Body& b = bodies[k];
    float oo[3], dd[3];
    b.to_object(o, d, oo, dd);
    detail::RayHit rh;
    if (b.in_bounds(oo, dd, 0.0f, *t_best) && b.bvh->intersect(oo, dd, 0.0f, *t_best, &rh)) {
      *t_best = rh.t;
      *best = static_cast<int>(k);
      *best_rh = rh;
    }
  }
  // Does object k stand on the ray before t1?
  bool blocks(size_t k, V3 o, V3 d, float t1) const {
    const Body& b = bodies[k];
    float oo[3], dd[3];
    b.to_object(o, d, oo, dd);
    return b.in_bounds(oo, dd, 0.0f, t1) && b.bvh->occluded(oo, dd, 0.0f, t1);
  }

  // Closest hit; false when the ray escapes upwards (the room).
  // Each object is tested against the part of the ray before the nearest hit so far (the table's
  // or an earlier object's), so with one object the arithmetic is exactly the single-object one.
  [[gnu::always_inline]] bool trace(V3 o, V3 d, Hit* hit) const {
    float t_table = std::numeric_limits<float>::infinity();
    if (d.z < 0.0f && o.z > 0.0f) t_table = -o.z / d.z;
    float t_best = t_table;
    int best = -1;
    detail::RayHit best_rh;
    const Span span = bodies.empty() ? Span{false, true} : span_of(o, d, top, t_table);
    if (bodies.size() == 1) {
      if (!span.empty && !bodies[0].far_given(span)) nearer_hit(0, o, d, &t_best, &best, &best_rh);
    } else if (!span.empty) {
      for (size_t g = 0; g < cylinders.size(); ++g) {
        for (unsigned near = near_lanes(span, cylinders[g]); near != 0; near &= near - 1) {
          nearer_hit(4 * g + static_cast<size_t>(__builtin_ctz(near)), o, d, &t_best, &best,
                     &best_rh);
        }
      }
    }
    if (best >= 0) {
      const Body& b = bodies[static_cast<size_t>(best)];
      const detail::RayHit& rh = best_rh;
      hit->t = rh.t;
      hit->p = o + rh.t * d;
      V3 n = {b.c * rh.normal[0] - b.s * rh.normal[1], b.s * rh.normal[0] + b.c * rh.normal[1],
              rh.normal[2]};
      if (dot(n, d) > 0.0f) n = -1.0f * n;
      hit->n = n;
      hit->object = true;
      hit->id = best + 1;
      return true;
    }
    if (t_table == std::numeric_limits<float>::infinity()) return false;
    hit->t = t_table;
    hit->p = {o.x + t_table * d.x, o.y + t_table * d.y, 0.0f};
    hit->n = {0.0f, 0.0f, 1.0f};
    hit->object = false;
    hit->id = 0;
    return true;
  }

  // Only the objects can stand between a surface point and the light.
  bool occluded(V3 o, V3 d, float dist) const {
    if (bodies.empty()) return false;
    const float t1 = dist * 0.9999f;
    const Span span = span_of(o, d, top, t1);
    if (span.empty) return false;
    if (bodies.size() == 1) return !bodies[0].far_given(span) && blocks(0, o, d, t1);
    for (size_t g = 0; g < cylinders.size(); ++g) {
      for (unsigned near = near_lanes(span, cylinders[g]); near != 0; near &= near - 1) {
        if (blocks(4 * g + static_cast<size_t>(__builtin_ctz(near)), o, d, t1)) return true;
      }
    }
    return false;
  }

  Material material(const Hit& h) const {
    if (h.object) return bodies[static_cast<size_t>(h.id - 1)].material;
    return {texture->albedo(h.p.x, h.p.y), 0.0f, 1.0f};
  }

  // BSDF value times pi-free terms: diffuse (1 - gloss) albedo / pi + normalised Phong lobe.
  std::array<float, 3> eval(const Material& m, V3 n, V3 wo, V3 wi) const {
    if (!(m.gloss > 0.0f)) return eval_lobe(m, 0.0f, 0.0f);
    const V3 r = (2.0f * dot(n, wo)) * n - wo;
    const float cos_r = dot(r, wi);
    return eval_lobe(m, cos_r, cos_r > 0.0f ? std::pow(cos_r, m.exponent) : 0.0f);
  }
  // The same given cos_r, the cosine between wi and the mirror direction of wo, and lobe =
  // max(0, cos_r)^exponent (sample() needs the power for its pdf too: computed once).
  static std::array<float, 3> eval_lobe(const Material& m, float cos_r, float lobe) {
    const float diffuse = (1.0f - m.gloss) * kInvPi;
    float spec = 0.0f;
    if (m.gloss > 0.0f && cos_r > 0.0f)
      spec = m.gloss * (m.exponent + 2.0f) * (0.5f * kInvPi) * lobe;
    return {diffuse * m.albedo[0] + spec, diffuse * m.albedo[1] + spec,
            diffuse * m.albedo[2] + spec};
  }

  // Next-event estimation: one point on the area light (u1, u2 in [0, 1)).
  std::array<float, 3> direct(const Hit& h, const Material& m, V3 wo, float u1, float u2,
                              uint64_t* rays) const {
    const V3 q = {light_x + (u1 - 0.5f) * light_size, light_y + (u2 - 0.5f) * light_size, light_z};
    V3 w = q - h.p;
    const float d2 = dot(w, w);
    const float dist = std::sqrt(d2);
    w = (1.0f / dist) * w;
    const float cos_p = dot(h.n, w), cos_l = w.z;  // the emitter faces straight down
    if (cos_p <= 0.0f || cos_l <= 0.0f) return {0.0f, 0.0f, 0.0f};
    ++*rays;
    if (occluded(h.p + kEps * h.n, w, dist)) return {0.0f, 0.0f, 0.0f};
    const float g = light_radiance * light_area * cos_p * cos_l / d2;
    if (!h.object) {
      const float k = g * kInvPi;  // the table is purely diffuse
      return {k * m.albedo[0], k * m.albedo[1], k * m.albedo[2]};
    }
    const auto f = eval(m, h.n, wo, w);
    return {f[0] * g, f[1] * g, f[2] * g};
  }

  // Samples an incoming direction; returns false if the path ends. beta *= f cos / pdf.
  bool sample(const Hit& h, const Material& m, V3 wo, float u1, float u2, float u3, V3* wi,
              std::array<float, 3>* beta) const {
    if (m.gloss <= 0.0f) {  // cosine-weighted: f cos / pdf = albedo
      *wi = around(h.n, std::sqrt(1.0f - u1), kTwoPi * u2);
      for (int k = 0; k < 3; ++k) (*beta)[k] *= m.albedo[k];
      return true;
    }
    const float p_spec = std::clamp(3.0f * m.gloss, 0.1f, 0.5f);
    const V3 r = (2.0f * dot(h.n, wo)) * h.n - wo;
    if (u3 < p_spec) {
      *wi = around(r, std::pow(u1, 1.0f / (m.exponent + 1.0f)), kTwoPi * u2);
    } else {
      *wi = around(h.n, std::sqrt(1.0f - u1), kTwoPi * u2);
    }
    const float cos_n = dot(h.n, *wi);
    if (cos_n <= 0.0f) return false;
    const float cos_r = dot(r, *wi);
    const float lobe = std::pow(std::max(0.0f, cos_r), m.exponent);
    const float pdf =
        (1.0f - p_spec) * cos_n * kInvPi + p_spec * (m.exponent + 1.0f) * (0.5f * kInvPi) * lobe;
    if (!(pdf > 0.0f)) return false;
    const auto f = eval_lobe(m, cos_r, lobe);
    for (int k = 0; k < 3; ++k) (*beta)[k] *= f[k] * cos_n / pdf;
    return true;
  }
};

// Stratification of the first three 2-D dimensions (pixel position, light point, first bounce):
// an nx x ny grid, each dimension visiting the strata in its own random order (per pixel).
struct Strata {
  int nx = 1, ny = 1, n = 1;
  float inv_nx = 1.0f, inv_ny = 1.0f;
  std::vector<float> u0, v0;  // lower corner of each cell (no integer division in the loop)
  explicit Strata(int spp) {
    nx = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(spp))));
    ny = spp / nx;
    n = nx * ny;
    inv_nx = 1.0f / nx;
    inv_ny = 1.0f / ny;
    for (int c = 0; c < n; ++c) {
      u0.push_back(static_cast<float>(c % nx) * inv_nx);
      // The stratum's row: the integer division is intended.
      v0.push_back(static_cast<float>(c / nx) * inv_ny);  // NOLINT(bugprone-integer-division)
    }
  }
  // (u, v) in [0, 1)^2 for stratum index `cell` jittered by (ju, jv); cell < 0 (samples beyond the
  // grid, later bounces) is plain random.
  void point(int cell, float ju, float jv, float* u, float* v) const {
    if (cell < 0) {
      *u = ju;
      *v = jv;
      return;
    }
    *u = std::min(u0[cell] + ju * inv_nx, 0.99999994f);
    *v = std::min(v0[cell] + jv * inv_ny, 0.99999994f);
  }
};

// Depth, mask and hit id of pixel (x, y) from its pixel-centre ray.
void label_pixel(const Scene& sc, V3 cam, int x, int y, LinearRender& out, uint64_t* rays) {
  const V3 d = sc.primary(x + 0.5f, y + 0.5f);
  Hit hit;
  ++*rays;
  if (sc.trace(cam, d, &hit)) {
    const float depth_mm = sc.depth_mm(hit.p);
    out.depth_mm.at(x, y) = static_cast<uint16_t>(std::clamp(std::lround(depth_mm), 0L, 65535L));
    out.mask.at(x, y) = hit.object ? 255 : 0;
    out.hit_id.at(x, y) = static_cast<uint16_t>(hit.id);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

struct Renderer::Impl {
  detail::TableTexture texture;
  mutable std::mutex mutex;
  // Object BVHs by object identity; the ObjectPtr keeps the address from being reused.
  mutable std::vector<std::pair<ObjectPtr, std::shared_ptr<const detail::ObjectBvh>>> cache;

  // The empty table's linear image per (seed, exposure index): the experiment renders it for every
  // trial, and its path samples do not depend on the trial (its sensor noise does).
  struct EmptyKey {
    uint64_t seed;
    uint32_t exposure_index;
    bool operator==(const EmptyKey& k) const {
      return seed == k.seed && exposure_index == k.exposure_index;
    }
  };
  mutable std::mutex empty_mutex;
  mutable std::vector<std::pair<EmptyKey, std::shared_ptr<const LinearRender>>> empty_cache;

  Impl(const RenderOptions& o, const Camera& cam) : texture(o, cam) {}

  std::shared_ptr<const LinearRender> empty_table(const Renderer& r, const EmptyKey& key) const {
    {
      std::lock_guard<std::mutex> lock(empty_mutex);
      for (const auto& [k, img] : empty_cache) {
        if (k == key) return img;
      }
    }
    // Rendered outside the lock (two threads may both render it: same bytes, one is kept).
    auto img = std::make_shared<const LinearRender>(
        r.cached_linear({nullptr, {}}, key.seed, key.exposure_index));
    std::lock_guard<std::mutex> lock(empty_mutex);
    for (const auto& [k, cached] : empty_cache) {
      if (k == key) return cached;
    }
    if (empty_cache.size() >= 4) empty_cache.erase(empty_cache.begin());
    empty_cache.emplace_back(key, img);
    return img;
  }

  std::shared_ptr<const detail::ObjectBvh> bvh_for(const ObjectPtr& object) const {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [obj, bvh] : cache) {
      if (obj == object) return bvh;
    }
    auto bvh = std::make_shared<const detail::ObjectBvh>(object->mesh);
    if (cache.size() >= 16) cache.erase(cache.begin());
    cache.emplace_back(object, bvh);
    return bvh;
  }
};

Renderer::Renderer(const RenderOptions& options, std::shared_ptr<const LinearCache> cache)
    : options_(checked(options)),
      camera_(options_),
      cache_(std::move(cache)),
      impl_(std::make_unique<Impl>(options_, camera_)) {}

Renderer::~Renderer() = default;

LinearRender Renderer::render_linear(const SceneDesc& desc, uint64_t seed,
                                     uint32_t exposure_index) const {
  return trace_image(desc, seed, exposure_index, false);
}

LabelRender Renderer::render_labels(const SceneDesc& desc) const {
  LinearRender lin = trace_image(desc, 0, kSceneExposure, true);
  return {std::move(lin.depth_mm), std::move(lin.mask), std::move(lin.hit_id)};
}

namespace {
// The scene's objects in hit-id order: the object, then the further ones (none for the empty
// table). Throws BadInput for a further object that is missing.
std::vector<PlacedObject> placed_objects(const SceneDesc& desc) {
  std::vector<PlacedObject> placed;
  if (!desc.object) return placed;
  placed.push_back({desc.object, desc.pose});
  for (const PlacedObject& po : desc.further_objects) {
    if (!po.object) throw BadInput("render: a further object of the scene is missing");
    placed.push_back(po);
  }
  return placed;
}
}  // namespace

Image8 Renderer::render_mask(const SceneDesc& desc) const {
  const Camera& camera = desc.camera ? *desc.camera : camera_;
  const std::vector<PlacedObject> placed = placed_objects(desc);
  double u_min = std::numeric_limits<double>::infinity(), v_min = u_min;
  double u_max = -u_min, v_max = -u_min;
  bool in_front = true;
  for (const PlacedObject& po : placed) {
    const double yaw = deg_to_rad(po.pose.yaw_deg);
    const double c = std::cos(yaw), s = std::sin(yaw);
    for (const auto& v : po.object->mesh.vertices) {
      const double x = po.pose.x + c * v.x() - s * v.y(), y = po.pose.y + s * v.x() + c * v.y();
      double cam[3];
      camera.to_camera(x, y, v.z(), cam);
      if (!(cam[2] > 1e-6)) in_front = false;
      double u = 0, w = 0;
      camera.project(x, y, v.z(), &u, &w);
      u_min = std::min(u_min, u);
      u_max = std::max(u_max, u);
      v_min = std::min(v_min, w);
      v_max = std::max(v_max, w);
    }
  }
  const int w = options_.width, h = options_.height;
  PixelWindow window{0, 0, w, h};
  if (in_front && !placed.empty()) {
    // Pixel x is traced when its centre x + 0.5 is within a pixel of [u_min, u_max] (the
    // tracer's float rays against the double projection).
    auto lo = [](double a, int n) {
      return static_cast<int>(std::clamp(std::floor(a - 1.5), 0.0, static_cast<double>(n)));
    };
    auto hi = [](double a, int n) {
      return static_cast<int>(std::clamp(std::floor(a + 0.5) + 1.0, 0.0, static_cast<double>(n)));
    };
    window = {lo(u_min, w), lo(v_min, h), hi(u_max, w), hi(v_max, h)};
  }
  LinearRender lin = trace_image(desc, 0, kSceneExposure, true, &window);
  return std::move(lin.mask);
}

LinearRender Renderer::trace_image(const SceneDesc& desc, uint64_t seed, uint32_t exposure_index,
                                   bool labels_only, const PixelWindow* window) const {
  const RenderOptions& o = options_;
  const Camera& camera = desc.camera ? *desc.camera : camera_;
  const std::vector<PlacedObject> placed = placed_objects(desc);
  std::vector<std::shared_ptr<const detail::ObjectBvh>> bvhs;
  Scene sc;
  for (const PlacedObject& po : placed) {
    bvhs.push_back(impl_->bvh_for(po.object));
    const detail::ObjectBvh* bvh = bvhs.back().get();
    Body b;
    b.bvh = bvh;
    b.lo = bvh->lo();
    b.hi = bvh->hi();
    b.footprint = &bvh->footprint();
    float r2 = 0.0f;
    for (const auto& v : po.object->mesh.vertices) {
      r2 = std::max(r2, static_cast<float>(v.x() * v.x() + v.y() * v.y()));
    }
    b.radius = std::sqrt(r2) * 1.0001f + 1e-6f;  // conservative against rounding
    b.top = b.hi[2] + 1e-6f;
    const double yaw = deg_to_rad(po.pose.yaw_deg);
    b.c = static_cast<float>(std::cos(yaw));
    b.s = static_cast<float>(std::sin(yaw));
    b.tx = static_cast<float>(po.pose.x);
    b.ty = static_cast<float>(po.pose.y);
    b.material = {po.object->albedo, static_cast<float>(o.object_gloss),
                  static_cast<float>(o.object_gloss_exponent)};
    sc.add_body(b);
  }
  sc.texture = &impl_->texture;
  sc.light_x = static_cast<float>(o.light_x_m);
  sc.light_y = static_cast<float>(o.light_y_m);
  sc.light_z = static_cast<float>(o.light_height_m);
  sc.light_size = static_cast<float>(o.light_size_m);
  sc.light_area = sc.light_size * sc.light_size;
  sc.light_radiance = static_cast<float>(o.light_radiance);
  sc.ambient = static_cast<float>(o.ambient_radiance);
  sc.exposure = static_cast<float>(o.exposure);
  sc.camera_z = static_cast<float>(camera.height_m);
  sc.inv_focal = static_cast<float>(1.0 / camera.focal_px);
  sc.cx = static_cast<float>(camera.cx);
  sc.cy = static_cast<float>(camera.cy);
  sc.max_bounces = o.max_bounces;
  if (!camera.straight_down) {
    sc.general_camera = true;
    const auto& r = camera.r_w2c;
    sc.cam_pos = {static_cast<float>(camera.position[0]), static_cast<float>(camera.position[1]),
                  static_cast<float>(camera.position[2])};
    sc.cam_right = {static_cast<float>(r[0]), static_cast<float>(r[1]), static_cast<float>(r[2])};
    sc.cam_down = {static_cast<float>(r[3]), static_cast<float>(r[4]), static_cast<float>(r[5])};
    sc.cam_forward = {static_cast<float>(r[6]), static_cast<float>(r[7]), static_cast<float>(r[8])};
  }

  const int w = o.width, h = o.height, spp = o.spp;
  LinearRender out;
  if (!labels_only) out.rgb = ImageF(w, h, 3);
  out.depth_mm = Image16(w, h, 1);
  out.mask = Image8(w, h, 1);
  out.hit_id = Image16(w, h, 1);
  const Strata strata(spp);
  constexpr int kTile = 16;
  const int tiles_x = (w + kTile - 1) / kTile, tiles_y = (h + kTile - 1) / kTile;
  std::vector<uint64_t> tile_rays(static_cast<size_t>(tiles_x) * tiles_y, 0);

  auto render_tile = [&](int tile) {
    // Flush denormals to zero as Embree asks; restored so the caller's thread is left as it was.
    const unsigned csr = _mm_getcsr();
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    uint64_t rays = 0;
    std::vector<int> perm(3 * static_cast<size_t>(strata.n));
    const int x0 = (tile % tiles_x) * kTile, y0 = (tile / tiles_x) * kTile;
    const V3 cam = sc.general_camera ? sc.cam_pos : V3{0.0f, 0.0f, sc.camera_z};
    const PixelWindow all{0, 0, w, h};
    const PixelWindow& win = window ? *window : all;
    for (int y = std::max(y0, win.y0); y < std::min({y0 + kTile, h, win.y1}); ++y) {
      for (int x = std::max(x0, win.x0); x < std::min({x0 + kTile, w, win.x1}); ++x) {
        if (labels_only) {
          label_pixel(sc, cam, x, y, out, &rays);
          continue;
        }
        const uint64_t pixel = static_cast<uint64_t>(y) * w + x;
        // Path samples depend on (seed, exposure index, pixel, sample), not on the trial: the empty
        // table's linear image is one image per (seed, exposure index) (cached). The scene
        // (exposure 0) and the empty table (exposure 1) never share a sample (docs/rendering.md,
        // "Determinism"). The sensor noise is drawn per (seed, trial, exposure index).
        const uint64_t pixel_key =
            stream_key(seed, 0, Purpose::kRender, exposure_stream_index(exposure_index, pixel));
        // Per-pixel stratum orders for the three stratified dimensions.
        // (Fisher-Yates with multiply-shift indices: a bias below 2^-32 per swap, no division.)
        for (int d = 0; d < 3; ++d) {
          int* p = &perm[static_cast<size_t>(d) * strata.n];
          for (int i = 0; i < strata.n; ++i) p[i] = i;
          for (int i = strata.n - 1; i > 0; --i) {
            const uint64_t r = SampleStream::splitmix(
                pixel_key + 0x632BE59BD9B4E019ULL * (static_cast<uint64_t>(d) * 4096 + i));
            std::swap(p[i], p[((r >> 32) * static_cast<uint64_t>(i + 1)) >> 32]);
          }
        }
        label_pixel(sc, cam, x, y, out, &rays);  // depth, mask and hit id
        float acc[3] = {0.0f, 0.0f, 0.0f};
        for (int s = 0; s < spp; ++s) {
          // The sample's own stream: a pure function of (seed, exposure index, pixel, sample).
          SampleStream rng(pixel_key, static_cast<uint64_t>(s));
          const bool strat = s < strata.n;
          float u, v;
          const float j0 = uf(rng), j1 = uf(rng);
          strata.point(strat ? perm[s] : -1, j0, j1, &u, &v);
          V3 dir = sc.primary(x + u, y + v);
          V3 org = cam;
          std::array<float, 3> beta = {1.0f, 1.0f, 1.0f};
          float radiance[3] = {0.0f, 0.0f, 0.0f};
          ++rays;
          for (int depth = 0;; ++depth) {
            Hit hit;
            if (!sc.trace(org, dir, &hit)) {
              for (int k = 0; k < 3; ++k) radiance[k] += beta[k] * sc.ambient;
              break;
            }
            const Material m = sc.material(hit);
            const V3 wo = -1.0f * dir;
            float l1, l2;
            const float k0 = uf(rng), k1 = uf(rng);
            strata.point(depth == 0 && strat ? perm[strata.n + s] : -1, k0, k1, &l1, &l2);
            const auto ld = sc.direct(hit, m, wo, l1, l2, &rays);
            for (int k = 0; k < 3; ++k) radiance[k] += beta[k] * ld[k];
            if (depth == sc.max_bounces) break;
            float b1, b2;
            const float k2 = uf(rng), k3 = uf(rng), lobe = uf(rng);
            strata.point(depth == 0 && strat ? perm[2 * strata.n + s] : -1, k2, k3, &b1, &b2);
            V3 wi;
            if (!sc.sample(hit, m, wo, b1, b2, lobe, &wi, &beta)) break;
            if (depth >= 1) {  // Russian roulette from the second bounce on
              const float q = std::clamp(std::max({beta[0], beta[1], beta[2]}), 0.05f, 0.95f);
              if (uf(rng) >= q) break;
              for (float& b : beta) b /= q;
            }
            org = hit.p + kEps * hit.n;
            dir = wi;
            ++rays;
          }
          for (int k = 0; k < 3; ++k) acc[k] += radiance[k];
        }
        const float scale = sc.exposure / spp;
        for (int k = 0; k < 3; ++k) out.rgb.at(x, y, k) = acc[k] * scale;
      }
    }
    tile_rays[tile] = rays;
    _mm_setcsr(csr);
  };

  const int n_tiles = tiles_x * tiles_y;
  auto run = [&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, n_tiles, 1),
                      [&](const tbb::blocked_range<int>& r) {
                        for (int t = r.begin(); t != r.end(); ++t) render_tile(t);
                      });
  };
  if (o.threads > 0) {
    tbb::task_arena arena(o.threads);
    arena.execute(run);
  } else {
    run();
  }
  for (uint64_t r : tile_rays) out.rays += r;
  return out;
}

LinearRender Renderer::cached_linear(const SceneDesc& desc, uint64_t seed,
                                     uint32_t exposure_index) const {
  if (!cache_) return render_linear(desc, seed, exposure_index);
  const std::string key = linear_cache_key(options_, desc, seed, exposure_index, cache_->salt());
  if (std::optional<LinearRender> hit = cache_->load(key)) return std::move(*hit);
  LinearRender lin = render_linear(desc, seed, exposure_index);
  cache_->store(key, lin);
  return lin;
}

RenderOutput Renderer::render(const SceneDesc& desc, uint64_t seed, uint64_t trial,
                              uint32_t exposure_index) const {
  const auto t0 = std::chrono::steady_clock::now();
  RenderOutput out;
  if (desc.object || (desc.camera && !desc.camera->straight_down)) {
    LinearRender lin = cached_linear(desc, seed, exposure_index);
    out.rgb = apply_sensor(lin.rgb, options_, seed, trial, exposure_index);
    out.depth_mm = std::move(lin.depth_mm);
    out.mask = std::move(lin.mask);
    out.hit_id = std::move(lin.hit_id);
    out.rays = lin.rays;
  } else {
    const std::shared_ptr<const LinearRender> empty =
        impl_->empty_table(*this, {seed, exposure_index});
    out.rgb = apply_sensor(empty->rgb, options_, seed, trial, exposure_index);
    out.depth_mm = empty->depth_mm;
    out.mask = empty->mask;
    out.hit_id = empty->hit_id;
    out.rays = 0;  // nothing traced: the cached image of this (seed, exposure index)
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace graspcue::render
