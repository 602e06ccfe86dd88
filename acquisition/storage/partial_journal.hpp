#pragma once
// What each plane of a NAME.partial file says about itself, so the file can be
// turned into a stack after a crash without any other record: its
// ImageDescription holds a small JSON with the plane's grid position, channel,
// metadata and the CRC-32 of its pixels; the first plane's also holds the layout.

#include <cstdint>
#include <optional>
#include <string>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_layout.hpp"
#include "pinhole/drivers/frame.hpp"

namespace pinhole::acquisition::detail {

struct JournalEntry {
  std::optional<StackLayout> layout;  // first plane only
  TiffCompression compression = TiffCompression::None;
  PlaneIndex index;
  drivers::FrameMeta meta;  // detector, stage, objective: in the entry with the layout only
  std::uint32_t crc32 = 0;  // of the pixels as the writer got them (host byte order)
};

std::string to_journal(const JournalEntry& entry);
// nullopt when the text is not a journal entry of this format (another TIFF, or damage).
std::optional<JournalEntry> parse_journal(const std::string& text);

std::uint32_t pixel_crc32(const std::uint8_t* data, std::size_t size);

}  // namespace pinhole::acquisition::detail
