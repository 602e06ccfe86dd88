#pragma once
// Small files (reports, sidecars) that survive kill -9 and power loss whole:
// written beside, fsynced, renamed over the old one, the folder fsynced.

#include <filesystem>
#include <string>

namespace pinhole::acquisition {

// Throws std::system_error naming the file when any step fails (e.g. disk full).
void write_file_durably(const std::filesystem::path& path, const std::string& text);

// fsync of a file or a folder (after a rename, so the new name is on disk too).
void sync_path(const std::filesystem::path& path);

// Reserves `bytes` for a file written later when the disk may be full (the scan
// report after a disk-full abort): write() first tries write_file_durably and,
// if that finds no space, overwrites the reserved blocks in place.
class ReservedFile {
 public:
  ReservedFile(std::filesystem::path path, const std::string& initial_text, std::size_t bytes);
  void write(const std::string& text) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  std::size_t bytes_;
};

}  // namespace pinhole::acquisition
