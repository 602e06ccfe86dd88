#pragma once
// The measurement settings a stack records for each measured channel, so that
// `pinhole measure` of the stack repeats the scan's numbers to the bit: every
// field of processing::MeasureSettings the numbers depend on, as the key/value
// pairs of an OME MapAnnotation (channel_metadata.hpp). Numbers are written in
// the shortest form that reads back to the same double.
//
//   iso                "auto" or the level          vertices, ambiguity, prefilter: their names
//   auto_iso_stride    integer >= 1                 gaussian_sigma_um   "x,y,z" (> 0)
//   blur_sigma_um      "x,y,z" (>= 0) or "none"     blur_sigma_source   where the scan took it from
//   axial_scale        > 0                          min_object_um3      >= 0
//   unmix_matrix       the bleed-through matrix file a chondron plan unmixed
//                      the channel with (its absolute path); absent: none
//   bleach_passes      integer >= 2: bleach-normalised as that many passes;
//                      absent: not normalised
//   threads            1..64: noted only; the numbers do not depend on it, so
//                      re-measuring does not apply it

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "pinhole/acquisition/storage/channel_metadata.hpp"
#include "pinhole/processing/measure_settings.hpp"

namespace pinhole::acquisition {

// The keys, in the order they are written; threads last.
inline const std::vector<std::string_view> kRecordedSettingKeys = {
    "iso",         "auto_iso_stride",   "vertices",      "ambiguity",
    "prefilter",   "gaussian_sigma_um", "blur_sigma_um", "blur_sigma_source",
    "axial_scale", "min_object_um3",    "threads"};
// Written before threads for a chondron plan's corrected channels only
// (stack_writer_sink.cpp).
inline const std::vector<std::string_view> kRecordedCorrectionKeys = {"unmix_matrix",
                                                                      "bleach_passes"};

// blur_sigma_source: "instrument-psf" (a plan's blur_correction: psf), "plan"
// (its sigmas), "none" (no correction); any text is kept as it is.
KeyValues recorded_settings_pairs(const processing::MeasureSettings& settings,
                                  std::string_view blur_sigma_source);

struct RecordedSettings {
  processing::MeasureSettings settings;     // the recorded values over the library's defaults
  std::set<std::string, std::less<>> keys;  // the keys the record holds
  std::string blur_sigma_source;            // "" when not recorded
  std::string unmix_matrix;                 // "" when not recorded
  int bleach_passes = 0;                    // 0 when not recorded
  std::vector<std::string> unknown_keys;    // written by another version: not applied
};

// std::invalid_argument naming the key and the value that cannot be read, or a key given twice.
RecordedSettings parse_recorded_settings(const KeyValues& pairs);

}  // namespace pinhole::acquisition
