#pragma once
// Writers for the mesh test corpus: every file the mesh tests load is written by the tests.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/object.h"

namespace graspcue::mesh::testing {

namespace fs = std::filesystem;

// A fresh folder per test binary run.
inline fs::path scratch_dir() {
  static const fs::path dir = [] {
    std::string tmpl = (fs::temp_directory_path() / "graspcue_mesh_test_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return fs::path(tmpl);
  }();
  return dir;
}

inline std::string write_bytes(const std::string& name, const std::string& bytes) {
  const fs::path p = scratch_dir() / name;
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return p.string();
}

inline TriangleMesh translated(TriangleMesh m, const Eigen::Vector3d& t, double scale = 1.0) {
  for (auto& v : m.vertices) v = scale * v + t;
  return m;
}

inline std::string obj_text(const TriangleMesh& m) {
  std::ostringstream s;
  s.precision(9);
  s << "# written by the graspcue mesh tests\no object\n";
  for (const auto& v : m.vertices) s << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : m.triangles) {
    s << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
  return s.str();
}

inline Eigen::Vector3f face_normal(const TriangleMesh& m, const std::array<int, 3>& t) {
  const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
  Eigen::Vector3d n = (b - a).cross(c - a);
  if (n.norm() > 0) n.normalize();
  return n.cast<float>();
}

inline std::string stl_ascii_text(const TriangleMesh& m) {
  std::ostringstream s;
  s.precision(9);
  s << "solid object\n";
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f n = face_normal(m, t);
    s << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const auto& v = m.vertices[t[k]];
      s << "   vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    s << "  endloop\n endfacet\n";
  }
  s << "endsolid object\n";
  return s.str();
}

template <class T>
void put(std::string* s, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  s->append(raw, sizeof(T));
}

// Binary STL; `declared` overrides the triangle count in the header (huge-count attacks).
inline std::string stl_binary_bytes(const TriangleMesh& m, int64_t declared = -1) {
  std::string s(80, ' ');
  s.replace(0, 20, "binary graspcue test");  // must not start with "solid"
  put<uint32_t>(&s, static_cast<uint32_t>(declared >= 0 ? declared : m.triangles.size()));
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f n = face_normal(m, t);
    for (int k = 0; k < 3; ++k) put<float>(&s, n[k]);
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c) put<float>(&s, static_cast<float>(m.vertices[t[k]][c]));
    }
    put<uint16_t>(&s, 0);
  }
  return s;
}

inline std::string ply_ascii_text(const TriangleMesh& m, int64_t declared_vertices = -1) {
  std::ostringstream s;
  s.precision(9);
  s << "ply\nformat ascii 1.0\ncomment graspcue test\n";
  s << "element vertex "
    << (declared_vertices >= 0 ? declared_vertices : int64_t(m.vertices.size()))
    << "\nproperty float x\nproperty float y\nproperty float z\n";
  s << "element face " << m.triangles.size() << "\nproperty list uchar int vertex_indices\n";
  s << "end_header\n";
  for (const auto& v : m.vertices) s << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : m.triangles) s << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  return s.str();
}

inline std::string ply_binary_bytes(const TriangleMesh& m, int64_t declared_faces = -1) {
  std::ostringstream h;
  h << "ply\nformat binary_little_endian 1.0\nelement vertex " << m.vertices.size()
    << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
    << (declared_faces >= 0 ? declared_faces : int64_t(m.triangles.size()))
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string s = h.str();
  for (const auto& v : m.vertices) {
    for (int c = 0; c < 3; ++c) put<float>(&s, static_cast<float>(v[c]));
  }
  for (const auto& t : m.triangles) {
    put<uint8_t>(&s, 3);
    for (int k = 0; k < 3; ++k) put<int32_t>(&s, t[k]);
  }
  return s;
}

}  // namespace graspcue::mesh::testing
