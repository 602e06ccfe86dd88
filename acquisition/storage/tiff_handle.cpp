#include "tiff_handle.hpp"

#include <cstdarg>
#include <cstdio>

#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::acquisition::detail {
namespace {

// Refuse single allocations above this, so a corrupt tag cannot make libtiff
// try to allocate gigabytes.
constexpr tmsize_t kMaxSingleAllocBytes = tmsize_t{1} << 31;

int capture_error(TIFF*, void* user_data, const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  auto& message = *static_cast<std::string*>(user_data);
  message = module && *module ? std::string(module) + ": " + buf : std::string(buf);
  return 1;  // handled: keep it off stderr
}

int ignore_warning(TIFF*, void*, const char*, const char*, va_list) { return 1; }

}  // namespace

TiffHandle::TiffHandle(const std::filesystem::path& path, const char* mode)
    : path_(path), sink_(std::make_unique<Sink>()) {
  TIFFOpenOptions* opts = TIFFOpenOptionsAlloc();
  if (!opts) throw TiffError(path_, "out of memory opening the file");
  TIFFOpenOptionsSetErrorHandlerExtR(opts, capture_error, &sink_->last_error);
  TIFFOpenOptionsSetWarningHandlerExtR(opts, ignore_warning, nullptr);
  TIFFOpenOptionsSetMaxSingleMemAlloc(opts, kMaxSingleAllocBytes);
  tif_ = TIFFOpenExt(path_.c_str(), mode, opts);
  TIFFOpenOptionsFree(opts);
  if (!tif_) {
    const bool writing = mode[0] == 'w';
    fail(writing ? "cannot create the file" : "cannot open as TIFF");
  }
}

TiffHandle::~TiffHandle() {
  if (tif_) TIFFClose(tif_);
}

void TiffHandle::check(bool ok, const std::string& what) const {
  if (!ok) fail(what);
}

void TiffHandle::fail(const std::string& what) const {
  const std::string& detail = sink_->last_error;
  throw TiffError(path_, detail.empty() ? what : what + " (" + detail + ")");
}

void TiffHandle::close() {
  if (!tif_) return;
  TIFF* tif = tif_;
  tif_ = nullptr;
  const bool flushed = TIFFFlush(tif) == 1;
  TIFFClose(tif);
  if (!flushed) fail("cannot flush the file");
}

}  // namespace pinhole::acquisition::detail
