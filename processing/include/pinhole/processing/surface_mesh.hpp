#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <vector>

namespace pinhole::processing {

// The iso-surface the measurer integrated, as a welded triangle mesh in um.
// Vertices are shared along mesh edges (one vertex per crossed grid edge, or
// per loop centre), triangles run counter-clockwise seen from outside (the
// normal points from the object into the background), and every edge of an
// object's surface is used by exactly two triangles in opposite directions.
struct SurfaceMesh {
  std::vector<std::array<float, 3>> vertices;  // x, y, z in um (z after axial_scale)
  std::vector<std::array<std::uint32_t, 3>> triangles;
  // ObjectMeasurement::id of each triangle's object; 0 for objects below
  // min_object_um3 (counted, not listed).
  std::vector<int> triangle_object;
};

// The triangles of one object (or, id 0, of the small unlisted ones), with
// only the vertices they use, renumbered in first-use order.
SurfaceMesh select_object(const SurfaceMesh& mesh, int object_id);
// All objects at once in one pass: element i holds object id i (0..max id).
std::vector<SurfaceMesh> split_by_object(const SurfaceMesh& mesh);

// Edges not shared by exactly two triangles running them in opposite
// directions: 0 for a closed, consistently oriented (watertight) surface.
std::size_t open_or_misoriented_edges(const SurfaceMesh& mesh);

// Binary little-endian PLY: vertex x, y, z (float), face vertex_indices
// (uchar count, int indices) and int object_id per face. Opens in ParaView,
// MeshLab and VTK's vtkPLYReader.
void write_ply(const SurfaceMesh& mesh, std::ostream& out);
// Binary STL (facet normals from the vertex order). STL cannot share
// vertices: readers weld them by position.
void write_stl(const SurfaceMesh& mesh, std::ostream& out);
// By extension: .ply or .stl. Throws std::invalid_argument for any other
// extension, std::runtime_error when the file cannot be written.
void write_mesh_file(const SurfaceMesh& mesh, const std::filesystem::path& path);

}  // namespace pinhole::processing
