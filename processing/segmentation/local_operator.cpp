// The six local operators on OpenCV: box filter, median, grey dilation and
// erosion and their compositions, all with the edge pixels repeated outwards
// (local_operator.hpp says why).
#include "pinhole/processing/local_operator.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "segmentation/wide_median.hpp"

namespace pinhole::processing {

namespace {

// OpenCV's medianBlur takes 16-bit slices only up to this size.
constexpr int kOpenCvMedian16BitMaxSize = 5;

void check(const LocalOperator& op, const SliceView& slice) {
  if (op.size < kMinLocalOperatorSize || op.size > kMaxLocalOperatorSize || op.size % 2 == 0) {
    throw std::invalid_argument("local operator " + to_string(op) + ": the size must be odd, " +
                                std::to_string(kMinLocalOperatorSize) + " to " +
                                std::to_string(kMaxLocalOperatorSize));
  }
  if (slice.bits != 8 && slice.bits != 16) {
    throw std::invalid_argument("local operator: slices must be 8 or 16 bit (got " +
                                std::to_string(slice.bits) + ")");
  }
  if (slice.width < 1 || slice.height < 1 || slice.data == nullptr) {
    throw std::invalid_argument("local operator: empty slice");
  }
  const std::size_t packed = std::size_t(slice.width) * (slice.bits / 8);
  if (slice.row_stride_bytes != 0 && slice.row_stride_bytes < packed) {
    throw std::invalid_argument("local operator: row stride shorter than a row");
  }
}

}  // namespace

void apply_local_operator(const LocalOperator& op, const SliceView& slice, void* dst) {
  check(op, slice);
  const int type = slice.bits == 8 ? CV_8UC1 : CV_16UC1;
  const std::size_t packed = std::size_t(slice.width) * (slice.bits / 8);
  const std::size_t stride = slice.row_stride_bytes ? slice.row_stride_bytes : packed;
  // OpenCV's Mat has no const view; the source is only read.
  const cv::Mat in(slice.height, slice.width, type, const_cast<void*>(slice.data), stride);
  cv::Mat out(slice.height, slice.width, type, dst, packed);
  const cv::Size window(op.size, op.size);
  const cv::Point centre(-1, -1);
  const cv::Mat square = cv::getStructuringElement(cv::MORPH_RECT, window);
  switch (op.kind) {
    case LocalOperatorKind::Mean:
      cv::blur(in, out, window, centre, cv::BORDER_REPLICATE);
      break;
    case LocalOperatorKind::Median:
      if (slice.bits == 16 && op.size > kOpenCvMedian16BitMaxSize) {
        segmentation::wide_median_16bit(static_cast<const std::uint16_t*>(slice.data), stride,
                                        static_cast<std::uint16_t*>(dst), slice.width, slice.height,
                                        op.size);
      } else {
        cv::medianBlur(in, out, op.size);  // always BORDER_REPLICATE
      }
      break;
    case LocalOperatorKind::Maximum:
      cv::dilate(in, out, square, centre, 1, cv::BORDER_REPLICATE);
      break;
    case LocalOperatorKind::Minimum:
      cv::erode(in, out, square, centre, 1, cv::BORDER_REPLICATE);
      break;
    case LocalOperatorKind::Opening:
      cv::morphologyEx(in, out, cv::MORPH_OPEN, square, centre, 1, cv::BORDER_REPLICATE);
      break;
    case LocalOperatorKind::Closing:
      cv::morphologyEx(in, out, cv::MORPH_CLOSE, square, centre, 1, cv::BORDER_REPLICATE);
      break;
  }
  // OpenCV writes into dst as long as the size and type match, which they do.
  if (out.data != dst) throw std::logic_error("local operator: OpenCV reallocated the output");
}

}  // namespace pinhole::processing
