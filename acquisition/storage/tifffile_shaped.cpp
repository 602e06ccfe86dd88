#include "tifffile_shaped.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace pinhole::acquisition::detail {

std::optional<ShapedLayout> parse_tifffile_shaped(std::string_view description, std::size_t pages,
                                                  std::uint32_t width, std::uint32_t height) {
  const auto start = description.find_first_not_of(" \t\r\n");
  if (start == std::string_view::npos || description[start] != '{') return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(description, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("shape") || !j["shape"].is_array()) return std::nullopt;

  std::vector<long long> shape;
  for (const auto& v : j["shape"]) {
    if (!v.is_number_integer() || v.get<long long>() < 1) return std::nullopt;
    shape.push_back(v.get<long long>());
  }
  std::string axes = j.contains("axes") && j["axes"].is_string() ? j["axes"].get<std::string>() : "";
  // Only the shape of exactly these pages is understood; anything else reads as plain pages.
  if (shape.size() < 2 || shape[shape.size() - 1] != width || shape[shape.size() - 2] != height) return std::nullopt;
  if (!axes.empty() && axes.size() != shape.size()) return std::nullopt;
  shape.resize(shape.size() - 2);
  if (!axes.empty()) axes.resize(axes.size() - 2);
  long long product = 1;
  for (long long n : shape) product *= n;
  if (static_cast<std::size_t>(product) != pages) return std::nullopt;

  int z_axis = -1, c_axis = -1;
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (shape[i] == 1) continue;
    const char a = axes.empty() ? '?' : axes[i];
    if (a == 'Z' && z_axis < 0) z_axis = static_cast<int>(i);
    else if (a == 'C' && c_axis < 0) c_axis = static_cast<int>(i);
    else if ((a == 'Q' || a == 'I' || a == '?') && z_axis < 0 && axes.find('Z') == std::string::npos)
      z_axis = static_cast<int>(i);
    else
      throw std::runtime_error(fmt::format(
          "tifffile description: shape {} with axes \"{}\" has a dimension that is neither z nor channel; "
          "only z-stacks of one or more channels are supported",
          j["shape"].dump(), axes.empty() ? "(none)" : axes));
  }

  ShapedLayout out;
  out.size_z = z_axis >= 0 ? static_cast<int>(shape[static_cast<std::size_t>(z_axis)]) : 1;
  out.size_c = c_axis >= 0 ? static_cast<int>(shape[static_cast<std::size_t>(c_axis)]) : 1;
  // C-order strides of the page dimensions.
  std::vector<long long> stride(shape.size(), 1);
  for (std::size_t i = shape.size(); i-- > 1;) stride[i - 1] = stride[i] * shape[i];
  const long long sz = z_axis >= 0 ? stride[static_cast<std::size_t>(z_axis)] : 0;
  const long long sc = c_axis >= 0 ? stride[static_cast<std::size_t>(c_axis)] : 0;
  for (int c = 0; c < out.size_c; ++c)
    for (int z = 0; z < out.size_z; ++z) out.page_of_plane.push_back(static_cast<std::size_t>(z * sz + c * sc));
  return out;
}

}  // namespace pinhole::acquisition::detail
