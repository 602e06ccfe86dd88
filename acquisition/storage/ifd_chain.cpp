#include "ifd_chain.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <set>

#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::acquisition::detail {
namespace {

struct Header {
  bool big_endian = false;
  bool bigtiff = false;
  std::uint64_t first_ifd_field = 0;  // where the first-IFD offset is stored
};

class RawFile {
 public:
  RawFile(const std::filesystem::path& path, std::ios::openmode mode) : path_(path), f_(path, mode | std::ios::binary) {
    if (!f_) throw TiffError(path_, "cannot open the file to walk its IFDs");
    f_.seekg(0, std::ios::end);
    size_ = static_cast<std::uint64_t>(f_.tellg());
    header_ = read_header();
  }

  const Header& header() const { return header_; }

  std::uint64_t read_uint(std::uint64_t at, int bytes) {
    if (at + static_cast<std::uint64_t>(bytes) > size_)
      throw TiffError(path_, fmt::format("IFD data at byte {} lies past the end of the file ({} bytes)", at, size_));
    std::array<unsigned char, 8> b{};
    f_.seekg(static_cast<std::streamoff>(at));
    f_.read(reinterpret_cast<char*>(b.data()), bytes);
    if (!f_) throw TiffError(path_, fmt::format("cannot read {} bytes at byte {}", bytes, at));
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      const int k = header_.big_endian ? i : bytes - 1 - i;
      v = (v << 8) | b[static_cast<std::size_t>(k)];
    }
    return v;
  }

  void write_uint(std::uint64_t at, int bytes, std::uint64_t v) {
    std::array<unsigned char, 8> b{};
    for (int i = 0; i < bytes; ++i) {
      const int k = header_.big_endian ? bytes - 1 - i : i;
      b[static_cast<std::size_t>(k)] = static_cast<unsigned char>(v >> (8 * i));
    }
    f_.seekp(static_cast<std::streamoff>(at));
    f_.write(reinterpret_cast<const char*>(b.data()), bytes);
    if (!f_) throw TiffError(path_, fmt::format("cannot write {} bytes at byte {}", bytes, at));
  }

  int offset_bytes() const { return header_.bigtiff ? 8 : 4; }

  // Where IFD `ifd` keeps the offset of the next one.
  std::uint64_t next_field(std::uint64_t ifd) {
    const std::uint64_t count = read_uint(ifd, header_.bigtiff ? 8 : 2);
    const std::uint64_t entry = header_.bigtiff ? 20 : 12;
    return ifd + (header_.bigtiff ? 8 : 2) + count * entry;
  }

  void flush() {
    f_.flush();
    if (!f_) throw TiffError(path_, "cannot write the relinked IFD chain");
  }

 private:
  Header read_header() {
    Header h;
    const auto order = read_bytes_raw(0, 2);
    if (order == "II") h.big_endian = false;
    else if (order == "MM") h.big_endian = true;
    else throw TiffError(path_, "not a TIFF (no II/MM byte-order mark)");
    header_ = h;
    const auto magic = read_uint(2, 2);
    if (magic == 42) {
      h.first_ifd_field = 4;
    } else if (magic == 43) {
      h.bigtiff = true;
      h.first_ifd_field = 8;
    } else {
      throw TiffError(path_, fmt::format("not a TIFF (version {} instead of 42 or 43)", magic));
    }
    return h;
  }

  std::string read_bytes_raw(std::uint64_t at, std::size_t n) {
    if (at + n > size_) throw TiffError(path_, "file too short for a TIFF header");
    std::string s(n, '\0');
    f_.seekg(static_cast<std::streamoff>(at));
    f_.read(s.data(), static_cast<std::streamsize>(n));
    return s;
  }

  std::filesystem::path path_;
  std::fstream f_;
  std::uint64_t size_ = 0;
  Header header_;
};

}  // namespace

std::vector<std::uint64_t> read_ifd_chain(const std::filesystem::path& path) {
  RawFile f(path, std::ios::in);
  std::vector<std::uint64_t> chain;
  std::set<std::uint64_t> seen;
  std::uint64_t next = f.read_uint(f.header().first_ifd_field, f.offset_bytes());
  while (next != 0) {
    if (!seen.insert(next).second) throw TiffError(path, fmt::format("IFD chain loops back to byte {}", next));
    chain.push_back(next);
    next = f.read_uint(f.next_field(next), f.offset_bytes());
  }
  return chain;
}

void relink_ifd_chain(const std::filesystem::path& path, const std::vector<std::uint64_t>& offsets) {
  if (offsets.empty()) throw TiffError(path, "a TIFF needs at least one IFD");
  RawFile f(path, std::ios::in | std::ios::out);
  const int width = f.offset_bytes();
  f.write_uint(f.header().first_ifd_field, width, offsets.front());
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    const std::uint64_t next = i + 1 < offsets.size() ? offsets[i + 1] : 0;
    f.write_uint(f.next_field(offsets[i]), width, next);
  }
  f.flush();
}

}  // namespace pinhole::acquisition::detail
