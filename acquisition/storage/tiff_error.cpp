#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::acquisition {

TiffError::TiffError(const std::filesystem::path& path, const std::string& problem)
    : std::runtime_error(path.string() + ": " + problem), path_(path), problem_(problem) {}

}  // namespace pinhole::acquisition
