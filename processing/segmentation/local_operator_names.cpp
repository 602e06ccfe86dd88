#include <array>
#include <charconv>
#include <stdexcept>
#include <utility>

#include "pinhole/processing/local_operator.hpp"

namespace pinhole::processing {
namespace {

// The canonical names first: to_string() gives those, parse accepts all.
constexpr std::array<std::pair<std::string_view, LocalOperatorKind>, 8> kNames{{
    {"mean", LocalOperatorKind::Mean},
    {"median", LocalOperatorKind::Median},
    {"maximum", LocalOperatorKind::Maximum},
    {"minimum", LocalOperatorKind::Minimum},
    {"opening", LocalOperatorKind::Opening},
    {"closing", LocalOperatorKind::Closing},
    {"dilation", LocalOperatorKind::Maximum},
    {"erosion", LocalOperatorKind::Minimum},
}};

}  // namespace

std::string_view to_string(LocalOperatorKind kind) {
  for (const auto& [name, k] : kNames) {
    if (k == kind) return name;
  }
  return "median";
}

std::string to_string(const LocalOperator& op) {
  return std::string(to_string(op.kind)) + ":" + std::to_string(op.size);
}

std::ostream& operator<<(std::ostream& os, const LocalOperator& op) {
  return os << to_string(op);
}

LocalOperator parse_local_operator(std::string_view text) {
  const std::size_t colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  LocalOperator op;
  bool known = false;
  for (const auto& [n, k] : kNames) {
    if (n == name) {
      op.kind = k;
      known = true;
    }
  }
  if (!known) {
    throw std::invalid_argument("'" + std::string(text) + "': unknown local operator '" +
                                std::string(name) +
                                "' (known: mean, median, maximum or dilation, minimum or erosion, "
                                "opening, closing; NAME or NAME:SIZE)");
  }
  if (colon == std::string_view::npos) return op;
  const std::string_view size = text.substr(colon + 1);
  int value = 0;
  const auto [end, error] = std::from_chars(size.data(), size.data() + size.size(), value);
  const bool whole = error == std::errc() && end == size.data() + size.size() && !size.empty();
  if (!whole || value < kMinLocalOperatorSize || value > kMaxLocalOperatorSize || value % 2 == 0) {
    throw std::invalid_argument(
        "'" + std::string(text) + "': the size must be an odd number from " +
        std::to_string(kMinLocalOperatorSize) + " to " + std::to_string(kMaxLocalOperatorSize) +
        " (the window is SIZE x SIZE pixels)");
  }
  op.size = value;
  return op;
}

}  // namespace pinhole::processing
