#include "studies.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <map>
#include <stdexcept>

#include "report_1998.hpp"
#include "report_tables.hpp"

namespace pinhole::reproduce {

namespace {

std::string join_levels(const std::vector<double>& levels) {
  std::string text;
  for (double l : levels) text += (text.empty() ? "" : ",") + fmt::format("{:g}", l);
  return text;
}

std::string pct(double v) {
  return fmt::format("{:+.2f}", v);
}

// The report's exact-intersection, larger-volume cells of the tables of one data set and filter.
Series report_points(bool bright, bool median, const std::string& label, bool volume) {
  Series s{label, {}, {}, true};
  for (const ReportTable& t : report_tables()) {
    if (t.bright != bright || t.median != median) continue;
    const ReportCell& c = t.cell(Configuration::LargerVolume, Vertices::Exact);
    s.x.push_back(t.threshold);
    s.y.push_back(volume ? c.volume_error_pct : c.area_error_pct);
  }
  return s;
}

}  // namespace

ThresholdSweep sweep_thresholds(const DataSet& bright, const DataSet& dim,
                                const std::vector<double>& levels) {
  struct Curve {
    const DataSet* data;
    bool median;
    std::string label;
    double highest_level;
  };
  // The dim set's interior sits near 233: levels above 220 break it up into its noise.
  const std::vector<Curve> curves = {{&bright, true, "bright, median", 255},
                                     {&bright, false, "bright, no median", 255},
                                     {&dim, true, "dim, median", 220}};
  ThresholdSweep out;
  Table& t = out.table;
  t.id = "threshold-sweep";
  t.title =
      "Error against threshold (exact intersection, larger-volume configuration, no blur "
      "correction)";
  t.header = {"iso"};
  for (const Curve& c : curves) {
    t.header.push_back(c.label + ": volume err %");
    t.header.push_back(c.label + ": area err %");
  }
  t.csv_header = {"data_set",         "median",   "iso",           "volume_um3",
                  "volume_error_pct", "area_um2", "area_error_pct"};
  std::map<double, std::vector<std::string>> rows;
  for (double l : levels) rows[l] = std::vector<std::string>(1 + 2 * curves.size(), "-");
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const Curve& c = curves[i];
    std::vector<double> own;
    std::copy_if(levels.begin(), levels.end(), std::back_inserter(own),
                 [&](double l) { return l <= c.highest_level; });
    Options options =
        report_way_options(own.front(), c.median, Vertices::Exact, Configuration::LargerVolume);
    options[1] = join_levels(own);  // the whole series in one pass
    const nlohmann::json report = measure_report(*c.data, options);
    Series volume{c.label, {}, {}}, area{c.label, {}, {}};
    for (const auto& level : report["iso_series"]) {
      const double iso = level["iso"].get<double>();
      const auto r = read_object(level["objects"], c.data->truth.front());
      if (!r) continue;  // the level is above the bead's plateau
      volume.x.push_back(iso), volume.y.push_back(r->volume_error_pct);
      area.x.push_back(iso), area.y.push_back(r->area_error_pct);
      rows[iso][1 + 2 * i] = pct(r->volume_error_pct);
      rows[iso][2 + 2 * i] = pct(r->area_error_pct);
      t.csv_rows.push_back({c.data->spec.name, c.median ? "1" : "0", csv_number(iso),
                            csv_number(r->volume_um3), csv_number(r->volume_error_pct),
                            csv_number(r->area_um2), csv_number(r->area_error_pct)});
    }
    out.volume_error.push_back(volume);
    out.area_error.push_back(area);
    t.notes.push_back("`" + measure_command(*c.data, options) + "`");
  }
  for (auto& [iso, row] : rows) {
    row[0] = fmt::format("{:g}", iso);
    t.rows.push_back(row);
  }
  for (bool volume : {true, false}) {
    auto& series = volume ? out.volume_error : out.area_error;
    series.push_back(
        report_points(true, true, "1998 report: bright, median (Tables 1, 2)", volume));
    series.push_back(
        report_points(true, false, "1998 report: bright, no median (Table 3)", volume));
    series.push_back(report_points(false, true, "1998 report: dim, median (Tables 4, 5)", volume));
  }
  return out;
}

Convergence measure_convergence(const std::vector<DataSet>& voxel_sizes) {
  struct Method {
    std::string label;
    bool default_pipeline;
    const char* prefilter;
  };
  const std::vector<Method> methods = {
      {"no filter, half maximum, uncorrected", false, "none"},
      {"3x3 median, half maximum, uncorrected", false, "median-2d"},
      {"default pipeline (gaussian-3d, blur corrected)", true, ""}};
  Convergence out;
  Table& t = out.table;
  t.id = "convergence";
  t.title = "Error against voxel size (the bead, auto iso, exact intersection)";
  t.header = {"voxel um (x, y, z)"};
  for (const Method& m : methods) t.header.push_back(m.label + ": volume / area err %");
  t.csv_header = {"data_set",   "pixel_um",         "step_um",  "method",        "iso",
                  "volume_um3", "volume_error_pct", "area_um2", "area_error_pct"};
  for (const Method& m : methods) {
    out.volume_error.push_back({m.label, {}, {}});
    out.area_error.push_back({m.label, {}, {}});
  }
  for (const DataSet& d : voxel_sizes) {
    std::vector<std::string> row{
        fmt::format("{:.4g} x {:.4g} x {:.4g}", d.spec.pixel_um, d.spec.pixel_um, d.spec.step_um)};
    for (std::size_t i = 0; i < methods.size(); ++i) {
      const Method& m = methods[i];
      MethodRow r;
      if (m.default_pipeline) {
        r = measure_default_pipeline(d);
      } else {
        r.data = &d;
        r.options = {"--iso", "auto", "--prefilter", m.prefilter, "--blur-sigma-um", "none"};
        r.reading = read_object_or_throw(measure_report(d, r.options)["objects"], d.truth.front(),
                                         measure_command(d, r.options));
      }
      const Reading& g = r.reading;
      out.volume_error[i].x.push_back(d.spec.pixel_um),
          out.volume_error[i].y.push_back(g.volume_error_pct);
      out.area_error[i].x.push_back(d.spec.pixel_um),
          out.area_error[i].y.push_back(g.area_error_pct);
      row.push_back(pct(g.volume_error_pct) + " / " + pct(g.area_error_pct));
      t.csv_rows.push_back({d.spec.name, csv_number(d.spec.pixel_um), csv_number(d.spec.step_um),
                            m.label, csv_number(g.iso), csv_number(g.volume_um3),
                            csv_number(g.volume_error_pct), csv_number(g.area_um2),
                            csv_number(g.area_error_pct)});
      if (&d == &voxel_sizes.front()) t.notes.push_back("`" + measure_command(d, r.options) + "`");
    }
    t.rows.push_back(row);
  }
  t.notes.push_back("(the commands for the first voxel size; the others' stacks are beside it)");
  return out;
}

DividingStudy measure_dividing_cubes(const DataSet& field,
                                     const std::vector<Orientation>& orientations,
                                     const std::vector<int>& levels) {
  // The truth of each orientation's ellipsoid: the specimen names them NAME-1.
  std::vector<const Truth*> truth;
  for (const Orientation& o : orientations) {
    const Truth* found = nullptr;
    for (const Truth& t : field.truth) found = t.object == o.name + "-1" ? &t : found;
    if (!found)
      throw std::runtime_error(field.stack.string() + ": no truth for the ellipsoid " + o.name);
    truth.push_back(found);
  }
  DividingStudy out;
  Table& t = out.table;
  t.id = "dividing-cubes";
  t.title = "Dividing cubes: area error (%) against orientation and the smallest cube (auto iso)";
  t.header = {"orientation"};
  for (int l : levels) t.header.push_back(fmt::format("cube 1/{} voxel", 1 << l));
  t.header.push_back("volume err %, finest cube");
  t.header.push_back("marching cubes (default pipeline) area err %");
  t.csv_header = {"orientation",      "levels",   "min_cube_voxels", "volume_um3",
                  "volume_error_pct", "area_um2", "area_error_pct"};
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 0; i < orientations.size(); ++i) {
    rows.push_back({orientations[i].label});
    out.area_error.push_back({orientations[i].label, {}, {}});
    out.volume_error.push_back({orientations[i].label, {}, {}});
  }
  std::vector<double> finest_volume(orientations.size());
  for (int l : levels) {
    const Options options = {"--method", "dividing-cubes", "--iso",
                             "auto",     "--levels",       std::to_string(l)};
    const nlohmann::json objects = measure_report(field, options)["objects"];
    const double cube = 1.0 / (1 << l);
    for (std::size_t i = 0; i < orientations.size(); ++i) {
      const Reading r = read_object_or_throw(objects, *truth[i], measure_command(field, options));
      out.area_error[i].x.push_back(cube), out.area_error[i].y.push_back(r.area_error_pct);
      out.volume_error[i].x.push_back(cube), out.volume_error[i].y.push_back(r.volume_error_pct);
      rows[i].push_back(pct(r.area_error_pct));
      finest_volume[i] = r.volume_error_pct;
      t.csv_rows.push_back({orientations[i].name, std::to_string(l), csv_number(cube),
                            csv_number(r.volume_um3), csv_number(r.volume_error_pct),
                            csv_number(r.area_um2), csv_number(r.area_error_pct)});
    }
    if (l == levels.back())
      t.notes.push_back("`" + measure_command(field, options) + "` (and --levels 0, 1, ...)");
  }
  const MethodRow reference = measure_default_pipeline(field);
  const nlohmann::json objects = measure_report(field, reference.options)["objects"];
  for (std::size_t i = 0; i < orientations.size(); ++i) {
    const Reading r =
        read_object_or_throw(objects, *truth[i], measure_command(field, reference.options));
    rows[i].push_back(pct(finest_volume[i]));
    rows[i].push_back(pct(r.area_error_pct));
    t.csv_rows.push_back({orientations[i].name, "marching-cubes", "", csv_number(r.volume_um3),
                          csv_number(r.volume_error_pct), csv_number(r.area_um2),
                          csv_number(r.area_error_pct)});
  }
  t.rows = rows;
  t.notes.push_back("marching cubes: `" + measure_command(field, reference.options) + "`");
  return out;
}

LiveStudy live_study(const DataSet& live) {
  LiveStudy out;
  out.truth_um3 = live.truth.front().volume_um3;
  Series volume{"live volume, largest object", {}, {}};
  for (const LivePoint& p : live.live)
    volume.x.push_back(p.frames), volume.y.push_back(p.volume_um3);
  out.volume.push_back(volume);
  const double frames = live.live.empty() ? 0.0 : live.live.back().frames;
  out.volume.push_back({"truth", {0.0, frames}, {out.truth_um3, out.truth_um3}, false, true});
  if (live.coarse_volume_um3) {
    out.volume.push_back({"pass 1 alone, coarse grid (ready after frame 70)",
                          {frames / 2},
                          {*live.coarse_volume_um3},
                          true});
  }
  Table& t = out.table;
  t.id = "live-scan";
  t.title = "Volume against slices acquired, a live dual-pass scan (default pipeline)";
  t.header = {"frames acquired", "pass", "live volume um3", "% of truth"};
  t.csv_header = {"frames", "pass", "volume_um3", "coarse_ready"};
  for (const LivePoint& p : live.live) {
    t.csv_rows.push_back({std::to_string(p.frames), std::to_string(p.pass + 1),
                          csv_number(p.volume_um3), p.coarse_ready ? "1" : "0"});
    if (p.frames % 14 == 0)
      t.rows.push_back({std::to_string(p.frames), std::to_string(p.pass + 1),
                        fmt::format("{:.2f}", p.volume_um3),
                        fmt::format("{:.2f}", 100.0 * p.volume_um3 / out.truth_um3)});
  }
  if (live.coarse_volume_um3)
    t.notes.push_back(fmt::format(
        "pass 1 alone (the coarse grid, 70 slices): {:.2f} um3 ({:+.2f} %)",
        *live.coarse_volume_um3, 100.0 * (*live.coarse_volume_um3 / out.truth_um3 - 1)));
  if (live.live_final_volume_um3)
    t.notes.push_back(fmt::format("the scan's final result: {:.2f} um3 ({:+.2f} %)",
                                  *live.live_final_volume_um3,
                                  100.0 * (*live.live_final_volume_um3 / out.truth_um3 - 1)));
  t.notes.push_back("`pinhole scan " + live.plan.string() + "` (the same scan, measured live)");
  return out;
}

}  // namespace pinhole::reproduce
