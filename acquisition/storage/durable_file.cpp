#include "pinhole/acquisition/storage/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <system_error>

#include <fmt/format.h>

#include "pinhole/acquisition/storage/crash_point.hpp"

namespace pinhole::acquisition {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail(const fs::path& path, const char* what, int error) {
  throw std::system_error(error, std::generic_category(), fmt::format("{}: {}", path.string(), what));
}

class Fd {
 public:
  Fd(const fs::path& path, int flags) : path_(path), fd_(::open(path.c_str(), flags | O_CLOEXEC, 0644)) {
    if (fd_ < 0) fail(path_, "cannot open", errno);
  }
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void write_all(const std::string& text, off_t at) const {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::pwrite(fd_, text.data() + done, text.size() - done, at + static_cast<off_t>(done));
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail(path_, "cannot write", errno);
      done += static_cast<std::size_t>(n);
    }
  }
  void sync() const {
    if (::fsync(fd_) != 0) fail(path_, "cannot sync", errno);
  }
  void close() {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail(path_, "cannot close", errno);
  }

 private:
  fs::path path_;
  int fd_;
};

bool is_out_of_space(int error) { return error == ENOSPC || error == EDQUOT || error == EFBIG; }

}  // namespace

void sync_path(const fs::path& path) {
  Fd fd(path, O_RDONLY);
  fd.sync();
}

namespace {
void write_file_durably(const fs::path& path, const std::string& text, const char* crash_point_before_rename) {
  fs::path temp = path;
  temp += ".tmp";
  try {
    Fd fd(temp, O_WRONLY | O_CREAT | O_TRUNC);
    fd.write_all(text, 0);
    fd.sync();
    fd.close();
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
  if (crash_point_before_rename) crash_point(crash_point_before_rename);
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) fail(path, "cannot rename the new version into place", ec.value());
  sync_path(path.parent_path().empty() ? fs::path(".") : path.parent_path());
}
}  // namespace

void write_file_durably(const fs::path& path, const std::string& text) { write_file_durably(path, text, nullptr); }

ReservedFile::ReservedFile(fs::path path, const std::string& initial_text, std::size_t bytes)
    : path_(std::move(path)), bytes_(std::max(bytes, initial_text.size())) {
  write_file_durably(path_, initial_text);
  Fd fd(path_, O_WRONLY);
  // Allocates the blocks without changing the size; readers see only initial_text.
  if (::fallocate(fd.get(), FALLOC_FL_KEEP_SIZE, 0, static_cast<off_t>(bytes_)) != 0 && errno != EOPNOTSUPP) {
    fail(path_, "cannot reserve space for it", errno);
  }
  fd.sync();
}

void ReservedFile::write(const std::string& text) const {
  try {
    write_file_durably(path_, text, "report-before-rename");
    return;
  } catch (const std::system_error& e) {
    if (!is_out_of_space(e.code().value()) || text.size() > bytes_) throw;
  }
  // Not atomic, but into blocks already ours: the only way left to say what happened.
  Fd fd(path_, O_WRONLY);
  fd.write_all(text, 0);
  if (::ftruncate(fd.get(), static_cast<off_t>(text.size())) != 0) fail(path_, "cannot truncate", errno);
  fd.sync();
  fd.close();
}

}  // namespace pinhole::acquisition
