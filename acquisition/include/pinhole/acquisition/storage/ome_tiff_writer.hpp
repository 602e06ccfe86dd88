#pragma once
// Streams frames, in the order they are acquired, into one OME-TIFF holding
// every channel, and makes readers see the planes in z order.
//
// While the scan runs the planes go to NAME.partial, one IFD per plane in
// acquisition order, each IFD's ImageDescription a journal entry (grid
// position, metadata, CRC-32; partial_journal.hpp), each plane synced to disk,
// so a crash loses at most the plane being written and recover_partial_stack()
// can finish the file without any other record. close()
// puts the planes in z order (channels interleaved, DimensionOrder XYCZT) with
// the OME-XML in the first IFD, then renames the file to NAME. If the scan
// already acquired them in that order (one upward pass) this only rewrites the
// first IFD; otherwise the strips are copied, undecoded, into a z-ordered file,
// because ImageJ's own reader needs pixel data at increasing offsets and shows
// IFDs in file order. A writer destroyed without close() leaves NAME.partial as
// it is: a plain TIFF of the planes written so far, in acquisition order.
//
// Incomplete stacks (scan cancelled): see ClosedStack. The main OME image holds
// the longest run of adjacent grid positions at which every channel was
// acquired, so its z spacing stays uniform; acquired planes outside that run
// are kept, one extra OME image per channel, so no acquired data is lost and
// none is shown at a position it was not taken at.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "pinhole/acquisition/storage/stack_layout.hpp"
#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition {

enum class TiffCompression { None, Lzw, Deflate };

// Classic TIFF offsets are 32-bit; the margin below 4 GiB covers what the size
// estimate cannot know exactly (libtiff's own padding, long descriptions).
inline constexpr std::uint64_t kClassicTiffLimitBytes = (std::uint64_t{1} << 32) - (std::uint64_t{64} << 20);

enum class BigTiffMode { Auto, Always, Never };

struct OmeTiffWriterOptions {
  TiffCompression compression = TiffCompression::None;
  BigTiffMode bigtiff = BigTiffMode::Auto;
  std::string software = "pinhole";  // TIFF Software tag and OME Creator
  // fdatasync after every plane, so power loss costs at most the plane in flight.
  bool sync_each_plane = true;
  // BigTiffMode::Auto writes BigTIFF when the planned file (estimated_file_bytes)
  // exceeds this. The default keeps a margin below classic TIFF's 4 GiB; tests
  // lower it to get a small BigTIFF the way a large stack gets one.
  std::uint64_t classic_limit_bytes = kClassicTiffLimitBytes;
};

// A plane of the planned grid: grid index (TheZ in a complete stack) and channel.
struct PlaneIndex {
  int z = 0;
  int c = 0;
  bool operator==(const PlaneIndex&) const = default;
  auto operator<=>(const PlaneIndex&) const = default;
};

struct ClosedStack {
  std::filesystem::path path;  // the final file; empty if no plane was written (no file then)
  bool complete = false;       // every planned plane is in the main image
  bool bigtiff = false;
  int first_grid_index = 0;    // grid index shown as TheZ=0 of the main image
  int size_z = 0;              // SizeZ of the main image
  int size_c = 0;              // SizeC of the main image
  std::vector<int> channels;   // layout channel index of each main-image channel
  std::vector<PlaneIndex> in_stack;    // planes in the main image, in z order
  std::vector<PlaneIndex> set_aside;   // acquired, outside the main image (extra OME images)
  std::vector<PlaneIndex> missing;     // planned, never acquired
};

// Bytes the finished file will take at most, metadata included; decides BigTIFF.
std::uint64_t estimated_file_bytes(const StackLayout& layout, TiffCompression compression);
bool needs_bigtiff(const StackLayout& layout, TiffCompression compression,
                   std::uint64_t classic_limit_bytes = kClassicTiffLimitBytes);
// Whether a writer with these options writes BigTIFF (Never: false; the writer refuses a stack too big).
bool writes_bigtiff(const StackLayout& layout, const OmeTiffWriterOptions& options);

class OmeTiffWriter {
 public:
  // Validates the layout (std::invalid_argument) and opens PATH.partial
  // (TiffError if it cannot be created).
  OmeTiffWriter(std::filesystem::path path, StackLayout layout, OmeTiffWriterOptions options = {});
  ~OmeTiffWriter();  // never throws; without close() the partial file stays
  OmeTiffWriter(const OmeTiffWriter&) = delete;
  OmeTiffWriter& operator=(const OmeTiffWriter&) = delete;
  OmeTiffWriter(OmeTiffWriter&&) noexcept;
  OmeTiffWriter& operator=(OmeTiffWriter&&) noexcept;

  // Appends one plane, placed by meta.grid_index (z) and meta.channel_index (c).
  // std::invalid_argument: wrong size or format, index out of range, (z,c)
  // already written, or meta.channel naming a different channel than the layout.
  // TiffError: the disk write failed. Later write() calls throw std::logic_error;
  // close() still finalises the planes written before the failure.
  void write(const drivers::Frame& frame);

  // Finalises and renames; see ClosedStack for incomplete stacks. Once only.
  ClosedStack close();

  bool has_plane(int z, int c) const;
  int planes_written() const;
  bool bigtiff() const;
  const std::filesystem::path& path() const;          // final name
  const std::filesystem::path& partial_path() const;  // name while writing
  const StackLayout& layout() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace pinhole::acquisition
