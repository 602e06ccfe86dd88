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

  int offset_bytes() const { return header_.bigtiff ? 8 : 4; }

  // Where IFD `ifd` keeps the offset of the next one.
  std::uint64_t next_field(std::uint64_t ifd) {
    const std::uint64_t count = read_uint(ifd, header_.bigtiff ? 8 : 2);
    const std::uint64_t entry = header_.bigtiff ? 20 : 12;
    return ifd + (header_.bigtiff ? 8 : 2) + count * entry;
  }

  std::uint64_t size() const { return size_; }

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

std::vector<std::uint64_t> read_ifd_chain(const std::filesystem::path& path, std::size_t max_count) {
  RawFile f(path, std::ios::in);
  std::vector<std::uint64_t> chain;
  std::set<std::uint64_t> seen;
  std::uint64_t next = f.read_uint(f.header().first_ifd_field, f.offset_bytes());
  while (next != 0 && chain.size() < max_count) {
    if (!seen.insert(next).second) throw TiffError(path, fmt::format("IFD chain loops back to byte {}", next));
    chain.push_back(next);
    if (chain.size() == max_count) break;
    next = f.read_uint(f.next_field(next), f.offset_bytes());
  }
  return chain;
}

struct IfdBoundsChecker::Impl {
  explicit Impl(const std::filesystem::path& p) : file(p, std::ios::in) {}
  RawFile file;
};

IfdBoundsChecker::IfdBoundsChecker(const std::filesystem::path& path) : impl_(std::make_unique<Impl>(path)) {}
IfdBoundsChecker::~IfdBoundsChecker() = default;

std::uint64_t IfdBoundsChecker::next_offset(std::uint64_t ifd) {
  RawFile& f = impl_->file;
  return f.read_uint(f.next_field(ifd), f.offset_bytes());
}

std::string IfdBoundsChecker::problem(std::uint64_t ifd) {
  RawFile& f = impl_->file;
  const bool big = f.header().bigtiff;
  const std::uint64_t count_bytes = big ? 8 : 2, entry_bytes = big ? 20 : 12, inline_bytes = big ? 8 : 4;
  const std::uint64_t size = f.size();
  if (ifd + count_bytes > size) return fmt::format("the IFD at byte {} lies past the end of the file", ifd);
  const std::uint64_t count = f.read_uint(ifd, static_cast<int>(count_bytes));
  const std::uint64_t end = ifd + count_bytes + count * entry_bytes + inline_bytes;
  if (count > size / entry_bytes || end > size)
    return fmt::format("the IFD at byte {} ({} entries) runs past the end of the file ({} bytes)", ifd, count, size);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t at = ifd + count_bytes + i * entry_bytes;
    const auto tag = f.read_uint(at, 2);
    const auto type = f.read_uint(at + 2, 2);
    const auto n = f.read_uint(at + 4, static_cast<int>(inline_bytes));
    // Bytes per value of each TIFF field type; 0 = unknown type, skipped.
    static constexpr std::uint64_t kTypeBytes[] = {0, 1, 1, 2, 4, 8, 1, 1, 2, 4, 8, 4, 8, 4, 0, 0, 8, 8, 8};
    const std::uint64_t each = type < std::size(kTypeBytes) ? kTypeBytes[type] : 0;
    if (each == 0 || n > size) {
      if (each != 0) return fmt::format("tag {} claims {} values, more than the file holds", tag, n);
      continue;
    }
    const std::uint64_t bytes = n * each;
    if (bytes <= inline_bytes) continue;
    const auto offset = f.read_uint(at + 4 + inline_bytes, static_cast<int>(inline_bytes));
    if (offset > size || bytes > size - offset)
      return fmt::format("tag {} data ends at byte {}, past the end of the file ({} bytes): truncated?", tag,
                         offset + bytes, size);
  }
  return {};
}

}  // namespace pinhole::acquisition::detail
