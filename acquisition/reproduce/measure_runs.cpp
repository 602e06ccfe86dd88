#include "measure_runs.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "measure_args.hpp"

namespace pinhole::reproduce {

namespace {
int marching_cubes_threads = 1;
}  // namespace

void set_marching_cubes_threads(int threads) {
  marching_cubes_threads = threads;
}

nlohmann::json measure_report(const DataSet& data, const Options& options) {
  CLI::App app{"pinhole measure"};
  cli::MeasureArgs args;
  cli::add_measure_options(app, args);
  Options all = options;
  if (std::find(all.begin(), all.end(), "--method") == all.end() &&
      std::find(all.begin(), all.end(), "--threads") == all.end()) {
    all.push_back("--threads");
    all.push_back(std::to_string(marching_cubes_threads));
  }
  // CLI11 takes a vector of arguments last first.
  std::vector<std::string> argv(all.rbegin(), all.rend());
  argv.push_back(data.stack.string());
  try {
    app.parse(argv);
  } catch (const CLI::ParseError& e) {
    throw std::logic_error(measure_command(data, options) + ": " + e.what());
  }
  cli::note_given_options(app, args);
  args.json = true;
  cli::check_method_options(args);
  return cli::measure_stack(args).report;
}

std::string measure_command(const DataSet& data, const Options& options) {
  std::string text = "pinhole measure " + data.stack.string();
  for (const std::string& o : options) text += " " + o;
  return text;
}

std::optional<Reading> read_object(const nlohmann::json& objects, const Truth& truth) {
  const nlohmann::json* best = nullptr;
  double best_distance = 0;
  for (const auto& o : objects) {
    if (o["volume_um3"].get<double>() < 0.1 * truth.volume_um3) continue;
    const auto c = o["centroid_um"].get<std::array<double, 3>>();
    const double d = std::hypot(c[0] - truth.centroid_um[0], c[1] - truth.centroid_um[1],
                                c[2] - truth.centroid_um[2]);
    if (!best || d < best_distance) best = &o, best_distance = d;
  }
  if (!best) return std::nullopt;
  Reading r;
  r.volume_um3 = (*best)["volume_um3"].get<double>();
  r.area_um2 = (*best)["area_um2"].get<double>();
  r.volume_error_pct = 100.0 * (r.volume_um3 / truth.volume_um3 - 1.0);
  r.area_error_pct = 100.0 * (r.area_um2 / truth.area_um2 - 1.0);
  if (best->contains("iso") && (*best)["iso"].is_number()) r.iso = (*best)["iso"].get<double>();
  return r;
}

Reading read_object_or_throw(const nlohmann::json& objects, const Truth& truth,
                             const std::string& command) {
  if (auto r = read_object(objects, truth)) return *r;
  throw std::runtime_error(command + ": no object near " + truth.object + " (" +
                           std::to_string(objects.size()) + " listed)");
}

}  // namespace pinhole::reproduce
