#pragma once
// Mesh import: the one place graspcue parses untrusted 3D files (assimp, linked privately).
//
// The import is hostile-input code: assimp runs in a forked child process under memory and CPU
// limits and a wall-clock timeout, and only a flattened triangle soup comes back over a pipe. The
// parent validates everything (counts, finiteness, indices, extent, closedness, volume) before
// any other module sees the mesh. Every problem is a BadInput("--object: PATH: problem").
//
// Object frame of the result (as core/object.h): origin at the xy centre of the bounding box,
// z = 0 at the lowest point, z up; triangles counterclockwise seen from outside.
#include <cstddef>
#include <string>

#include "core/object.h"

namespace graspcue::mesh {

struct MeshLimits {
  size_t max_file_bytes = 256 << 20;
  size_t max_vertices = 2'000'000;  // after welding coincident vertices
  size_t max_faces = 4'000'000;
  double min_extent_m = 0.001;  // smallest bounding-box side after scaling
  double max_extent_m = 1.0;    // largest bounding-box side after scaling
  int timeout_s = 10;           // wall clock and CPU limit of the import process
  size_t memory_limit_bytes = 2ull << 30;
  // Closedness: edges used by one triangle only, or twice in the same direction, may be at most
  // this share of all edges (scans with small holes pass; a sheet or a triangle does not).
  double max_open_edge_fraction = 0.05;
  // The enclosed volume must be at least this share of the bounding-box volume.
  double min_volume_fraction = 0.01;
};

// Density of the loaded meshes (painted wood, as the built-ins) and their friction.
constexpr double kMeshDensityKgM3 = 600.0;
constexpr double kMeshFriction = 0.5;

// Loads any assimp-readable mesh, applies scale and up axis ('z' or 'y': y-up files are turned
// +90 degrees about x so that their +y becomes +z), validates, returns an ObjectModel of kind
// kMesh (name = path, size = extents, friction 0.5, mass = volume * 600 kg/m^3,
// symmetry_period_deg 360). Throws BadInput("FLAG: PATH: problem") on any problem with the file,
// BadInput("--scale: ...") / BadInput("--up: ...") for bad parameters, RunFailure if the import
// process cannot be started at all.
ObjectPtr load_mesh_object(const std::string& path, double scale, char up,
                           const MeshLimits& limits = {}, const std::string& flag = "--object");

// Built-in name or mesh path: the one entry point every command uses for --object and
// scene.objects. scale and up apply to mesh files only (built-ins have fixed sizes) but are
// validated either way (BadInput naming --scale / --up). Nothing is cached: a mesh is imported on
// every call, so callers resolve each object once per run and keep it (the run's assets).
ObjectPtr resolve_object(const std::string& name_or_path, double scale = 1.0, char up = 'z',
                         const std::string& flag = "--object");

}  // namespace graspcue::mesh
