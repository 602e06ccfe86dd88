#include "reproduction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <deque>

#include "datasets.hpp"
#include "findings.hpp"
#include "plots.hpp"
#include "progress_line.hpp"
#include "report_tables.hpp"
#include "report_writer.hpp"
#include "reproduce_plan.hpp"
#include "studies.hpp"

namespace pinhole::reproduce {

namespace {

namespace fs = std::filesystem;

Table data_set_table(const std::vector<const DataSet*>& sets) {
  Table t;
  t.id = "data-sets";
  t.title = "The simulated data sets (CMFDA at 488 nm, 8 bits)";
  t.header = {"data set", "what",      "voxels",    "voxel um",
              "PMT V",    "truth um3", "truth um2", "PSF sigma um"};
  t.csv_header = {"data_set",       "description",      "width",          "height",
                  "slices",         "passes",           "pixel_um",       "step_um",
                  "gain_v",         "truth_volume_um3", "truth_area_um2", "psf_sigma_x_um",
                  "psf_sigma_y_um", "psf_sigma_z_um",   "stack",          "simulate_command"};
  for (const DataSet* d : sets) {
    const DataSetSpec& s = d->spec;
    const Truth& truth = d->truth.front();
    const auto& p = d->psf_sigma_um;
    const std::string truth_volume =
        d->truth.size() == 1 ? fmt::format("{:.2f}", truth.volume_um3) : "per object";
    const std::string truth_area =
        d->truth.size() == 1 ? fmt::format("{:.2f}", truth.area_um2) : "per object";
    t.rows.push_back({s.name, s.description,
                      fmt::format("{} x {} x {}{}", s.roi.width, s.roi.height, s.slices,
                                  s.passes > 1 ? fmt::format(" ({} passes)", s.passes) : ""),
                      fmt::format("{:.4g} x {:.4g} x {:.4g}", s.pixel_um, s.pixel_um, s.step_um),
                      fmt::format("{:g}", s.gain_v), truth_volume, truth_area,
                      fmt::format("{:.3f}, {:.3f}, {:.3f}", p[0], p[1], p[2])});
    t.csv_rows.push_back({s.name, s.description, std::to_string(s.roi.width),
                          std::to_string(s.roi.height), std::to_string(s.slices),
                          std::to_string(s.passes), csv_number(s.pixel_um), csv_number(s.step_um),
                          csv_number(s.gain_v), csv_number(truth.volume_um3),
                          csv_number(truth.area_um2), csv_number(p[0]), csv_number(p[1]),
                          csv_number(p[2]), d->stack.string(), d->simulate_command});
  }
  for (const DataSet* d : sets) t.notes.push_back("`" + d->simulate_command + "`");
  return t;
}

Table findings_table(const std::vector<Finding>& findings) {
  Table t;
  t.id = "findings";
  t.title = "The report's findings on pinhole's numbers";
  t.header = {"finding", "holds", "pinhole's figures"};
  t.csv_header = {"finding", "holds", "evidence"};
  for (const Finding& f : findings) {
    t.rows.push_back({f.statement, f.holds ? "yes" : "NO", f.evidence});
    t.csv_rows.push_back({f.statement, f.holds ? "1" : "0", f.evidence});
  }
  return t;
}

std::vector<Figure> figures(const fs::path& dir, const ThresholdSweep& sweep,
                            const Convergence& convergence, const DividingStudy& dividing,
                            const LiveStudy& live) {
  std::vector<Figure> out;
  out.push_back({dir / "error-vs-threshold.png",
                 {{"Volume error against threshold", "iso level (grey value, 8 bits)",
                   "volume error (%)", sweep.volume_error, false, std::nullopt, 0.0},
                  {"Area error against threshold", "iso level (grey value, 8 bits)",
                   "surface area error (%)", sweep.area_error, false, std::nullopt, 0.0}}});
  out.push_back({dir / "error-vs-voxel-size.png",
                 {{"Volume error against voxel size", "lateral voxel edge (µm; z step 1.347 ×)",
                   "volume error (%)", convergence.volume_error, false, std::nullopt, 0.0},
                  {"Area error against voxel size", "lateral voxel edge (µm; z step 1.347 ×)",
                   "surface area error (%)", convergence.area_error, false, std::nullopt, 0.0}}});
  out.push_back({dir / "dividing-cubes-area.png",
                 {{"Dividing cubes: area error", "smallest cube (voxel edges)",
                   "surface area error (%)", dividing.area_error, true, std::nullopt, 0.0},
                  {"Dividing cubes: volume error", "smallest cube (voxel edges)",
                   "volume error (%)", dividing.volume_error, true, std::nullopt, 0.0}}});
  out.push_back({dir / "live-scan-volume.png",
                 {{"Live dual-pass scan: volume as the slices arrive",
                   "frames acquired (2 passes of 70 slices)", "volume of the largest object (µm³)",
                   live.volume, false, std::nullopt, std::nullopt}}});
  return out;
}

}  // namespace

bool run_reproduction(const ReproduceOptions& o, std::FILE* out) {
  const Paths paths{o.out, o.config};
  set_marching_cubes_threads(o.threads);
  const ReproducePlan plan = make_plan(o.quick, paths);
  // The data sets, Tables 1-5, the other methods, the default pipeline, three studies, plots, files.
  const int steps = 4 + static_cast<int>(plan.voxel_sizes.size()) + 5 + 5 + 2;
  ProgressLine progress(steps);

  auto simulate = [&](const DataSetSpec& spec) {
    progress.step("simulating " + spec.name);
    return simulate_data_set(spec, paths, [&](const std::string& d) { progress.detail(d); });
  };
  const DataSet bright = simulate(plan.bright);
  const DataSet dim = simulate(plan.dim);
  const DataSet live = simulate(plan.live);
  std::deque<DataSet> voxel_sets;  // addresses stay put: rows point at their data set
  for (const DataSetSpec& s : plan.voxel_sizes) voxel_sets.push_back(simulate(s));
  const DataSet field = simulate(plan.orientations);

  std::vector<MeasuredReportTable> tables;
  for (const ReportTable& t : report_tables()) {
    progress.step(fmt::format("table {} of 5, measuring threshold {:g}{}", t.number, t.threshold,
                              t.median ? " with the median" : " without the median"));
    tables.push_back(measure_report_table(t, t.bright ? bright : dim));
  }
  progress.step("the report's other methods: dividing cubes, ellipse fit");
  const std::vector<MethodRow> others = measure_other_methods(bright, dim);
  progress.step("pinhole's default pipeline on the same data");
  const std::vector<MethodRow> defaults = {measure_default_pipeline(bright),
                                           measure_default_pipeline(dim),
                                           measure_default_pipeline(live)};
  progress.step("error against threshold: one threshold series per data set");
  const ThresholdSweep sweep = sweep_thresholds(bright, dim, plan.sweep_levels);
  progress.step("error against voxel size");
  const Convergence convergence =
      measure_convergence(std::vector<DataSet>(voxel_sets.begin(), voxel_sets.end()));
  progress.step("dividing cubes against orientation and cube size");
  const DividingStudy dividing =
      measure_dividing_cubes(field, plan.orientation_list, plan.dividing_levels);
  const LiveStudy live_volume = live_study(live);
  const std::vector<Finding> findings = check_findings(tables, sweep, dividing, defaults);

  progress.step("drawing the plots");
  std::vector<fs::path> images;
  for (const Figure& f : figures(o.out, sweep, convergence, dividing, live_volume)) {
    draw_figure(f);
    images.push_back(f.file.filename());
  }

  progress.step("writing report.md and the CSVs");
  std::vector<const DataSet*> sets = {&bright, &dim, &live};
  for (const DataSet& d : voxel_sets) sets.push_back(&d);
  sets.push_back(&field);
  const Table data_sets = data_set_table(sets);
  std::vector<Table> report_layouts;
  for (const auto& t : tables) report_layouts.push_back(layout_report_table(t));
  const Table other_table = layout_other_methods(others);
  const Table default_table = layout_default_pipeline(defaults);
  const Table found = findings_table(findings);

  std::vector<ReportSection> sections;
  sections.push_back(
      {"The data sets",
       {"Simulated on pinhole's confocal simulator (NA 1.4 oil, the report's 15 um bead, Poisson "
        "photons with PMT gain noise, 8-bit clipping). Each stack is in stacks/, the inputs that "
        "make "
        "it in inputs/; the command under the table makes it again."},
       {data_sets},
       {}});
  sections.push_back(
      {"Tables 1-5: the report's numbers beside pinhole's",
       {"Measured the report's way: a fixed threshold, the 3x3 median on every slice (but Table "
        "3), "
        "exact or midpoint vertices, larger- or smaller-volume configuration for ambiguous faces, "
        "no "
        "blur correction. Errors against each one's truth (the report's bead: 1767.15 um3, "
        "706.86 um2)."},
       report_layouts,
       {}});
  sections.push_back({"The report's other methods, and pinhole's default pipeline",
                      {},
                      {other_table, default_table},
                      {}});
  sections.push_back({"Error against threshold", {}, {sweep.table}, {images[0]}});
  sections.push_back({"Error against voxel size", {}, {convergence.table}, {images[1]}});
  sections.push_back(
      {"Dividing cubes: area against orientation and cube size",
       {fmt::format("One stack of {} ellipsoids of semi-axes {:g} x {:g} x {:g} um, each turned "
                    "differently.",
                    plan.orientation_list.size(), plan.ellipsoid_semi_axes_um[0],
                    plan.ellipsoid_semi_axes_um[1], plan.ellipsoid_semi_axes_um[2])},
       {dividing.table},
       {images[2]}});
  sections.push_back(
      {"Volume against slices in a live scan", {}, {live_volume.table}, {images[3]}});
  sections.push_back({"Findings", {}, {found}, {}});

  std::vector<const Table*> every = {&data_sets};
  for (const Table& t : report_layouts) every.push_back(&t);
  for (const Table* t : {&other_table, &default_table, &sweep.table, &convergence.table,
                         &dividing.table, &live_volume.table, &found})
    every.push_back(t);
  for (const Table* t : every) write_csv(o.out, *t);
  const double seconds = progress.elapsed_s();
  write_markdown(o.out / "report.md", "The 1998 report, reproduced on simulated data",
                 {fmt::format("Made by `pinhole reproduce --out {}{}` in {:.0f} s.", o.out.string(),
                              o.quick ? " --quick" : "", seconds)},
                 sections);

  for (const Table* t : every) {
    if (t == &live_volume.table) continue;  // the plot shows it; the CSV has every frame
    print_table(out, *t);
  }
  std::fprintf(out, "\nreport: %s\n", (o.out / "report.md").c_str());
  bool all_hold = true;
  for (const Finding& f : findings) all_hold &= f.holds;
  progress.finish(fmt::format(
      "done in {:.1f} s; {} of {} findings hold; {}", progress.elapsed_s(),
      std::count_if(findings.begin(), findings.end(), [](const Finding& f) { return f.holds; }),
      findings.size(), (o.out / "report.md").string()));
  return all_hold;
}

}  // namespace pinhole::reproduce
