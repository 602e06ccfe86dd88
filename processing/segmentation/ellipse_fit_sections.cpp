// Per plane: the section's outer outline (cv::findContours, holes ignored:
// the model is a filled ellipse), the midpoints of the pixel edges between the
// outline and the outside (where the threshold's edge lies, on average, in
// every direction: the outline pixels' own centres sit up to half a pixel
// inside it), then cv::fitEllipse through those points in um. A section too
// small for five such points, or whose fit is far off its own area or lies
// outside it (a degenerate outline), gets its moment ellipse instead: the
// ellipse with the section's area and second moments, each pixel counted as
// its square.
#include "segmentation/ellipse_fit_sections.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace pinhole::processing::segmentation {

namespace {

// A fitted ellipse is kept when its area is within this factor of the section's.
constexpr double kFitAreaTolerance = 2.0;
constexpr int kMinFitPoints = 6;  // fitEllipse needs 5; a 1-pixel section has 4, a 2-pixel one 6

SectionEllipse from_rotated_rect(const cv::RotatedRect& r) {
  // OpenCV: the width axis points along angle (degrees, from u towards v).
  const double t = double(r.angle) * std::numbers::pi / 180.0;
  const double c = std::cos(t), s = std::sin(t);
  const double a2 = 0.25 * double(r.size.width) * double(r.size.width);
  const double b2 = 0.25 * double(r.size.height) * double(r.size.height);
  SectionEllipse e;
  e.cu = r.center.x;
  e.cv = r.center.y;
  e.suu = a2 * c * c + b2 * s * s;
  e.suv = (a2 - b2) * c * s;
  e.svv = a2 * s * s + b2 * c * c;
  return e;
}

// The ellipse of a uniform body with the section's area, centroid and second
// moments (of a filled ellipse, covariance = S / 4).
SectionEllipse moment_ellipse(const cv::Mat& filled, double pu, double pv) {
  const cv::Moments m = cv::moments(filled, true);
  SectionEllipse e;
  e.cu = m.m10 / m.m00 * pu;
  e.cv = m.m01 / m.m00 * pv;
  e.suu = 4 * (m.mu20 / m.m00 + 1.0 / 12) * pu * pu;
  e.suv = 4 * (m.mu11 / m.m00) * pu * pv;
  e.svv = 4 * (m.mu02 / m.m00 + 1.0 / 12) * pv * pv;
  return e;
}

}  // namespace

std::array<int, 2> plane_axes(Axis axis) {
  switch (axis) {
    case Axis::X:
      return {1, 2};
    case Axis::Y:
      return {0, 2};
    case Axis::Z:
      break;
  }
  return {0, 1};
}

double SectionEllipse::area_um2() const {
  return std::numbers::pi * std::sqrt(std::max(0.0, suu * svv - suv * suv));
}

bool SectionEllipse::valid() const {
  return std::isfinite(cu) && std::isfinite(cv) && std::isfinite(suu) && std::isfinite(suv) &&
         std::isfinite(svv) && suu > 0 && svv > 0 && suu * svv - suv * suv > 0;
}

std::vector<std::optional<SectionEllipse>> fit_sections(const ObjectBox& box, Axis axis,
                                                        const std::array<double, 3>& voxel_um,
                                                        SectionFitCounts* counts) {
  const int a = int(axis);
  const auto [au, av] = plane_axes(axis);
  const int nu = box.size[au], nv = box.size[av];
  const double pu = voxel_um[au], pv = voxel_um[av];
  std::vector<std::optional<SectionEllipse>> sections(std::size_t(box.size[a]));
  cv::Mat plane(nv, nu, CV_8UC1), filled(nv, nu, CV_8UC1);
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Point2f> edge_points;
  for (int p = 0; p < box.size[a]; ++p) {
    std::array<int, 3> xyz{};
    xyz[a] = p;
    for (int v = 0; v < nv; ++v) {
      xyz[av] = v;
      std::uint8_t* row = plane.ptr<std::uint8_t>(v);
      for (int u = 0; u < nu; ++u) {
        xyz[au] = u;
        row[u] = box.at(xyz[0], xyz[1], xyz[2]);
      }
    }
    contours.clear();
    cv::findContours(plane, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours.empty()) continue;
    filled.setTo(0);
    cv::drawContours(filled, contours, -1, cv::Scalar(255), cv::FILLED);
    auto outside = [&](int u, int v) {
      return u < 0 || v < 0 || u >= nu || v >= nv || filled.at<std::uint8_t>(v, u) == 0;
    };
    // Each outline pixel once (a contour visits a one-pixel-wide neck twice).
    edge_points.clear();
    cv::Mat seen = cv::Mat::zeros(nv, nu, CV_8UC1);
    for (const auto& contour : contours) {
      for (const cv::Point& q : contour) {
        if (seen.at<std::uint8_t>(q.y, q.x)) continue;
        seen.at<std::uint8_t>(q.y, q.x) = 1;
        constexpr int kSteps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const auto& d : kSteps) {
          if (outside(q.x + d[0], q.y + d[1])) {
            edge_points.emplace_back(float((q.x + 0.5 * d[0]) * pu),
                                     float((q.y + 0.5 * d[1]) * pv));
          }
        }
      }
    }
    const SectionEllipse moments = moment_ellipse(filled, pu, pv);
    std::optional<SectionEllipse> fit;
    if (edge_points.size() >= std::size_t(kMinFitPoints)) {
      const SectionEllipse e = from_rotated_rect(cv::fitEllipse(edge_points));
      double lo_u = edge_points[0].x, hi_u = lo_u, lo_v = edge_points[0].y, hi_v = lo_v;
      for (const cv::Point2f& q : edge_points) {
        lo_u = std::min(lo_u, double(q.x));
        hi_u = std::max(hi_u, double(q.x));
        lo_v = std::min(lo_v, double(q.y));
        hi_v = std::max(hi_v, double(q.y));
      }
      const double ratio = e.area_um2() / moments.area_um2();
      const bool centre_inside = e.cu >= lo_u && e.cu <= hi_u && e.cv >= lo_v && e.cv <= hi_v;
      if (e.valid() && centre_inside && ratio < kFitAreaTolerance && ratio > 1 / kFitAreaTolerance)
        fit = e;
    }
    if (counts) ++(fit ? counts->fitted : counts->moments);
    sections[std::size_t(p)] = fit ? *fit : moments;
  }
  return sections;
}

}  // namespace pinhole::processing::segmentation
