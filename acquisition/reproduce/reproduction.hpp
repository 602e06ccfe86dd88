#pragma once
// pinhole reproduce from end to end: simulates the data sets, measures them
// the report's way and pinhole's, prints the tables, and writes DIR/report.md,
// a CSV per table and the plots (DIR/*.png).

#include <cstdio>
#include <filesystem>

namespace pinhole::reproduce {

struct ReproduceOptions {
  std::filesystem::path out;
  std::filesystem::path config;  // the shipped config/ folder
  bool quick = false;
  int threads = 2;  // marching cubes' slab threads (the numbers do not depend on it)
};

// The tables go to `out`, the progress line to stderr. Returns whether every
// finding held. Throws cli::BadInput for inputs it refuses, std::runtime_error
// when a step fails.
bool run_reproduction(const ReproduceOptions& options, std::FILE* out);

}  // namespace pinhole::reproduce
