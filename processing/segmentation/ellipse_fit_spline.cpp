#include "segmentation/ellipse_fit_spline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pinhole::processing::segmentation {

// Unit knot spacing. At the inner knots M[i-1] + 4 M[i] + M[i+1] = 6 (second
// difference of y); not-a-knot (the third derivative continuous at knots 1
// and n-2) makes M[0] = 2 M[1] - M[2], which turns the first equation into
// 6 M[1] = its right side, and the same at the other end. The inner ones left
// are tridiagonal (Thomas' algorithm).
CubicSpline::CubicSpline(std::vector<double> values) : y_(std::move(values)), m_(y_.size(), 0.0) {
  const std::size_t n = y_.size();
  if (n == 0) throw std::invalid_argument("a spline needs at least one value");
  auto rhs = [&](std::size_t i) { return 6 * (y_[i - 1] - 2 * y_[i] + y_[i + 1]); };
  if (n == 3) {
    std::fill(m_.begin(), m_.end(), rhs(1) / 6);
    return;
  }
  if (n < 4) return;  // a line or a constant
  m_[1] = rhs(1) / 6;
  m_[n - 2] = rhs(n - 2) / 6;
  // Unknowns M[2..n-3]: diagonal 4, neighbours 1, the known ends moved right.
  const std::size_t k = n - 4;
  if (k > 0) {
    std::vector<double> diag(k, 4.0), right(k);
    for (std::size_t j = 0; j < k; ++j) right[j] = rhs(j + 2);
    right[0] -= m_[1];
    right[k - 1] -= m_[n - 2];
    for (std::size_t j = 1; j < k; ++j) {
      const double w = 1.0 / diag[j - 1];
      diag[j] -= w;
      right[j] -= w * right[j - 1];
    }
    m_[k + 1] = right[k - 1] / diag[k - 1];
    for (std::size_t j = k - 1; j-- > 0;) m_[j + 2] = (right[j] - m_[j + 3]) / diag[j];
  }
  m_[0] = 2 * m_[1] - m_[2];
  m_[n - 1] = 2 * m_[n - 2] - m_[n - 3];
}

double CubicSpline::operator()(double t) const {
  const std::size_t n = y_.size();
  if (n == 1) return y_[0];
  const std::size_t i = std::size_t(std::clamp(std::floor(t), 0.0, double(n - 2)));
  const double u = t - double(i), w = 1 - u;
  return m_[i] * w * w * w / 6 + m_[i + 1] * u * u * u / 6 + (y_[i] - m_[i] / 6) * w +
         (y_[i + 1] - m_[i + 1] / 6) * u;
}

SectionSpline::SectionSpline(const std::vector<std::optional<SectionEllipse>>& sections) {
  first_ = -1;
  for (int p = 0; p < int(sections.size()); ++p) {
    if (!sections[std::size_t(p)]) continue;
    if (first_ < 0) first_ = p;
    if (p != first_ && !sections[std::size_t(p - 1)]) {
      throw std::invalid_argument("section spline: the planes with a section have a gap");
    }
    last_ = p;
  }
  if (first_ < 0) throw std::invalid_argument("section spline: no plane has a section");
  std::vector<double> values[5];
  for (int p = first_; p <= last_; ++p) {
    const SectionEllipse& e = *sections[std::size_t(p)];
    const double parameters[5] = {e.cu, e.cv, e.suu, e.suv, e.svv};
    for (int j = 0; j < 5; ++j) values[j].push_back(parameters[j]);
  }
  for (auto& v : values) splines_.emplace_back(std::move(v));
  first_section_ = *sections[std::size_t(first_)];
  last_section_ = *sections[std::size_t(last_)];
  below_ = end_cap(true);
  above_ = end_cap(false);
}

SectionEllipse SectionSpline::evaluate(double t) const {
  const double s = t - first_;
  SectionEllipse e;
  e.cu = splines_[0](s);
  e.cv = splines_[1](s);
  e.suu = splines_[2](s);
  e.suv = splines_[3](s);
  e.svv = splines_[4](s);
  return e;
}

SectionSpline::EndCap SectionSpline::end_cap(bool below) const {
  const SectionEllipse& end = below ? first_section_ : last_section_;
  if (first_ == last_) return {true, 0.5};
  // Followed in small steps, so that the cap ends where the ellipse first
  // stops being one or stops shrinking, even if the cubic turns back later.
  constexpr int kSteps = 64;
  double area = end.area_um2();
  double extent = 0;
  for (int i = 1; i <= kSteps; ++i) {
    const double beyond = double(i) / kSteps;
    const SectionEllipse e = evaluate(below ? first_ - beyond : last_ + beyond);
    if (!e.valid()) break;  // the pole
    if (e.area_um2() >= area) {
      if (i == 1) return {true, 0.5};  // not shrinking from the end plane on: a flat end
      break;
    }
    area = e.area_um2();
    extent = beyond;
  }
  return {false, extent};
}

std::optional<SectionEllipse> SectionSpline::at(double t) const {
  if (t >= first_ && t <= last_) {
    if (first_ == last_) return first_section_;
    // Interpolated shape matrices of valid ends can still dip out of
    // positive definiteness between noisy sections: no ellipse there.
    const SectionEllipse e = evaluate(t);
    return e.valid() ? std::optional(e) : std::nullopt;
  }
  const bool below = t < first_;
  const double beyond = below ? first_ - t : t - last_;
  const EndCap& cap = below ? below_ : above_;
  if (beyond > cap.extent) return std::nullopt;
  if (cap.hold) return below ? first_section_ : last_section_;
  return evaluate(t);
}

}  // namespace pinhole::processing::segmentation
