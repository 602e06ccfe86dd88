#pragma once
// The part of the OME data model pinhole writes and reads, and its conversion
// to and from OME-XML (schema 2016-06). Lengths are µm, times s, µs as named.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "pinhole/acquisition/storage/channel_metadata.hpp"

namespace pinhole::acquisition::detail {

// Settings of the Detector (of the document's first Instrument) a channel was taken with.
struct OmeDetectorSettings {
  int detector = 0;  // index into OmeInstrument::detectors
  std::optional<double> gain;
  std::optional<double> offset;
};

struct OmeChannel {
  std::string name;
  std::string fluor;  // empty = attribute not written
  std::optional<double> excitation_nm;
  std::optional<double> emission_nm;
  std::optional<OmeDetectorSettings> detector_settings = std::nullopt;
  // The settings this channel was measured with: a MapAnnotation (namespace
  // kMeasurementNamespace) the Channel refers to; empty = none.
  KeyValues measurement = {};
};

// Manufacturer, Model, SerialNumber: empty = attribute not written.
struct OmeManufacturerSpec {
  std::string manufacturer;
  std::string model;
  std::string serial_number;
};

using OmeKeyValues = KeyValues;

struct OmeDetector {
  OmeManufacturerSpec spec;
  std::string type;  // an OME Detector Type (CCD, CMOS, PMT, ...); empty = not written
  // What OME has no attribute for (driver, firmware, connection): a MapAnnotation
  // (namespace kPinholeDeviceNamespace) the Detector refers to; empty = none.
  OmeKeyValues annotation;
};

struct OmeObjective {
  OmeManufacturerSpec spec;
  std::optional<double> nominal_magnification;
  std::optional<double> lens_na;
  std::string immersion;   // OME Immersion (Oil, Water, Air, ...); empty = not written
  std::string correction;  // OME Correction (PlanApo, ...); empty = not written
};

// One OME Instrument ("Instrument:0"): Detector "Detector:0:i", Objective
// "Objective:0:i". OME has no element for a focus stage; `annotation` is a
// MapAnnotation the Instrument refers to (namespace kPinholeDeviceNamespace),
// where the stage's identity goes.
struct OmeInstrument {
  std::vector<OmeDetector> detectors;
  std::vector<OmeObjective> objectives;
  OmeKeyValues annotation;
  bool empty() const { return detectors.empty() && objectives.empty() && annotation.empty(); }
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
  // InstrumentRef to the document's instrument (when it has one), and
  // ObjectiveSettings naming its objective of this index.
  std::optional<int> objective = std::nullopt;
};

struct OmeDocument {
  std::string creator;
  std::optional<OmeInstrument> instrument;  // written (and referred to by every Image) unless empty
  std::vector<OmeImage> images;
  // Key/value pairs written as one MapAnnotation (namespace kPinholeNamespace)
  // referenced by the first image.
  std::vector<std::pair<std::string, std::string>> annotations;
};

inline constexpr std::string_view kPinholeNamespace = "https://github.com/pinhole/ome/v1";
// The MapAnnotations describing devices (see OmeDetector, OmeInstrument).
inline constexpr std::string_view kPinholeDeviceNamespace = "https://github.com/pinhole/ome/v1/device";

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
  // Per channel (size_c entries): the pairs of the measurement-settings
  // MapAnnotation its Channel refers to (nullopt: none), and its optics.
  std::vector<std::optional<KeyValues>> channel_measurement;
  std::vector<ChannelOptics> channel_optics;
};

// file_name: the TIFF's own file name, to tell its TiffData from other files'.
// Throws std::runtime_error with a message saying what is inconsistent.
ParsedOme parse_ome_xml(std::string_view xml, std::string_view file_name);

bool looks_like_ome_xml(std::string_view description);

}  // namespace pinhole::acquisition::detail
