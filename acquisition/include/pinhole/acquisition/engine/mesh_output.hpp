#pragma once
// The mesh files of a measured channel, written beside the report when the
// channel asks for them (measure: mesh: true).

#include <filesystem>
#include <string>
#include <vector>

#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/surface_mesh.hpp"

namespace pinhole::acquisition {

struct MeshFile {
  int object = 0;  // ObjectMeasurement::id; 0 = the whole channel's surface
  std::filesystem::path path;
};

// NAME.CHANNEL.ply (every object, small ones included, object_id per face)
// and NAME.CHANNEL.object-N.ply for every listed object N. Throws
// std::runtime_error naming the file when one cannot be written.
std::vector<MeshFile> write_channel_meshes(const std::filesystem::path& dir, const std::string& scan_name,
                                           const std::string& channel, const processing::SurfaceMesh& mesh,
                                           const processing::MeasurementResult& result);

}  // namespace pinhole::acquisition
