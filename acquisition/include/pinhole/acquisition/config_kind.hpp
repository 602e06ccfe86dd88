#pragma once
// What a YAML file under config/ is, told from its top-level keys, and its validation.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace pinhole::acquisition {

enum class ConfigKind { ScanPlan, ScanPlanList, HardwareProfile, DyeLibrary, Specimen };
std::string_view to_string(ConfigKind kind);

// Validates the file as what it is without opening any real device: a plan is
// checked together with its dye library and hardware profile, and against the
// instrument that profile describes (engine/instrument_check.hpp), whose
// warnings go to `warnings` when given; a hardware profile has its drivers
// looked up, and simulated devices built (they touch nothing). Throws
// drivers::ConfigError naming file:line:column.
ConfigKind validate_config_file(const std::filesystem::path& path,
                                std::vector<std::string>* warnings = nullptr);

// A hardware profile's structure and driver names, building only simulated devices.
void validate_hardware_profile(const std::filesystem::path& path);

}  // namespace pinhole::acquisition
