// What `pinhole measure` prints, for either method.
#include "measure_args.hpp"
#include "pinhole/acquisition/report/report.hpp"
#include "result_table.hpp"
#include "warning_lines.hpp"

namespace pinhole::cli {

nlohmann::json iso_series_json(const std::string& channel,
                               const processing::MeasurementResult& first,
                               const std::vector<processing::MeasurementResult>& others) {
  nlohmann::json series = nlohmann::json::array();
  auto add = [&](const processing::MeasurementResult& r) {
    nlohmann::json objects = nlohmann::json::array();
    for (const auto& o : r.objects) objects.push_back(acquisition::object_json(channel, o));
    series.push_back({{"iso", r.iso}, {"small_objects", r.small_objects}, {"objects", objects}});
  };
  add(first);
  for (const auto& r : others) add(r);
  return series;
}

namespace {

void print_iso_series(std::FILE* out, const nlohmann::json& series) {
  std::fprintf(out, "\nthreshold series (one pass):\n%10s %7s %14s %14s %14s\n", "iso", "object",
               "volume um3", "area um2", "sphericity");
  for (const auto& level : series) {
    for (const auto& o : level["objects"]) {
      std::fprintf(out, "%10g %7d %14.3f %14.3f %14.4f\n", level["iso"].get<double>(),
                   o["id"].get<int>(), o["volume_um3"].get<double>(), o["area_um2"].get<double>(),
                   o["sphericity"].get<double>());
    }
    if (level["objects"].empty()) std::fprintf(out, "%10g %7s\n", level["iso"].get<double>(), "-");
  }
}

}  // namespace

void print_report(const MeasureArgs& args, const MeasuredStack& m) {
  if (args.json) {
    std::printf("%s\n", m.report.dump(2).c_str());
    return;
  }
  if (!m.header.empty()) {
    std::printf("%s\n", m.header.c_str());
  } else {
    const acquisition::StackInfo& info = m.info;
    std::printf(
        "stack %s: %ux%ux%d, %d channel(s), voxel %.4f x %.4f x %.4f um, channel %s, iso %g, %s\n",
        info.path.c_str(), info.size_x, info.size_y, info.size_z, info.size_c, m.voxel[0],
        m.voxel[1], m.voxel[2], m.channel.c_str(), m.report["settings"]["iso"].get<double>(),
        m.report["settings"]["method"].get<std::string>().c_str());
  }
  for (const std::string& line : m.notes) std::printf("%s\n", line.c_str());
  print_result_table(stdout, m.report);
  if (m.report.contains("iso_series")) print_iso_series(stdout, m.report["iso_series"]);
  print_report_warnings(stdout, m.report);
}

}  // namespace pinhole::cli
