// PNG writers for the daemon's preview on a 512 x 512 8-bit frame (the middle
// plane of the bead-140 stack): libpng's simplified API at its defaults (what
// acquisition/daemon/frame_png.cpp uses), the daemon's encode_frame_png()
// itself, and cv::imencode with OpenCV's own defaults (level:-1: no parameters, which
// it tunes for speed: zlib level 1 with the SUB filter), level 1 and level 6
// (zlib's default, what libpng's simplified API uses) with libpng's adaptive
// filters. One thread; `bytes` is the file's size.
//   frame_png_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>
#include <png.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_stack.hpp"
#include "pinhole/acquisition/daemon/frame_png.hpp"

namespace {

const pinhole::drivers::Frame& bead_frame() {
  static const pinhole::drivers::Frame frame = [] {
    const auto& stack = pinhole::bench::cached_stack("bead-140");
    pinhole::drivers::Frame f;
    f.width = std::uint32_t(stack.grid.width);
    f.height = std::uint32_t(stack.grid.height);
    f.format = pinhole::drivers::PixelFormat::Mono8;
    f.pixels = stack.planes[std::size_t(stack.grid.depth / 2)];
    return f;
  }();
  return frame;
}

// libpng's simplified API: first call sizes the buffer, the second fills it.
std::string libpng_simplified_png(const pinhole::drivers::Frame& frame) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = frame.width;
  image.height = frame.height;
  image.format = PNG_FORMAT_GRAY;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&image, nullptr, &size, 0, frame.pixels.data(), 0, nullptr)) {
    throw std::runtime_error(image.message);
  }
  std::string out(size, '\0');
  if (!png_image_write_to_memory(&image, out.data(), &size, 0, frame.pixels.data(), 0, nullptr)) {
    throw std::runtime_error(image.message);
  }
  out.resize(size);
  png_image_free(&image);
  return out;
}

template <std::string (*Encode)(const pinhole::drivers::Frame&)>
void BM_FramePng(benchmark::State& state) {
  const auto& frame = bead_frame();
  const int previous = cv::getNumThreads();
  cv::setNumThreads(1);
  std::size_t bytes = 0;
  for (auto _ : state) {
    const std::string png = Encode(frame);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  cv::setNumThreads(previous);
  state.counters["bytes"] = double(bytes);
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}

// range(0): IMWRITE_PNG_COMPRESSION, -1: none given.
void BM_FramePngOpenCv(benchmark::State& state) {
  const auto& frame = bead_frame();
  const int previous = cv::getNumThreads();
  cv::setNumThreads(1);
  const cv::Mat image(int(frame.height), int(frame.width), CV_8UC1,
                      const_cast<std::uint8_t*>(frame.pixels.data()));
  std::vector<int> params;
  if (state.range(0) >= 0) params = {cv::IMWRITE_PNG_COMPRESSION, int(state.range(0))};
  std::vector<std::uint8_t> png;
  for (auto _ : state) {
    cv::imencode(".png", image, png, params);
    benchmark::DoNotOptimize(png.data());
  }
  cv::setNumThreads(previous);
  state.counters["bytes"] = double(png.size());
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}

BENCHMARK_TEMPLATE(BM_FramePng, libpng_simplified_png)
    ->Name("FramePng/libpng")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_FramePng, pinhole::acquisition::daemon::encode_frame_png)
    ->Name("FramePng/daemon")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FramePngOpenCv)
    ->Name("FramePng/opencv")
    ->ArgName("level")
    ->Arg(-1)
    ->Arg(1)
    ->Arg(6)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
