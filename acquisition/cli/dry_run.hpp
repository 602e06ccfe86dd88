#pragma once
// `pinhole scan --dry-run`: the schedule a plan implies, without any device.

#include <cstdio>

#include "pinhole/acquisition/plan/plan_series.hpp"
#include "pinhole/acquisition/plan/scan_plan.hpp"

namespace pinhole::cli {

void print_dry_run(std::FILE* out, const acquisition::ScanPlan& plan);
// Every scan of a list in turn, then the series' totals.
void print_dry_run(std::FILE* out, const acquisition::PlanSeries& series);

}  // namespace pinhole::cli
