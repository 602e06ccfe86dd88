#pragma once
// The JSON ImageDescription tifffile writes by default ("shaped" series):
// {"shape": [5, 2, 20, 24], "axes": "ZCYX"}. Without it a 2-channel file
// would read as a z-stack twice as deep with the channels interleaved.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pinhole::acquisition::detail {

struct ShapedLayout {
  int size_z = 1;
  int size_c = 1;
  std::vector<std::size_t> page_of_plane;  // [c * size_z + z] -> page index
};

// nullopt if `description` is not tifffile's shaped JSON. Throws
// std::runtime_error if it is but cannot be mapped to z and channels.
std::optional<ShapedLayout> parse_tifffile_shaped(std::string_view description, std::size_t pages,
                                                  std::uint32_t width, std::uint32_t height);

}  // namespace pinhole::acquisition::detail
