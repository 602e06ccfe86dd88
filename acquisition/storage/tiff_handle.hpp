#pragma once
// RAII around a libtiff handle whose error and warning messages are captured
// per handle (libtiff >= 4.5 open options) instead of printed to stderr, so
// they can go into the exception that reports the failure.

#include <tiffio.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace pinhole::acquisition::detail {

class TiffHandle {
 public:
  // mode as for TIFFOpen ("r", "r+", "w", "w8" ...). Throws TiffError.
  TiffHandle(const std::filesystem::path& path, const char* mode);
  ~TiffHandle();
  TiffHandle(const TiffHandle&) = delete;
  TiffHandle& operator=(const TiffHandle&) = delete;

  TIFF* get() const { return tif_; }
  const std::filesystem::path& path() const { return path_; }

  // Throws TiffError "PATH: WHAT: <last libtiff error>" when ok is false.
  void check(bool ok, const std::string& what) const;
  [[noreturn]] void fail(const std::string& what) const;
  const std::string& last_error() const { return sink_->last_error; }
  void clear_error() { sink_->last_error.clear(); }

  // Flushes and closes; reports a failed flush (the destructor cannot).
  void close();

 private:
  struct Sink {
    std::string last_error;
  };
  std::filesystem::path path_;
  std::unique_ptr<Sink> sink_;  // stable address: libtiff keeps a pointer to it
  TIFF* tif_ = nullptr;
};

}  // namespace pinhole::acquisition::detail
