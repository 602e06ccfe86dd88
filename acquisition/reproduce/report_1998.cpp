#include "report_1998.hpp"

namespace pinhole::reproduce {

const std::array<ReportTable, 5>& report_tables() {
  // Each table's rows as printed: larger volume configuration, then smaller;
  // within a row exact intersection point, then middle point of the edge.
  static const std::array<ReportTable, 5> tables{{
      // Table 1: Threshold = 240 (the brighter data set, with the median operator).
      {1,
       true,
       240,
       true,
       {{{{{1780.83, 0.77, 755.68, 6.90}, {1796.21, 1.64, 822.64, 16.38}}},
         {{{1780.87, 0.78, 755.61, 6.90}, {1796.29, 1.64, 822.55, 16.37}}}}}},
      // Table 2: Threshold = 245.
      {2,
       true,
       245,
       true,
       {{{{{1747.71, -1.10, 752.31, 6.43}, {1762.38, -0.27, 817.91, 15.71}}},
         {{{1745.76, -1.21, 752.22, 6.42}, {1762.49, -0.26, 817.91, 15.71}}}}}},
      // Table 3: Threshold = 245, with no median operator.
      {3,
       true,
       245,
       false,
       {{{{{1742.96, -1.37, 907.55, 28.39}, {1760.06, -0.40, 1022.37, 44.64}}},
         {{{1748.33, -1.06, 893.69, 26.43}, {1767.34, 0.01, 1002.01, 41.76}}}}}},
      // Table 4: Threshold = 150 (the other, dimmer data set; the caption names no
      // filter, taken as Tables 1 and 2: with the median).
      {4,
       false,
       150,
       true,
       {{{{{1961.29, 10.99, 1034.25, 46.32}, {1987.15, 12.45, 1073.45, 51.86}}},
         {{{1963.14, 11.09, 1033.30, 46.18}, {1989.28, 12.57, 1073.89, 51.92}}}}}},
      // Table 5: Threshold = 157.
      {5,
       false,
       157,
       true,
       {{{{{1930.91, 9.27, 1112.10, 57.33}, {1977.50, 11.90, 1104.07, 56.19}}},
         {{{1933.26, 9.40, 1117.46, 58.09}, {1980.01, 12.05, 1102.59, 55.98}}}}}},
  }};
  return tables;
}

}  // namespace pinhole::reproduce
