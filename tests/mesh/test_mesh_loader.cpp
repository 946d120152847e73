// The mesh loader on good files (OBJ, STL binary and ASCII, PLY ASCII and binary) of shapes with
// known extents and volumes, and on a corpus of bad files written here, each of which must end
// in one BadInput naming the file, within seconds.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "core/errors.h"
#include "core/rng.h"
#include "mesh/mesh_loader.h"
#include "mesh/mesh_properties.h"
#include "tests/mesh/mesh_files.h"

namespace graspcue::mesh {
namespace {

using namespace graspcue::mesh::testing;

const TriangleMesh& box_mesh() {  // 8 x 5 x 4 cm, outward, z from 0 to 0.04
  static const TriangleMesh m = make_builtin_object("box")->mesh;
  return m;
}
const TriangleMesh& prism_mesh() {  // equilateral, 6 cm sides, 4 cm high
  static const TriangleMesh m = make_builtin_object("triangle")->mesh;
  return m;
}
const double kBoxVolume = 0.08 * 0.05 * 0.04;
const double kPrismVolume = std::sqrt(3.0) / 4.0 * 0.06 * 0.06 * 0.04;

// Files store floats: extents agree to float precision.
constexpr double kTol = 1e-6;

void expect_object(const ObjectPtr& obj, const Eigen::Vector3d& size, double volume) {
  ASSERT_TRUE(obj);
  EXPECT_EQ(obj->kind, ShapeKind::kMesh);
  EXPECT_NEAR(obj->size.x(), size.x(), kTol);
  EXPECT_NEAR(obj->size.y(), size.y(), kTol);
  EXPECT_NEAR(obj->size.z(), size.z(), kTol);
  EXPECT_NEAR(obj->mass_kg, 600.0 * volume, 600.0 * volume * 1e-4);
  EXPECT_DOUBLE_EQ(obj->friction, 0.5);
  EXPECT_DOUBLE_EQ(obj->symmetry_period_deg, 360.0);
  const MeshProperties p = measure_mesh(obj->mesh);
  // Resting on z = 0 at its lowest point, centred on its bounding box in xy.
  EXPECT_NEAR(p.min.z(), 0.0, 1e-12);
  EXPECT_NEAR(p.max.z(), size.z(), kTol);
  EXPECT_NEAR(p.min.x() + p.max.x(), 0.0, 1e-9);
  EXPECT_NEAR(p.min.y() + p.max.y(), 0.0, 1e-9);
  // Outward winding and closed.
  EXPECT_NEAR(p.signed_volume_m3, volume, volume * 1e-4);
  EXPECT_EQ(p.boundary_edges, 0u);
  EXPECT_EQ(p.misoriented_edges, 0u);
}

// Far from the origin and shifted, so that the re-centring is exercised.
const Eigen::Vector3d kOffset(0.3, -0.2, 0.15);

TEST(MeshLoader, ObjBox) {
  const std::string path = write_bytes("box.obj", obj_text(translated(box_mesh(), kOffset)));
  expect_object(load_mesh_object(path, 1.0, 'z'), {0.08, 0.05, 0.04}, kBoxVolume);
}

TEST(MeshLoader, ObjWithQuadFacesIsTriangulated) {
  std::string text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n";
  text += "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  const std::string path = write_bytes("quads_mm.obj", text);
  // A unit cube in "centimetres" scaled to 3 cm.
  expect_object(load_mesh_object(path, 0.03, 'z'), {0.03, 0.03, 0.03}, 0.03 * 0.03 * 0.03);
}

TEST(MeshLoader, BinaryStlPrism) {
  const std::string path =
      write_bytes("prism.stl", stl_binary_bytes(translated(prism_mesh(), kOffset)));
  expect_object(load_mesh_object(path, 1.0, 'z'), {0.06 * std::sqrt(3.0) / 2.0, 0.06, 0.04},
                kPrismVolume);
}

TEST(MeshLoader, AsciiStlBoxInMillimetres) {
  const std::string path =
      write_bytes("box_mm.stl", stl_ascii_text(translated(box_mesh(), 1000.0 * kOffset, 1000.0)));
  expect_object(load_mesh_object(path, 0.001, 'z'), {0.08, 0.05, 0.04}, kBoxVolume);
}

TEST(MeshLoader, AsciiAndBinaryPly) {
  const std::string ascii = write_bytes("box.ply", ply_ascii_text(translated(box_mesh(), kOffset)));
  expect_object(load_mesh_object(ascii, 1.0, 'z'), {0.08, 0.05, 0.04}, kBoxVolume);
  const std::string binary = write_bytes("prism_bin.ply", ply_binary_bytes(prism_mesh()));
  expect_object(load_mesh_object(binary, 1.0, 'z'), {0.06 * std::sqrt(3.0) / 2.0, 0.06, 0.04},
                kPrismVolume);
}

TEST(MeshLoader, YUpFilesAreTurnedUpright) {
  // The box authored y-up: its 4 cm height along +y, its 5 cm depth along -z.
  TriangleMesh m = box_mesh();
  for (auto& v : m.vertices) v = Eigen::Vector3d(v.x(), v.z(), -v.y());
  const std::string path = write_bytes("box_yup.obj", obj_text(m));
  expect_object(load_mesh_object(path, 1.0, 'y'), {0.08, 0.05, 0.04}, kBoxVolume);
  // Read as z-up it lies on its side.
  const ObjectPtr side = load_mesh_object(path, 1.0, 'z');
  EXPECT_NEAR(side->size.z(), 0.05, kTol);
}

TEST(MeshLoader, InwardWindingIsTurnedOutward) {
  TriangleMesh m = box_mesh();
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  const std::string path = write_bytes("box_inward.stl", stl_binary_bytes(m));
  expect_object(load_mesh_object(path, 1.0, 'z'), {0.08, 0.05, 0.04}, kBoxVolume);
}

TEST(MeshLoader, ResolveObjectBuiltinsAndPaths) {
  EXPECT_EQ(resolve_object("box")->kind, ShapeKind::kBox);
  EXPECT_DOUBLE_EQ(resolve_object("triangle")->symmetry_period_deg, 120.0);
  const std::string path = write_bytes("resolve.obj", obj_text(box_mesh()));
  const ObjectPtr a = resolve_object(path);
  EXPECT_EQ(a->kind, ShapeKind::kMesh);
  EXPECT_EQ(a->name, path);
  // Nothing is cached: each call imports anew (the run keeps what it resolved), with equal results.
  const ObjectPtr b = resolve_object(path);
  EXPECT_NE(b.get(), a.get());
  EXPECT_EQ(b->size, a->size);
  EXPECT_DOUBLE_EQ(b->mass_kg, a->mass_kg);
  // A different scale is a different object.
  EXPECT_NEAR(resolve_object(path, 2.0)->size.x(), 0.16, kTol);
  EXPECT_THROW(resolve_object("bx"), BadInput);
  // Scale and up apply to meshes only; built-ins keep their size.
  EXPECT_NEAR(resolve_object("box", 2.0, 'y')->size.x(), 0.08, 1e-12);
  EXPECT_THROW(resolve_object("box", -2.0), BadInput);
  EXPECT_THROW(resolve_object("box", 1.0, 'x'), BadInput);
  try {
    resolve_object("sphere", 1.0, 'z', "scene.objects");
    FAIL();
  } catch (const BadInput& e) {
    EXPECT_NE(std::string(e.what()).find("scene.objects"), std::string::npos) << e.what();
  }
}

TEST(MeshLoader, SameFileGivesTheSameMesh) {
  const std::string path = write_bytes("repeat.stl", stl_ascii_text(prism_mesh()));
  const ObjectPtr a = load_mesh_object(path, 1.0, 'z'), b = load_mesh_object(path, 1.0, 'z');
  ASSERT_EQ(a->mesh.vertices.size(), b->mesh.vertices.size());
  ASSERT_EQ(a->mesh.triangles, b->mesh.triangles);
  for (size_t i = 0; i < a->mesh.vertices.size(); ++i) {
    EXPECT_EQ(a->mesh.vertices[i], b->mesh.vertices[i]);
  }
  EXPECT_EQ(a->mesh.vertices.size(), 6u);  // welded: STL repeats every corner
}

TEST(MeshLoader, ImportWhileOtherThreadsAllocate) {
  // Threads busy in malloc and iostreams in the parent must not hang the import process (an
  // ASan build deadlocked here when the child was a plain fork that ran assimp).
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int t = 0; t < 3; ++t) {
    threads.emplace_back([&stop, t] {
      Rng rng(3, t, Purpose::kTest);
      while (!stop.load()) {
        std::vector<std::string> junk;
        for (int i = 0; i < 100; ++i) junk.push_back(std::string(1 + rng.below(5000), 'x'));
        std::ostringstream s;
        s << junk.size() << junk.back();
      }
    });
  }
  const std::string path = write_bytes("threads.obj", obj_text(box_mesh()));
  for (int i = 0; i < 6; ++i) {
    try {
      EXPECT_NEAR(load_mesh_object(path, 1.0, 'z')->size.x(), 0.08, kTol);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "import " << i << ": " << e.what();
    }
  }
  stop = true;
  for (auto& t : threads) t.join();
}

// ---- the bad corpus ----

// Loads, expects BadInput naming `needle` (the file, the flag), within a few seconds.
std::string expect_rejected(const std::string& path, double scale = 1.0, char up = 'z',
                            const MeshLimits& limits = {}, const std::string& needle = "") {
  const auto start = std::chrono::steady_clock::now();
  std::string message;
  try {
    load_mesh_object(path, scale, up, limits);
    ADD_FAILURE() << path << " was accepted";
  } catch (const BadInput& e) {
    message = e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " threw a non-BadInput: " << e.what();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 5.0) << path;
  EXPECT_NE(message.find(needle.empty() ? "--object: " + path + ": " : needle), std::string::npos)
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  return message;
}

TEST(MeshCorpus, EmptyAndMissingFiles) {
  EXPECT_NE(expect_rejected(write_bytes("empty.obj", "")).find("empty"), std::string::npos);
  expect_rejected(write_bytes("empty.stl", ""));
  expect_rejected((scratch_dir() / "does_not_exist.obj").string());
  expect_rejected(scratch_dir().string());  // a folder
  expect_rejected(write_bytes("only_comments.obj", "# nothing here\n"));
}

TEST(MeshCorpus, TruncatedFiles) {
  const std::string stl = stl_binary_bytes(box_mesh());
  expect_rejected(write_bytes("truncated.stl", stl.substr(0, stl.size() / 2)));
  expect_rejected(write_bytes("truncated_header.stl", stl.substr(0, 50)));
  const std::string ply = ply_binary_bytes(box_mesh());
  expect_rejected(write_bytes("truncated.ply", ply.substr(0, ply.size() - 40)));
  const std::string ply_text = ply_ascii_text(box_mesh());
  expect_rejected(write_bytes("truncated_ascii.ply", ply_text.substr(0, ply_text.size() / 2)));
  const std::string obj = obj_text(box_mesh());
  // An OBJ cut in the middle parses, but what remains is open.
  expect_rejected(write_bytes("truncated.obj", obj.substr(0, obj.size() - 30)));
}

TEST(MeshCorpus, GarbageBytes) {
  for (const char* ext : {".obj", ".stl", ".ply", ".gltf", ".glb", ".dae", ".3ds", ".fbx", ""}) {
    for (int k = 0; k < 3; ++k) {
      Rng rng(4, k, Purpose::kTest, std::hash<std::string>{}(ext)&0xffff);
      std::string bytes(1000 + 3000 * k, '\0');
      for (auto& c : bytes) c = static_cast<char>(rng.below(256));
      expect_rejected(write_bytes("garbage" + std::to_string(k) + ext, bytes));
    }
  }
  expect_rejected(write_bytes("text.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{]}"));
  expect_rejected(
      write_bytes("not_ply.ply", "ply\nformat ascii 1.0\nelement vertex -5\nend_header\n"));
}

TEST(MeshCorpus, NonFiniteCoordinates) {
  TriangleMesh m = box_mesh();
  m.vertices[3].x() = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(write_bytes("nan.stl", stl_binary_bytes(m)));
  m.vertices[3].x() = std::numeric_limits<double>::infinity();
  expect_rejected(write_bytes("inf.stl", stl_binary_bytes(m)));
  std::string obj = obj_text(box_mesh());
  obj.replace(obj.find("v -0.04 "), 8, "v nan ");
  expect_rejected(write_bytes("nan.obj", obj));
  expect_rejected(write_bytes("nan.ply",
                              "ply\nformat ascii 1.0\nelement vertex 4\n"
                              "property float x\nproperty float y\nproperty float z\n"
                              "element face 4\nproperty list uchar int vertex_indices\n"
                              "end_header\nnan 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                              "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n"));
  // A float overflow in text: 1e39 is infinite in single precision.
  expect_rejected(write_bytes("overflow.obj",
                              "v 1e39 0 0\nv 0 1 0\nv 0 0 1\nv 0 0 0\n"
                              "f 4 3 2\nf 4 1 3\nf 4 2 1\nf 1 2 3\n"));
}

TEST(MeshCorpus, OutOfRangeIndices) {
  std::string obj = obj_text(box_mesh());
  obj += "f 1 2 99\n";
  expect_rejected(write_bytes("bad_index.obj", obj));
  expect_rejected(write_bytes("negative_index.obj", obj_text(box_mesh()) + "f 1 2 -40\n"));
  std::string ply = ply_ascii_text(box_mesh());
  ply.replace(ply.rfind("3 "), 2, "3 77 ");
  expect_rejected(write_bytes("bad_index.ply", ply));
}

TEST(MeshCorpus, HugeDeclaredCounts) {
  // Headers that announce billions of elements in a file of a few hundred bytes.
  expect_rejected(write_bytes("huge.stl", stl_binary_bytes(box_mesh(), 0xfffffff0LL)));
  expect_rejected(write_bytes("huge_vertices.ply", ply_ascii_text(box_mesh(), 4000000000LL)));
  expect_rejected(write_bytes("huge_faces.ply", ply_binary_bytes(box_mesh(), 2000000000LL)));
  // A face claiming 255 corners.
  std::string ply = ply_binary_bytes(box_mesh());
  ply[ply.find("end_header\n") + 11 + 8 * 12] = static_cast<char>(255);
  expect_rejected(write_bytes("long_face.ply", ply));
}

TEST(MeshCorpus, FlatOrOpenShapes) {
  const std::string tri = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n";
  EXPECT_NE(expect_rejected(write_bytes("triangle.obj", tri)).find("closed"), std::string::npos);
  expect_rejected(write_bytes(
      "triangle.stl",
      stl_ascii_text(TriangleMesh{{{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}}, {{0, 1, 2}}})));
  expect_rejected(write_bytes("sheet.obj",
                              "v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\n"
                              "f 1 2 3\nf 1 3 4\n"));
  // A closed but flat double-sided square: no volume.
  expect_rejected(write_bytes("double_sheet.obj",
                              "v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\n"
                              "v 0 0.05 0\nf 1 2 3\nf 1 3 4\nf 1 3 2\nf 1 4 3\n"));
  // The box with its top missing.
  TriangleMesh open = box_mesh();
  open.triangles.erase(open.triangles.begin() + 1);
  open.triangles.erase(open.triangles.begin() + 2);
  expect_rejected(write_bytes("open_box.obj", obj_text(open)));
  // Every face of the box duplicated with the opposite winding: closed edges, zero volume.
  TriangleMesh twice = box_mesh();
  for (auto t : box_mesh().triangles) twice.triangles.push_back({t[0], t[2], t[1]});
  expect_rejected(write_bytes("inside_out_twice.obj", obj_text(twice)));
  // Degenerate triangles only.
  expect_rejected(write_bytes("degenerate.obj", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n"));
}

TEST(MeshCorpus, AbsurdSizes) {
  const std::string path = write_bytes("size.obj", obj_text(box_mesh()));
  EXPECT_NE(expect_rejected(path, 1000.0).find("1 m limit"), std::string::npos);
  EXPECT_NE(expect_rejected(path, 1e-5).find("1 mm limit"), std::string::npos);
  expect_rejected(path, 1e300);
  expect_rejected(write_bytes(
      "kilometre.stl", stl_binary_bytes(translated(box_mesh(), Eigen::Vector3d::Zero(), 1e4))));
  // Bad parameters name their flag.
  for (double s : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    expect_rejected(path, s, 'z', {}, "--scale: ");
  }
  expect_rejected(path, 1.0, 'x', {}, "--up: ");
}

TEST(MeshCorpus, LimitsAreEnforced) {
  const std::string path = write_bytes("limits.stl", stl_binary_bytes(box_mesh()));
  MeshLimits small_file;
  small_file.max_file_bytes = 100;
  expect_rejected(path, 1.0, 'z', small_file);
  MeshLimits few_faces;
  few_faces.max_faces = 5;
  expect_rejected(path, 1.0, 'z', few_faces);
  MeshLimits few_vertices;
  few_vertices.max_vertices = 6;
  expect_rejected(path, 1.0, 'z', few_vertices);
}

// A closed cylinder with `facets` side facets, 4 cm diameter, 4 cm high.
TriangleMesh cylinder_mesh(int facets) {
  TriangleMesh cyl;
  for (int i = 0; i < facets; ++i) {
    const double a = 2.0 * 3.14159265358979 * i / facets;
    cyl.vertices.emplace_back(0.02 * std::cos(a), 0.02 * std::sin(a), 0.0);
    cyl.vertices.emplace_back(0.02 * std::cos(a), 0.02 * std::sin(a), 0.04);
  }
  const int centre = static_cast<int>(cyl.vertices.size());
  cyl.vertices.emplace_back(0, 0, 0);
  cyl.vertices.emplace_back(0, 0, 0.04);
  for (int i = 0; i < facets; ++i) {
    const int j = (i + 1) % facets;
    cyl.triangles.push_back({2 * i, 2 * j, 2 * j + 1});
    cyl.triangles.push_back({2 * i, 2 * j + 1, 2 * i + 1});
    cyl.triangles.push_back({centre, 2 * j, 2 * i});
    cyl.triangles.push_back({centre + 1, 2 * i + 1, 2 * j + 1});
  }
  return cyl;
}

TEST(MeshLoader, FineCylinderHasTheCylinderVolume) {
  const int facets = 5000;
  const std::string path = write_bytes("cylinder.stl", stl_ascii_text(cylinder_mesh(facets)));
  const ObjectPtr obj = load_mesh_object(path, 1.0, 'z');
  const double polygon_area =
      0.5 * facets * 0.02 * 0.02 * std::sin(2.0 * 3.14159265358979 / facets);
  EXPECT_NEAR(obj->mass_kg / 600.0, polygon_area * 0.04, 1e-9);
  EXPECT_EQ(obj->mesh.vertices.size(), 2u * facets + 2u);
}

TEST(MeshCorpus, MemoryLimitStopsAnExpensiveImport) {
  // 300,000 triangles (a 15 MB binary STL): assimp needs tens of MB for it, far more than
  // 1 MiB above what the import process had when it started.
  const std::string path = write_bytes("big_cylinder.stl", stl_binary_bytes(cylinder_mesh(75000)));
  MeshLimits tight;
  tight.memory_limit_bytes = 1 << 20;
  const std::string message = expect_rejected(path, 1.0, 'z', tight);
  EXPECT_NE(message.find("memory"), std::string::npos) << message;
}

// The parent's containment of a misbehaving import process, through the test hook.
class ScopedChildFault {
 public:
  explicit ScopedChildFault(const char* fault) { ::setenv("GRASPCUE_TEST_MESH_CHILD", fault, 1); }
  ~ScopedChildFault() { ::unsetenv("GRASPCUE_TEST_MESH_CHILD"); }
};

TEST(MeshCorpus, ImportProcessFailuresAreContained) {
  const std::string path = write_bytes("contained.obj", obj_text(box_mesh()));
  MeshLimits quick;
  quick.timeout_s = 1;
  struct Case {
    const char* fault;
    const char* expected;
  };
  // (Under AddressSanitizer a SIGSEGV becomes ASan's report and exit status 1.)
  for (const Case& c :
       {Case{"crash", "on this file"}, Case{"hang", "did not finish within 1 s"},
        Case{"spin", "1 s"}, Case{"garbage", "malformed reply"}, Case{"huge", "malformed reply"},
        Case{"short", "without a complete reply"}, Case{"chatty", "more data than it announced"}}) {
    ScopedChildFault fault(c.fault);
    const std::string message = expect_rejected(path, 1.0, 'z', quick);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.fault << ": " << message;
  }
  // And the next import is healthy again.
  EXPECT_NEAR(load_mesh_object(path, 1.0, 'z')->size.x(), 0.08, kTol);
}

TEST(MeshProperties, UnitCube) {
  TriangleMesh cube = translated(make_builtin_object("cube")->mesh, {5, 5, 5}, 20.0);
  const MeshProperties p = measure_mesh(cube);
  EXPECT_NEAR(p.signed_volume_m3, 1.0, 1e-12);
  EXPECT_NEAR(p.area_m2, 6.0, 1e-12);
  EXPECT_NEAR((p.volume_centroid - Eigen::Vector3d(5, 5, 5.5)).norm(), 0.0, 1e-12);
  EXPECT_EQ(p.edges, 18u);
  EXPECT_EQ(p.boundary_edges, 0u);
  EXPECT_EQ(p.misoriented_edges, 0u);
  cube.triangles.pop_back();
  const MeshProperties open = measure_mesh(cube);
  EXPECT_EQ(open.boundary_edges, 3u);
  cube.triangles.push_back({0, 1, 2});  // same winding as an existing bottom triangle
  EXPECT_GT(measure_mesh(cube).misoriented_edges + measure_mesh(cube).nonmanifold_edges, 0u);
}

}  // namespace
}  // namespace graspcue::mesh

namespace graspcue::mesh {
namespace {

// The meshes the experiments use (assets/meshes, written by scripts/make_meshes.py;
// docs/objects.md, "Meshes for the experiments") load as closed surfaces with their analytic
// volumes and centres of mass. The banana, a 110 degree torus section (centre line R = 5 cm, tube r
// = 1.2 cm): volume pi r^2 R theta, centre of mass (R + r^2 / 4R) sin(theta/2) / (theta/2) from the
// torus axis (20 sides and 32 segments fall short of the circle by under 2 %). The tapered bar, a
// prism over a trapezoid 12 cm long, 5 and 2 cm wide, 2.5 cm tall: volume exactly (5 + 2) / 2 x 12
// x 2.5 cm^3, centre of mass 8.571 mm from the middle towards the wide end (L (a - b) / (6 (a +
// b))).
TEST(AssetMeshes, LoadClosedWithTheirAnalyticVolumesAndCentresOfMass) {
  const std::string dir = std::string(GRASPCUE_SOURCE_DIR) + "/assets/meshes/";
  const ObjectPtr banana = resolve_object(dir + "banana.obj");
  const MeshProperties b = measure_mesh(banana->mesh);
  EXPECT_EQ(b.boundary_edges, 0u);
  EXPECT_EQ(b.misoriented_edges, 0u);
  const double R = 0.05, r = 0.012, half = 55.0 * M_PI / 180.0;
  EXPECT_NEAR(b.signed_volume_m3, M_PI * r * r * R * 2 * half, 0.02 * M_PI * r * r * R * 2 * half);
  // The loader centres the footprint's bounds on the origin; the torus axis lies at the bounds'
  // inner x: R_inner cos(theta/2), the inner ends of the tube.
  const double axis_x = b.min.x() - (R - r) * std::cos(half);
  EXPECT_NEAR(b.volume_centroid.x() - axis_x, (R + r * r / (4 * R)) * std::sin(half) / half, 3e-4);
  EXPECT_NEAR(b.volume_centroid.y(), 0.0, 1e-7);
  // Seen from above it is the annular sector between R - r and R + r, whose area centroid lies
  // (2/3) (R2^3 - R1^3) / (R2^2 - R1^2) sin(theta/2) / (theta/2) from the axis: within 0.3 mm of
  // the centre of mass, so the image puts the hand over the mass (docs/objects.md).
  const double r1 = R - r, r2 = R + r;
  const double sector_x =
      2.0 / 3.0 * (r2 * r2 * r2 - r1 * r1 * r1) / (r2 * r2 - r1 * r1) * std::sin(half) / half;
  EXPECT_NEAR(b.volume_centroid.x() - axis_x, sector_x, 3e-4);
  const ObjectPtr bar = resolve_object(dir + "tapered_bar.obj");
  const MeshProperties t = measure_mesh(bar->mesh);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.misoriented_edges, 0u);
  // The file holds 6 decimals and the importer single precision: a few 1e-8 m.
  EXPECT_NEAR(t.signed_volume_m3, 0.035 * 0.12 * 0.025, 1e-5 * 0.035 * 0.12 * 0.025);
  EXPECT_NEAR(t.extent().x(), 0.12, 1e-7);
  EXPECT_NEAR(t.extent().y(), 0.05, 1e-7);
  EXPECT_NEAR(t.extent().z(), 0.025, 1e-7);
  const double middle_x = 0.5 * (t.min.x() + t.max.x());
  EXPECT_NEAR(t.volume_centroid.x() - middle_x, -0.12 * 0.03 / (6 * 0.07), 1e-6);
}

}  // namespace
}  // namespace graspcue::mesh
