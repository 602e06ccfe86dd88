#pragma once
// One OME-TIFF with a T dimension from the complete z-stacks of a time-lapse's
// points: planes in XYCZT order (channel fastest, then z, then time), so
// tifffile reads the file as TZCYX. Pixels/@SizeT is the number of points;
// each Plane keeps its point's metadata with TheT and a DeltaT measured from
// the first point's start. Strips are copied undecoded. The file is written
// beside OUT as OUT.partial, synced and renamed, so OUT is whole or absent
// (PINHOLE_CRASH_AT=series-join-written dies just before the rename,
// series-joined just after it).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

namespace pinhole::acquisition {

struct JoinedStack {
  int points = 0, size_z = 0, size_c = 0;  // SizeT, SizeZ, SizeC
  bool bigtiff = false;
};

// `stacks[t]` is point t's finished stack (one OME image, every plane in it),
// `start_s[t]` its start after the first point's. The stacks must agree in
// size, pixel type and channels (std::invalid_argument names the first that
// does not). BigTIFF when the file would pass `classic_limit_bytes`.
JoinedStack join_time_points(const std::vector<std::filesystem::path>& stacks,
                             const std::vector<double>& start_s, const std::filesystem::path& out,
                             std::uint64_t classic_limit_bytes = (std::uint64_t{1} << 32) -
                                                                 (std::uint64_t{64} << 20));

// The shape of a joined stack whose IFD chain holds every plane its OME-XML
// declares (SizeT x SizeZ x SizeC), each with its strips inside the file and
// the last plane's read back; empty when the file is absent, cut short or
// not a joined stack. What a point stack may be removed on.
std::optional<JoinedStack> complete_joined_stack(const std::filesystem::path& path);

// Removes the point stacks a complete joined stack holds (their reports stay)
// and syncs their folder. PINHOLE_CRASH_AT=point-stack-removed dies after the
// first (crash_point.hpp).
void remove_point_stacks(const std::vector<std::filesystem::path>& stacks);

}  // namespace pinhole::acquisition
