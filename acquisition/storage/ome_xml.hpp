#pragma once
// The part of the OME data model pinhole writes and reads, and its conversion
// to and from OME-XML (schema 2016-06). Lengths are µm, times s, µs as named.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace pinhole::acquisition::detail {

struct OmeChannel {
  std::string name;
  std::string fluor;  // empty = attribute not written
  std::optional<double> excitation_nm;
  std::optional<double> emission_nm;
};

struct OmePlane {
  int the_z = 0;
  int the_c = 0;
  std::uint32_t ifd = 0;  // IFD holding this plane (one TiffData each)
  std::optional<double> position_z_um;
  std::optional<double> delta_t_s;
  std::optional<double> exposure_us;
};

struct OmeImage {
  std::string name;
  std::optional<std::string> acquisition_date;
  std::optional<std::string> description;
  std::uint32_t size_x = 0;
  std::uint32_t size_y = 0;
  int size_z = 0;
  int size_c = 0;
  std::string pixel_type;  // "uint8" or "uint16"
  std::string dimension_order = "XYCZT";
  std::optional<double> physical_x_um;
  std::optional<double> physical_y_um;
  std::optional<double> physical_z_um;
  std::vector<OmeChannel> channels;
  std::vector<OmePlane> planes;
};

struct OmeDocument {
  std::string creator;
  std::vector<OmeImage> images;
  // Key/value pairs written as one MapAnnotation (namespace kPinholeNamespace)
  // referenced by the first image.
  std::vector<std::pair<std::string, std::string>> annotations;
};

inline constexpr std::string_view kPinholeNamespace = "https://github.com/pinhole/ome/v1";

std::string to_ome_xml(const OmeDocument& doc);

// What a reader needs from the first Image of an OME-XML document.
struct ParsedOme {
  std::uint32_t size_x = 0;
  std::uint32_t size_y = 0;
  int size_z = 0;
  int size_c = 0;
  int size_time = 0;
  std::string pixel_type;
  std::optional<double> physical_x_um;  // nullopt: absent or not a length unit
  std::optional<double> physical_y_um;
  std::optional<double> physical_z_um;
  std::vector<std::string> channel_names;  // size_c entries
  // For t = 0, index c * size_z + z: the IFD holding the plane, and its z position.
  std::vector<std::optional<std::uint32_t>> ifd_of_plane;
  std::vector<std::optional<double>> position_z_um;
  std::vector<std::pair<std::string, std::string>> pinhole_annotations;
};

// file_name: the TIFF's own file name, to tell its TiffData from other files'.
// Throws std::runtime_error with a message saying what is inconsistent.
ParsedOme parse_ome_xml(std::string_view xml, std::string_view file_name);

bool looks_like_ome_xml(std::string_view description);

}  // namespace pinhole::acquisition::detail
