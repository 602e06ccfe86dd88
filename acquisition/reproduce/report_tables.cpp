#include "report_tables.hpp"

#include <fmt/format.h>

namespace pinhole::reproduce {

namespace {

const char* vertices_option(Vertices v) {
  return v == Vertices::Exact ? "exact" : "midpoint";
}
const char* ambiguity_option(Configuration c) {
  return c == Configuration::LargerVolume ? "larger-volume" : "smaller-volume";
}
std::string level_text(double level) {
  return fmt::format("{:g}", level);
}

std::string truth_note(const DataSet& data) {
  const Truth& t = data.truth.front();
  return fmt::format("{}: {} ({}x{}x{} voxels of {} x {} x {} um); truth {:.2f} um3, {:.2f} um2.",
                     data.stack.filename().string(), data.spec.description, data.spec.roi.width,
                     data.spec.roi.height, data.spec.slices, data.spec.pixel_um, data.spec.pixel_um,
                     data.spec.step_um, t.volume_um3, t.area_um2);
}

MethodRow measure_row(const DataSet& data, std::string method, Options options) {
  MethodRow row{&data, std::move(method), std::move(options), {}, std::nullopt};
  const nlohmann::json report = measure_report(data, row.options);
  row.reading = read_object_or_throw(report["objects"], data.truth.front(),
                                     measure_command(data, row.options));
  return row;
}

Table layout_rows(std::string id, std::string title, const std::vector<MethodRow>& rows) {
  Table t;
  t.id = std::move(id);
  t.title = std::move(title);
  const bool clipping = !rows.empty() && rows.front().clipped_pct;
  t.header = {"data set", "method", "iso", "volume um3 (error %)", "surface area um2 (error %)"};
  t.csv_header = {"data_set",         "method",   "iso",           "volume_um3",
                  "volume_error_pct", "area_um2", "area_error_pct"};
  if (clipping)
    t.header.push_back("voxels >= iso at 255 (%)"), t.csv_header.push_back("clipped_pct");
  t.csv_header.push_back("command");
  for (const MethodRow& r : rows) {
    const Reading& m = r.reading;
    t.rows.push_back({r.data->spec.name, r.method, fmt::format("{:.1f}", m.iso),
                      value_and_error(m.volume_um3, m.volume_error_pct),
                      value_and_error(m.area_um2, m.area_error_pct)});
    t.csv_rows.push_back({r.data->spec.name, r.method, csv_number(m.iso), csv_number(m.volume_um3),
                          csv_number(m.volume_error_pct), csv_number(m.area_um2),
                          csv_number(m.area_error_pct)});
    if (clipping) {
      t.rows.back().push_back(fmt::format("{:.0f}", r.clipped_pct.value_or(0.0)));
      t.csv_rows.back().push_back(csv_number(r.clipped_pct.value_or(0.0)));
    }
    t.csv_rows.back().push_back(measure_command(*r.data, r.options));
  }
  for (const MethodRow& r : rows)
    t.notes.push_back("`" + measure_command(*r.data, r.options) + "`");
  return t;
}

}  // namespace

Options report_way_options(double threshold, bool median, Vertices vertices,
                           Configuration configuration) {
  return {"--iso",           level_text(threshold),
          "--prefilter",     median ? "median-2d" : "none",
          "--vertices",      vertices_option(vertices),
          "--ambiguity",     ambiguity_option(configuration),
          "--blur-sigma-um", "none"};
}

MeasuredReportTable measure_report_table(const ReportTable& table, const DataSet& data) {
  MeasuredReportTable m{&table, &data, {}, {}};
  for (Configuration c : {Configuration::LargerVolume, Configuration::SmallerVolume}) {
    for (Vertices v : {Vertices::Exact, Vertices::Midpoint}) {
      const Options options = report_way_options(table.threshold, table.median, v, c);
      const nlohmann::json report = measure_report(data, options);
      m.ours[static_cast<int>(c)][static_cast<int>(v)] = read_object_or_throw(
          report["objects"], data.truth.front(), measure_command(data, options));
    }
  }
  m.command = fmt::format(
      "pinhole measure {} --iso {} --prefilter {} --vertices exact|midpoint --ambiguity "
      "larger-volume|smaller-volume --blur-sigma-um none",
      data.stack.string(), level_text(table.threshold), table.median ? "median-2d" : "none");
  return m;
}

Table layout_report_table(const MeasuredReportTable& m) {
  const ReportTable& r = *m.report;
  Table t;
  t.id = fmt::format("table-{}", r.number);
  t.title = fmt::format("Table {}: Threshold = {:g}{} ({} data set)", r.number, r.threshold,
                        r.median ? "" : ", with no median operator", r.bright ? "bright" : "dim");
  t.header = {"",
              "",
              "exact intersection: 1998",
              "exact intersection: pinhole",
              "middle point: 1998",
              "middle point: pinhole"};
  t.csv_header = {"table",
                  "data_set",
                  "threshold",
                  "median",
                  "configuration",
                  "vertices",
                  "report_volume_um3",
                  "report_volume_error_pct",
                  "report_area_um2",
                  "report_area_error_pct",
                  "volume_um3",
                  "volume_error_pct",
                  "area_um2",
                  "area_error_pct"};
  for (Configuration c : {Configuration::LargerVolume, Configuration::SmallerVolume}) {
    const char* name = c == Configuration::LargerVolume ? "using larger vol. config."
                                                        : "using smaller vol. config.";
    std::vector<std::string> volume{name, "volume in um3 (error in %)"};
    std::vector<std::string> area{"", "surface area in um2 (error in %)"};
    for (Vertices v : {Vertices::Exact, Vertices::Midpoint}) {
      const ReportCell& rc = r.cell(c, v);
      const Reading& ours = m.ours[static_cast<int>(c)][static_cast<int>(v)];
      volume.push_back(value_and_error(rc.volume_um3, rc.volume_error_pct));
      volume.push_back(value_and_error(ours.volume_um3, ours.volume_error_pct));
      area.push_back(value_and_error(rc.area_um2, rc.area_error_pct));
      area.push_back(value_and_error(ours.area_um2, ours.area_error_pct));
      t.csv_rows.push_back({std::to_string(r.number), m.data->spec.name, csv_number(r.threshold),
                            r.median ? "1" : "0", ambiguity_option(c), vertices_option(v),
                            csv_number(rc.volume_um3), csv_number(rc.volume_error_pct),
                            csv_number(rc.area_um2), csv_number(rc.area_error_pct),
                            csv_number(ours.volume_um3), csv_number(ours.volume_error_pct),
                            csv_number(ours.area_um2), csv_number(ours.area_error_pct)});
    }
    t.rows.push_back(volume);
    t.rows.push_back(area);
  }
  t.notes = {"pinhole: " + truth_note(*m.data), "`" + m.command + "`"};
  return t;
}

std::vector<MethodRow> measure_other_methods(const DataSet& bright, const DataSet& dim) {
  std::vector<MethodRow> rows;
  for (const auto& [data, level] :
       {std::pair<const DataSet*, double>{&bright, 245.0}, {&dim, 150.0}}) {
    rows.push_back(
        measure_row(*data, "dividing cubes, smallest cube 1/16 voxel",
                    {"--method", "dividing-cubes", "--iso", level_text(level), "--levels", "4"}));
    rows.push_back(measure_row(
        *data, "ellipse fit (cumulative space, union), 3x3 median",
        {"--method", "ellipse-fit", "--iso", level_text(level), "--local-operator", "median:3"}));
  }
  return rows;
}

Table layout_other_methods(const std::vector<MethodRow>& rows) {
  return layout_rows("other-methods", "The report's other methods on the data of Tables 2 and 4",
                     rows);
}

MethodRow measure_default_pipeline(const DataSet& data) {
  const auto& s = data.psf_sigma_um;
  MethodRow row = measure_row(data, "default: auto iso, gaussian-3d, blur corrected",
                              {"--iso", "auto", "--prefilter", "gaussian-3d", "--blur-sigma-um",
                               fmt::format("{:.6g},{:.6g},{:.6g}", s[0], s[1], s[2])});
  row.clipped_pct = clipped_share_pct(data, row.reading.iso);
  return row;
}

Table layout_default_pipeline(const std::vector<MethodRow>& rows) {
  return layout_rows(
      "default-pipeline",
      "pinhole's default pipeline on the same data (the simulator's PSF for the blur correction)",
      rows);
}

}  // namespace pinhole::reproduce
