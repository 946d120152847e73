#include "vision/features.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.h"
#include "core/errors.h"

namespace graspcue::vision {

const char* kind_name(PrimitiveKind kind) {
  return kind == PrimitiveKind::kEdgel ? "edgel" : "texel";
}

PrimitiveKind parse_kind(const std::string& name, const std::string& what) {
  if (name == "edgel") return PrimitiveKind::kEdgel;
  if (name == "texel") return PrimitiveKind::kTexel;
  throw BadInput(what + ": unknown primitive kind '" + name + "' (expected edgel or texel)");
}

namespace {

int pattern_size(PrimitiveKind kind) {
  return kind == PrimitiveKind::kEdgel ? kEdgelSize : kTexelSize;
}

// --- JSON -------------------------------------------------------------------------------------

double number_field(const nlohmann::json& j, const char* key, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) throw BadInput("feature: " + where + " lacks \"" + key + "\"");
  if (!it->is_number()) throw BadInput("feature: " + where + " \"" + key + "\" is not a number");
  const double v = it->get<double>();
  if (!std::isfinite(v) || std::fabs(v) > 1e9) {
    throw BadInput("feature: " + where + " \"" + key + "\" is not a finite number of sane size");
  }
  return v;
}

Primitive primitive_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw BadInput("feature: " + where + " is not a JSON object");
  auto kind_it = j.find("kind");
  if (kind_it == j.end()) throw BadInput("feature: " + where + " lacks \"kind\"");
  if (!kind_it->is_string()) throw BadInput("feature: " + where + " \"kind\" is not a string");
  Primitive p;
  p.kind = parse_kind(kind_it->get<std::string>(), "feature: " + where);
  auto vec_it = j.find("vector");
  if (vec_it == j.end()) throw BadInput("feature: " + where + " lacks \"vector\"");
  if (!vec_it->is_array()) throw BadInput("feature: " + where + " \"vector\" is not an array");
  const size_t want = static_cast<size_t>(pattern_size(p.kind));
  if (vec_it->size() != want) {
    throw BadInput("feature: " + where + " \"vector\" has " + std::to_string(vec_it->size()) +
                   " numbers, a " + kind_name(p.kind) + " has " + std::to_string(want));
  }
  for (const auto& v : *vec_it) {
    if (!v.is_number()) throw BadInput("feature: " + where + " \"vector\" holds a non-number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::fabs(d) > 1e30) {
      throw BadInput("feature: " + where + " \"vector\" holds a non-finite number");
    }
    p.pattern.push_back(static_cast<float>(d));
  }
  return p;
}

nlohmann::json primitive_json(const Primitive& p) {
  nlohmann::json v = nlohmann::json::array();
  for (float f : p.pattern) v.push_back(static_cast<double>(f));
  return {{"kind", kind_name(p.kind)}, {"vector", v}};
}

// --- matching ---------------------------------------------------------------------------------

struct PreparedPart {
  PrimitiveKind kind;
  float unit[18] = {};  // pattern / |pattern| (zeros for a zero pattern: it matches nowhere)
  float d = 0, cos_phi = 1, sin_phi = 0, cos_psi = 1, sin_psi = 0;
};

struct Prepared {
  std::vector<PreparedPart> parts;
};

Prepared prepare(const Feature& f) {
  if (f.parts.empty()) throw BadInput("feature: has no parts");
  Prepared p;
  for (const auto& part : f.parts) {
    PreparedPart q;
    q.kind = part.prim.kind;
    const int n = pattern_size(q.kind);
    if (static_cast<int>(part.prim.pattern.size()) != n) {
      throw BadInput(std::string("feature: a ") + kind_name(q.kind) + " pattern needs " +
                     std::to_string(n) + " numbers");
    }
    double norm2 = 0;
    for (float v : part.prim.pattern) norm2 += static_cast<double>(v) * v;
    const double inv = norm2 > 0 ? 1.0 / std::sqrt(norm2) : 0.0;
    for (int i = 0; i < n; ++i) q.unit[i] = static_cast<float>(part.prim.pattern[i] * inv);
    q.d = static_cast<float>(part.d_px);
    q.cos_phi = static_cast<float>(std::cos(deg_to_rad(part.phi_deg)));
    q.sin_phi = static_cast<float>(std::sin(deg_to_rad(part.phi_deg)));
    q.cos_psi = static_cast<float>(std::cos(deg_to_rad(part.psi_deg)));
    q.sin_psi = static_cast<float>(std::sin(deg_to_rad(part.psi_deg)));
    p.parts.push_back(q);
  }
  return p;
}

inline float clamp01(float v) { return v > 0.f ? (v < 1.f ? v : 1.f) : 0.f; }

// Cosine of a unit edgel pattern with the fine gradient (lx, ly) steered by m.
inline float edgel_cosine(const PreparedPart& part, const SteerMatrix& m, float lx, float ly) {
  const float u = m.m[0] * lx + m.m[1] * ly;
  const float v = m.m[2] * lx + m.m[3] * ly;
  const float n2 = u * u + v * v;
  return n2 > 0.f ? (part.unit[0] * u + part.unit[1] * v) / std::sqrt(n2) : 0.f;
}

// Cosine of a unit pattern with the basis b at a pixel steered by m (edgel: fine order 1).
inline float steered_cosine(const PreparedPart& part, const SteerMatrix& m, const float* b) {
  if (part.kind == PrimitiveKind::kEdgel) return edgel_cosine(part, m, b[0], b[1]);
  float s[18];
  steer_fast(m, b, s, 2);
  float dot = 0.f, n2 = 0.f;
  for (int k = 0; k < 18; ++k) {
    dot += part.unit[k] * s[k];
    n2 += s[k] * s[k];
  }
  return n2 > 0.f ? dot / std::sqrt(n2) : 0.f;
}

// Cosine of a unit texel pattern with the texel at pixel `index` steered by m, without steering
// the texel: the pattern is turned back instead (q = M^T p, once per anchor), and the steered
// texel's length comes from the pixel's invariant jet size minus the terms by which the plain
// length differs from it: |M b|^2 = J - sum over scales (L_uv^2 + 2 L_uuv^2 + 2 L_uvv^2).
struct TurnedTexel {
  float q[18];
  float r2[3], r3a[4], r3b[4];  // rows of M giving L_uv, L_uuv, L_uvv
  TurnedTexel(const PreparedPart& part, const SteerMatrix& sm) {
    const float* m = sm.m.data();
    for (int sc = 0; sc < 2; ++sc) {
      const float* p = part.unit + sc * 9;
      float* o = q + sc * 9;
      for (int n = 1; n <= 3; ++n) {
        const float* mn = m + SteerMatrix::offset(n);
        for (int i = 0; i <= n; ++i) {
          float acc = 0.f;
          for (int k = 0; k <= n; ++k) acc += mn[k * (n + 1) + i] * p[order_offset(n) + k];
          o[order_offset(n) + i] = acc;
        }
      }
    }
    for (int i = 0; i < 3; ++i) r2[i] = m[7 + i];
    for (int i = 0; i < 4; ++i) r3a[i] = m[17 + i], r3b[i] = m[21 + i];
  }
  float cosine(const float* b, float jet_norm2) const {
    float dot = 0.f;
    for (int k = 0; k < 18; ++k) dot += q[k] * b[k];
    float corr = 0.f;
    for (int sc = 0; sc < 2; ++sc) {
      const float* c = b + sc * 9;
      const float luv = r2[0] * c[2] + r2[1] * c[3] + r2[2] * c[4];
      const float luuv = r3a[0] * c[5] + r3a[1] * c[6] + r3a[2] * c[7] + r3a[3] * c[8];
      const float luvv = r3b[0] * c[5] + r3b[1] * c[6] + r3b[2] * c[7] + r3b[3] * c[8];
      corr += luv * luv + 2.f * (luuv * luuv + luvv * luvv);
    }
    const float n2 = jet_norm2 - corr;
    return n2 > 0.f ? dot / std::sqrt(n2) : 0.f;
  }
};

// Similarity of constituent j >= 1 for an anchor at (ax, ay) with direction (c0, s0): its vector
// steered to the expected orientation theta0 + psi, best over the +-radius neighbourhood of x_j
// (centre first). With the min rule a value >= `enough` cannot change the compound, so the search
// stops there (the result is then >= enough and the minimum is the same as with the full search).
float constituent_similarity(const PreparedPart& part, const ImagePlanes& planes, int ax, int ay,
                             float c0, float s0, int radius, float enough) {
  const float cp = c0 * part.cos_phi - s0 * part.sin_phi;  // cos(theta0 + phi)
  const float sp = s0 * part.cos_phi + c0 * part.sin_phi;
  const int xj = static_cast<int>(std::floor(ax + part.d * cp + 0.5f));
  const int yj = static_cast<int>(std::floor(ay - part.d * sp + 0.5f));  // rows run down, y up
  const float ce = c0 * part.cos_psi - s0 * part.sin_psi;  // expected orientation theta0 + psi
  const float se = s0 * part.cos_psi + c0 * part.sin_psi;
  const SteerMatrix m = steer_matrix_fast(ce, se);
  const bool texel = part.kind == PrimitiveKind::kTexel;
  const TurnedTexel turned =
      texel ? TurnedTexel(part, m) : TurnedTexel(part, steer_matrix_fast(1, 0));
  float best = 0.f;
  for (int step = 0; step < (2 * radius + 1) * (2 * radius + 1); ++step) {
    // step 0 is the centre, then the rest of the square in row-major order.
    int dx = 0, dy = 0;
    if (step > 0) {
      const int cell = step - 1 < ((2 * radius + 1) * (2 * radius + 1)) / 2 ? step - 1 : step;
      dx = cell % (2 * radius + 1) - radius;
      dy = cell / (2 * radius + 1) - radius;
    }
    const int x = xj + dx, y = yj + dy;
    if (x < 0 || y < 0 || x >= planes.width() || y >= planes.height()) continue;
    const int index = y * planes.width() + x;
    // An edgel reads 2 of the 18 basis planes.
    const float sim =
        texel ? turned.cosine(planes.basis(index).v, planes.jet_norm2(index))
              : edgel_cosine(part, m, planes.component(index, 0), planes.component(index, 1));
    best = std::max(best, sim);
    if (best >= enough) break;
  }
  return clamp01(best);
}

struct Combine {
  bool product;
  float operator()(float a, float b) const { return product ? a * b : std::min(a, b); }
};

// Strength of a compound anchored at pixel `index` given its anchor similarity s0; stops early
// (returning a value that fails `beats`) once the running bound cannot beat (best, best_e).
template <class Beats>
float compound_at(const Prepared& f, const ImagePlanes& planes, int index, float s0,
                  const VisionOptions& options, Combine combine, Beats beats) {
  const int ax = index % planes.width(), ay = index / planes.width();
  float c0, sn0;
  planes.direction(index, &c0, &sn0);
  float value = s0;
  for (size_t j = 1; j < f.parts.size(); ++j) {
    if (!beats(value)) return value;
    const float enough = combine.product ? 2.f : value;  // product: always the full search
    value = combine(value, constituent_similarity(f.parts[j], planes, ax, ay, c0, sn0,
                                                  options.match_radius_px, enough));
  }
  return value;
}

Match make_match(const ImagePlanes& planes, int index, float strength) {
  Match m;
  m.found = true;
  m.strength = strength;
  m.x = index % planes.width();
  m.y = index / planes.width();  // NOLINT(bugprone-integer-division): the row, intended
  m.orientation_deg = planes.orientation_deg(static_cast<int>(m.x), static_cast<int>(m.y));
  return m;
}

constexpr int kChunk = 256;    // evaluation pixels per pass (18 x 256 floats stay in L1)
constexpr size_t kBlock = 16;  // features per block

// Evaluates features [begin, end): the anchor similarities of the whole block are computed chunk
// by chunk over the steered planes (each chunk read once per block, from cache), then compounds
// are refined with branch and bound.
void evaluate_block(const std::vector<Prepared>& prepared, size_t begin, size_t end,
                    const ImagePlanes& planes, const VisionOptions& options,
                    std::vector<Match>& out) {
  const int n = planes.eval_count();
  if (n == 0) {
    for (size_t f = begin; f < end; ++f) out[f] = Match{};
    return;
  }
  const auto& has_grad = planes.eval_has_gradient();
  const Combine combine{options.compound_rule == "product"};
  struct State {
    float best = -1.f;
    int best_e = 0;
    std::vector<float> s0;  // compounds: anchor similarity per eval pixel
  };
  std::vector<State> st(end - begin);
  for (size_t f = begin; f < end; ++f) {
    if (prepared[f].parts.size() > 1) st[f - begin].s0.resize(n);
  }
  alignas(64) float acc[kChunk];
  for (int start = 0; start < n; start += kChunk) {
    const int len = std::min(kChunk, n - start);
    for (size_t f = begin; f < end; ++f) {
      const PreparedPart& a = prepared[f].parts[0];
      State& s = st[f - begin];
      if (a.kind == PrimitiveKind::kEdgel) {
        // The anchor edgel is steered to its own orientation: (|grad|, 0), so its cosine with the
        // pattern is the same at every pixel with a gradient.
        const float sim = clamp01(a.unit[0]);
        for (int i = 0; i < len; ++i) acc[i] = has_grad[start + i] ? sim : 0.f;
      } else {
        std::fill(acc, acc + len, 0.f);
        for (int c = 0; c < 18; ++c) {
          const float w = a.unit[c];
          const float* __restrict col = planes.unit_texel(c) + start;
          for (int i = 0; i < len; ++i) acc[i] += w * col[i];
        }
        for (int i = 0; i < len; ++i) acc[i] = clamp01(acc[i]);
      }
      if (!s.s0.empty()) {
        std::copy(acc, acc + len, s.s0.begin() + start);
      } else {
        float mx = acc[0];
        for (int i = 1; i < len; ++i) mx = std::max(mx, acc[i]);
        if (mx > s.best) {
          int i = 0;
          while (acc[i] < mx) ++i;
          s.best = mx;
          s.best_e = start + i;
        }
      }
    }
  }
  // Compounds: seed each bound with the compound at its best anchor, then scan the anchors in
  // row-major order; an anchor can only win with a larger value, or an equal one earlier in the
  // order. The block's compounds share the scan (anchor-major), so the basis around the current
  // anchor is read from cache by all of them instead of streaming the whole image once per
  // feature; each feature still sees its anchors in ascending order, so its result is the same.
  const auto& eval = planes.eval_pixels();
  std::vector<size_t> compounds;
  for (size_t f = begin; f < end; ++f) {
    State& s = st[f - begin];
    if (s.s0.empty()) continue;
    compounds.push_back(f);
    const int seed = static_cast<int>(std::max_element(s.s0.begin(), s.s0.end()) - s.s0.begin());
    s.best_e = seed;
    s.best = compound_at(prepared[f], planes, eval[seed], s.s0[seed], options, combine,
                         [](float) { return true; });
  }
  if (!compounds.empty()) {
    for (int e = 0; e < n; ++e) {
      for (size_t f : compounds) {
        State& s = st[f - begin];
        auto beats = [&](float v) { return v > s.best || (v == s.best && e < s.best_e); };
        if (e == s.best_e || !beats(s.s0[e])) continue;
        const float v = compound_at(prepared[f], planes, eval[e], s.s0[e], options, combine, beats);
        if (beats(v)) {
          s.best = v;
          s.best_e = e;
        }
      }
    }
  }
  for (size_t f = begin; f < end; ++f) {
    const State& s = st[f - begin];
    out[f] = make_match(planes, eval[s.best_e], s.best);
  }
}

}  // namespace

Feature Feature::primitive(PrimitiveKind kind, std::vector<float> pattern) {
  Feature f;
  f.parts.push_back(Part{Primitive{kind, std::move(pattern)}, 0, 0, 0});
  return f;
}

nlohmann::json Feature::to_json() const {
  if (parts.size() == 1) return primitive_json(parts[0].prim);
  nlohmann::json list = nlohmann::json::array();
  for (const auto& part : parts) {
    nlohmann::json j = primitive_json(part.prim);
    j["d_px"] = part.d_px;
    j["phi_deg"] = part.phi_deg;
    j["psi_deg"] = part.psi_deg;
    list.push_back(j);
  }
  return {{"order", parts.size()}, {"parts", list}};
}

Feature Feature::from_json(const nlohmann::json& j) {
  if (!j.is_object()) throw BadInput("feature: expected a JSON object");
  Feature f;
  auto parts_it = j.find("parts");
  if (parts_it == j.end()) {
    f.parts.push_back(Part{primitive_from_json(j, "primitive"), 0, 0, 0});
    return f;
  }
  if (!parts_it->is_array() || parts_it->empty() || parts_it->size() > 8) {
    throw BadInput("feature: \"parts\" must be an array of 1 to 8 primitives");
  }
  for (size_t i = 0; i < parts_it->size(); ++i) {
    const auto& pj = (*parts_it)[i];
    const std::string where = "part " + std::to_string(i);
    Part part{primitive_from_json(pj, where), 0, 0, 0};
    if (i > 0) {  // part 0 defines the origin and frame; its placement fields are ignored
      part.d_px = number_field(pj, "d_px", where);
      part.phi_deg = number_field(pj, "phi_deg", where);
      part.psi_deg = number_field(pj, "psi_deg", where);
      if (part.d_px < 0 || part.d_px > 1e5)
        throw BadInput("feature: " + where + " \"d_px\" out of range");
    }
    f.parts.push_back(std::move(part));
  }
  auto order_it = j.find("order");
  if (order_it != j.end() &&
      (!order_it->is_number_integer() ||
       order_it->get<long long>() != static_cast<long long>(f.parts.size()))) {
    throw BadInput("feature: \"order\" does not match the number of parts");
  }
  return f;
}

Match evaluate(const Feature& feature, const ImagePlanes& planes, const VisionOptions& options) {
  std::vector<Prepared> prepared{prepare(feature)};
  std::vector<Match> out(1);
  evaluate_block(prepared, 0, 1, planes, options, out);
  return out[0];
}

std::vector<Match> evaluate_all(const std::vector<Feature>& features, const ImagePlanes& planes,
                                const VisionOptions& options) {
  std::vector<Prepared> prepared;
  prepared.reserve(features.size());
  for (const auto& f : features) prepared.push_back(prepare(f));
  std::vector<Match> out(features.size());
  const size_t blocks = (features.size() + kBlock - 1) / kBlock;
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, blocks, 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t b = r.begin(); b < r.end(); ++b) {
          evaluate_block(prepared, b * kBlock, std::min(features.size(), (b + 1) * kBlock), planes,
                         options, out);
        }
      });
  return out;
}

Match evaluate_at(const Feature& feature, const ImagePlanes& planes, int x, int y,
                  const VisionOptions& options) {
  if (!planes.contains(x, y)) throw BadInput("feature: pixel outside the image");
  const Prepared p = prepare(feature);
  const int index = y * planes.width() + x;
  float c0, s0;
  planes.direction(index, &c0, &s0);
  const float anchor =
      clamp01(steered_cosine(p.parts[0], steer_matrix_fast(c0, s0), planes.basis(index).v));
  const Combine combine{options.compound_rule == "product"};
  const float v =
      compound_at(p, planes, index, anchor, options, combine, [](float) { return true; });
  return make_match(planes, index, v);
}

namespace {
// The primitive whose pattern is the steered vector at pixel `index` (row-major).
Feature primitive_at(const ImagePlanes& planes, int index, PrimitiveKind kind, int* source_x,
                     int* source_y) {
  const int x = index % planes.width(), y = index / planes.width();
  if (source_x) *source_x = x;
  if (source_y) *source_y = y;
  return Feature::primitive(kind, response_at(planes, x, y, kind, nullptr));
}
}  // namespace

Feature sample_primitive(const ImagePlanes& planes, PrimitiveKind kind, Rng& rng,
                         const VisionOptions& /*options*/, int* source_x, int* source_y) {
  int index;
  const auto& salient = planes.salient();
  if (!salient.empty()) {
    index = salient[rng.below(salient.size())];
  } else {
    index = 0;
    float best = -1.f;
    for (int i = 0; i < planes.width() * planes.height(); ++i) {
      const float m = planes.magnitude(i % planes.width(), i / planes.width());
      if (m > best) best = m, index = i;
    }
    if (!(best > 0.f))
      throw RunFailure("vision: cannot sample a feature from an image without gradient");
  }
  return primitive_at(planes, index, kind, source_x, source_y);
}

Feature sample_primitive_in_window(const ImagePlanes& planes, PrimitiveKind kind, double center_x,
                                   double center_y, double radius_px, Rng& rng,
                                   const VisionOptions& options, int* source_x, int* source_y) {
  std::vector<int> candidates;
  if (radius_px > 0) {
    for (int index : planes.salient()) {
      const int col = index % planes.width(), row = index / planes.width();
      const double dx = col - center_x, dy = row - center_y;
      if (dx * dx + dy * dy <= radius_px * radius_px) candidates.push_back(index);
    }
  }
  if (candidates.empty()) return sample_primitive(planes, kind, rng, options, source_x, source_y);
  return primitive_at(planes, candidates[rng.below(candidates.size())], kind, source_x, source_y);
}

std::optional<Feature> expand(const Feature& feature, const Match& best_match,
                              const ImagePlanes& planes, Rng& rng, const VisionOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw BadInput(error);
  if (feature.order() >= options.max_order || feature.order() < 1 || !best_match.found) {
    return std::nullopt;
  }
  const int x0 = static_cast<int>(std::lround(best_match.x));
  const int y0 = static_cast<int>(std::lround(best_match.y));
  if (!planes.contains(x0, y0)) return std::nullopt;
  const PrimitiveKind kind = rng.uniform() < options.expand_texel_probability
                                 ? PrimitiveKind::kTexel
                                 : PrimitiveKind::kEdgel;
  const double r_max = options.expand_radius_px, r_min = options.expand_min_radius_px;
  const int r = static_cast<int>(std::floor(r_max));
  std::vector<int> candidates;
  for (int y = std::max(0, y0 - r); y <= std::min(planes.height() - 1, y0 + r); ++y) {
    for (int x = std::max(0, x0 - r); x <= std::min(planes.width() - 1, x0 + r); ++x) {
      const double d2 =
          static_cast<double>(x - x0) * (x - x0) + static_cast<double>(y - y0) * (y - y0);
      if (d2 < r_min * r_min || d2 > r_max * r_max) continue;
      const int index = y * planes.width() + x;
      if (planes.is_salient(index)) candidates.push_back(index);
    }
  }
  if (candidates.empty()) return std::nullopt;
  const int pick = candidates[rng.below(candidates.size())];
  const int xj = pick % planes.width(), yj = pick / planes.width();
  const double theta0 = planes.orientation_deg(x0, y0);
  double theta_j = 0;
  std::vector<float> pattern = response_at(planes, xj, yj, kind, &theta_j);
  const double dx = xj - x0, dy_up = y0 - yj;  // image axes, y up
  Feature::Part part;
  part.prim = Primitive{kind, std::move(pattern)};
  part.d_px = std::hypot(dx, dy_up);
  part.phi_deg = wrap_deg(rad_to_deg(std::atan2(dy_up, dx)) - theta0);
  part.psi_deg = wrap_deg(theta_j - theta0);
  Feature out = feature;
  out.parts.push_back(std::move(part));
  return out;
}

}  // namespace graspcue::vision
