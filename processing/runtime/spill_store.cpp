// make_spill_store(): the slices a measurer makes wait, in an unlinked temporary file.

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "pinhole/processing/disk_full.hpp"
#include "pinhole/processing/slice_store.hpp"

namespace pinhole::processing {

bool is_out_of_space(int err) { return err == ENOSPC || err == EDQUOT || err == EFBIG; }

namespace {

std::string error_text(int err) { return is_out_of_space(err) ? "disk full" : std::strerror(err); }

class SpillStore final : public SliceStore {
 public:
  explicit SpillStore(const std::filesystem::path& directory) : directory_(directory) {
    // O_TMPFILE: never visible, gone with the descriptor. Where the file
    // system lacks it, a named file unlinked at once.
    fd_ = ::open(directory.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
    if (fd_ < 0 && (errno == EOPNOTSUPP || errno == EISDIR || errno == EINVAL)) {
      std::string name = (directory / "pinhole-spill-XXXXXX").string();
      fd_ = ::mkostemp(name.data(), O_CLOEXEC);
      if (fd_ >= 0) ::unlink(name.c_str());
    }
    if (fd_ < 0) fail("cannot create a spill file", errno);
  }
  ~SpillStore() override { ::close(fd_); }
  SpillStore(const SpillStore&) = delete;
  SpillStore& operator=(const SpillStore&) = delete;

  void keep(int k, const SliceView& s) override {
    const std::size_t row = std::size_t(s.width) * std::size_t(s.bits / 8);
    if (slice_bytes_ == 0) slice_bytes_ = row * std::size_t(s.height);
    if (row * std::size_t(s.height) != slice_bytes_) throw std::runtime_error("spill store: slices differ in size");
    if (k < 0) throw std::runtime_error("spill store: negative slice index");
    const std::size_t stride = s.row_stride_bytes ? s.row_stride_bytes : row;
    const auto* src = static_cast<const std::uint8_t*>(s.data);
    if (stride == row) {
      write_all(src, slice_bytes_, offset(k), k);
    } else {
      packed_.resize(slice_bytes_);
      for (int y = 0; y < s.height; ++y) std::memcpy(&packed_[row * std::size_t(y)], src + stride * std::size_t(y), row);
      write_all(packed_.data(), slice_bytes_, offset(k), k);
    }
    if (kept_.size() <= std::size_t(k)) kept_.resize(std::size_t(k) + 1, false);
    kept_[std::size_t(k)] = true;
  }

  std::unique_ptr<SliceStore> another() const override { return std::make_unique<SpillStore>(directory_); }

  void load(int k, void* out, std::size_t bytes) override {
    check_kept(k);
    if (bytes != slice_bytes_) throw std::runtime_error("spill store: slice " + std::to_string(k) + " read at the wrong size");
    load_part(k, 0, out, bytes);
  }
  void load_part(int k, std::size_t at, void* out, std::size_t bytes) override {
    check_kept(k);
    if (at > slice_bytes_ || bytes > slice_bytes_ - at) {
      throw std::runtime_error("spill store: slice " + std::to_string(k) + " read past its end");
    }
    auto* dst = static_cast<std::uint8_t*>(out);
    for (std::size_t done = 0; done < bytes;) {
      const ssize_t n = ::pread(fd_, dst + done, bytes - done, off_t(offset(k) + at + done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("read slice " + std::to_string(k), errno);
      if (n == 0) fail("read slice " + std::to_string(k), EIO);  // the file lost its end
      done += std::size_t(n);
    }
  }

 private:
  std::size_t offset(int k) const { return std::size_t(k) * slice_bytes_; }
  void check_kept(int k) const {
    if (k < 0 || std::size_t(k) >= kept_.size() || !kept_[std::size_t(k)]) {
      throw std::runtime_error("spill store: slice " + std::to_string(k) + " was never kept");
    }
  }
  void write_all(const std::uint8_t* p, std::size_t bytes, std::size_t at, int k) {
    for (std::size_t done = 0; done < bytes;) {
      const ssize_t n = ::pwrite(fd_, p + done, bytes - done, off_t(at + done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("write slice " + std::to_string(k), errno);
      done += std::size_t(n);
    }
  }
  [[noreturn]] void fail(const std::string& what, int err) const {
    const std::string message = "spill file in " + directory_.string() + ": " + what + ": " + error_text(err);
    if (is_out_of_space(err)) throw DiskFull(message);
    throw std::runtime_error(message);
  }

  std::filesystem::path directory_;
  int fd_ = -1;
  std::size_t slice_bytes_ = 0;
  std::vector<std::uint8_t> packed_;  // a strided slice, packed for one write
  std::vector<bool> kept_;             // by slice index
};

}  // namespace

void SliceStore::load_part(int k, std::size_t, void*, std::size_t) {
  throw std::logic_error("this slice store cannot load part of slice " + std::to_string(k));
}

std::unique_ptr<SliceStore> make_spill_store(const std::filesystem::path& directory) {
  return std::make_unique<SpillStore>(directory);
}

}  // namespace pinhole::processing
