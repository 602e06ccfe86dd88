#pragma once
// One measurement of a data set exactly as `pinhole measure STACK OPTIONS...
// --json` makes it: the options go through the measure command's own parser
// and entry point (cli/measure_args.hpp), so the command a table prints
// beside a number is the one that gives it.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "datasets.hpp"

namespace pinhole::reproduce {

using Options = std::vector<std::string>;  // e.g. {"--iso", "240", "--vertices", "midpoint"}

// The report `pinhole measure --json` prints. Throws what the command would
// refuse (cli::BadInput) and std::logic_error for options it cannot parse.
nlohmann::json measure_report(const DataSet& data, const Options& options);

// Threads for the marching cubes' runs (--threads; a run whose options pick
// another method, or give --threads, is left as it is). The numbers are the
// same bits for every count, so the commands printed leave it out.
void set_marching_cubes_threads(int threads);

// "pinhole measure DIR/stacks/bright-70.ome.tif --iso 240 ..."
std::string measure_command(const DataSet& data, const Options& options);

// A volume and an area, with their errors against a truth in %.
struct Reading {
  double volume_um3 = 0;
  double area_um2 = 0;
  double volume_error_pct = 0;
  double area_error_pct = 0;
  double iso = 0;
};

// The listed object nearest the truth's centroid (of those at least a tenth
// of its volume: not a noise speck beside it), read against that truth;
// nullopt when none is.
std::optional<Reading> read_object(const nlohmann::json& objects, const Truth& truth);
// The same, throwing std::runtime_error (naming the command) when no object matches.
Reading read_object_or_throw(const nlohmann::json& objects, const Truth& truth,
                             const std::string& command);

}  // namespace pinhole::reproduce
