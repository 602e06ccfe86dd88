// pinhole's 3x3 median (processing/filters/median_3x3.cpp, the streaming
// measurer's median-2d) against OpenCV's cv::medianBlur(3) on a 512 x 512
// slice, 8 and 16 bit: the middle plane of the bead-140 stack (16 bit: its
// values times 257, the same order statistics). OpenCV on one thread (as ours
// runs) and on its default pool. The two differ only at the border (ours: the
// median of the window's part inside the image; OpenCV: edge pixels
// repeated), which the benchmark reports as `border_pixels_differ`.
//   median_3x3_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "bench_stack.hpp"
#include "pinhole/processing/prefilter.hpp"

namespace {

struct Slice {
  int width = 0, height = 0;
  std::vector<std::uint8_t> eight;
  std::vector<std::uint16_t> sixteen;
};

const Slice& bead_slice() {
  static const Slice slice = [] {
    const auto& stack = pinhole::bench::cached_stack("bead-140");
    Slice s;
    s.width = stack.grid.width;
    s.height = stack.grid.height;
    s.eight = stack.planes[std::size_t(stack.grid.depth / 2)];
    for (std::uint8_t v : s.eight) s.sixteen.push_back(std::uint16_t(v * 257));
    return s;
  }();
  return slice;
}

template <class T>
const std::vector<T>& pixels(const Slice& s) {
  if constexpr (sizeof(T) == 1) {
    return s.eight;
  } else {
    return s.sixteen;
  }
}

template <class T>
void set_counters(benchmark::State& state, const Slice& s) {
  state.SetItemsProcessed(std::int64_t(state.iterations()) * s.width * s.height);
  state.SetBytesProcessed(std::int64_t(state.iterations()) * s.width * s.height *
                          std::int64_t(sizeof(T)));
}

template <class T>
void BM_Median3x3Pinhole(benchmark::State& state) {
  const Slice& s = bead_slice();
  const std::vector<T>& in = pixels<T>(s);
  std::vector<T> out(in.size());
  for (auto _ : state) {
    pinhole::processing::median_3x3(in.data(), out.data(), s.width, s.height);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_counters<T>(state, s);
}

// range(0): OpenCV's threads (0 = its default pool).
template <class T>
void BM_Median3x3OpenCv(benchmark::State& state) {
  const Slice& s = bead_slice();
  const std::vector<T>& in = pixels<T>(s);
  const int type = sizeof(T) == 1 ? CV_8UC1 : CV_16UC1;
  const int previous = cv::getNumThreads();
  cv::setNumThreads(int(state.range(0)) == 0 ? -1 : int(state.range(0)));
  const cv::Mat src(s.height, s.width, type, const_cast<T*>(in.data()));
  std::vector<T> out(in.size());
  cv::Mat dst(s.height, s.width, type, out.data());
  for (auto _ : state) {
    cv::medianBlur(src, dst, 3);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  cv::setNumThreads(previous);
  set_counters<T>(state, s);
  // Same output inside the border, by construction of both; counted, not assumed.
  std::vector<T> ours(in.size());
  pinhole::processing::median_3x3(in.data(), ours.data(), s.width, s.height);
  int inner = 0, border = 0;
  for (int y = 0; y < s.height; ++y) {
    for (int x = 0; x < s.width; ++x) {
      const std::size_t i = std::size_t(y) * s.width + x;
      const bool edge = x == 0 || y == 0 || x == s.width - 1 || y == s.height - 1;
      if (ours[i] != out[i]) ++(edge ? border : inner);
    }
  }
  state.counters["inner_pixels_differ"] = inner;
  state.counters["border_pixels_differ"] = border;
}

BENCHMARK_TEMPLATE(BM_Median3x3Pinhole, std::uint8_t)
    ->Name("Median3x3/pinhole/8bit")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Median3x3OpenCv, std::uint8_t)
    ->Name("Median3x3/opencv/8bit")
    ->ArgName("cv_threads")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Median3x3Pinhole, std::uint16_t)
    ->Name("Median3x3/pinhole/16bit")
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Median3x3OpenCv, std::uint16_t)
    ->Name("Median3x3/opencv/16bit")
    ->ArgName("cv_threads")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
