#include "table.hpp"

#include <fmt/format.h>

namespace pinhole::reproduce {

std::string value_and_error(double value, double error_pct) {
  return fmt::format("{:.2f} ({:+.2f})", value, error_pct);
}

std::string csv_number(double value) {
  return fmt::format("{:.10g}", value);
}

}  // namespace pinhole::reproduce
