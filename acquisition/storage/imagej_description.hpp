#pragma once
// The "ImageJ=..." ImageDescription that ImageJ and tifffile (imagej=True)
// write: one key=value per line (images, channels, slices, frames, spacing, unit ...).

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace pinhole::acquisition::detail {

bool is_imagej_description(std::string_view description);

struct ImageJDescription {
  std::map<std::string, std::string, std::less<>> values;

  std::optional<std::string> text(std::string_view key) const;
  // nullopt if absent; std::runtime_error if present but not a number of that kind.
  std::optional<long long> integer(std::string_view key) const;
  std::optional<double> number(std::string_view key) const;
};

ImageJDescription parse_imagej_description(std::string_view description);

}  // namespace pinhole::acquisition::detail
