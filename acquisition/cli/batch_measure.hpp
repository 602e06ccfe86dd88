#pragma once
// `pinhole measure A.tif B.tif DIR 'GLOB' ...`: many stacks in one process,
// each measured by measure_stack() as a single `pinhole measure` measures it
// (the same settings rules, the same numbers), --jobs at a time, into one
// table (CSV or JSON lines, one row per object per stack). A stack that cannot
// be measured is reported on stderr and skipped; the exit code is 1 when any was.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "measure_args.hpp"

namespace pinhole::cli {

struct BatchOptions {
  int jobs = 1;               // stacks measured at once
  std::string table = "csv";  // csv or jsonl
  std::string output;         // the table's file; empty = stdout
  bool progress = true;       // a progress bar on stderr when it is a terminal
};

void add_batch_options(CLI::App& cmd, BatchOptions& options);

// Batch mode: several STACKs, a directory or a pattern among them, or a batch
// option given.
bool is_batch(const MeasureArgs& args, const BatchOptions& options, const CLI::App& cmd);

// Measures every stack the inputs name; returns the exit code (0, or 1 when
// some stack failed). Throws BadInput for options batch mode cannot honour.
int measure_batch(const MeasureArgs& args, const BatchOptions& options);

// The stack files an input names: itself (a file, or one that does not exist,
// whose reading then fails), a directory's *.tif / *.tiff in name order, or a
// glob pattern's matches in name order. Empty: a directory without stacks, or
// a pattern without matches.
std::vector<std::filesystem::path> stacks_of_input(const std::string& input);

}  // namespace pinhole::cli
