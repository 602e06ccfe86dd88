#include "pinhole/acquisition/engine/mesh_output.hpp"

#include <fmt/format.h>

namespace pinhole::acquisition {

std::vector<MeshFile> write_channel_meshes(const std::filesystem::path& dir, const std::string& scan_name,
                                           const std::string& channel, const processing::SurfaceMesh& mesh,
                                           const processing::MeasurementResult& result) {
  std::vector<MeshFile> files;
  const auto whole = dir / fmt::format("{}.{}.ply", scan_name, channel);
  processing::write_mesh_file(mesh, whole);
  files.push_back({0, whole});
  const std::vector<processing::SurfaceMesh> parts = processing::split_by_object(mesh);
  for (const processing::ObjectMeasurement& object : result.objects) {
    if (std::size_t(object.id) >= parts.size()) continue;  // an object without triangles cannot be listed
    const auto path = dir / fmt::format("{}.{}.object-{}.ply", scan_name, channel, object.id);
    processing::write_mesh_file(parts[std::size_t(object.id)], path);
    files.push_back({object.id, path});
  }
  return files;
}

}  // namespace pinhole::acquisition
