#pragma once
// The report's qualitative findings, each checked on pinhole's numbers and
// stated with the figures that show it (or that it does not hold).

#include <string>
#include <vector>

#include "report_tables.hpp"
#include "studies.hpp"

namespace pinhole::reproduce {

struct Finding {
  std::string statement;  // the report's claim
  bool holds = false;
  std::string evidence;  // pinhole's figures
};

std::vector<Finding> check_findings(const std::vector<MeasuredReportTable>& tables,
                                    const ThresholdSweep& sweep, const DividingStudy& dividing,
                                    const std::vector<MethodRow>& default_rows);

}  // namespace pinhole::reproduce
