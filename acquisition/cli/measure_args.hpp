#pragma once
// `pinhole measure`'s options, and what its methods (marching cubes,
// measure_command.cpp; dividing cubes, dividing_measure.cpp; ellipse fit,
// ellipse_fit_measure.cpp) share: the
// stack's channel and voxel, the levels, the output.

#include <CLI/CLI.hpp>
#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "bad_input.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/processing/object_measurement.hpp"
#include "pinhole/processing/slice.hpp"

namespace pinhole::cli {

// --method ellipse-fit's own options (ellipse_fit_measure.hpp).
struct EllipseFitOptions {
  std::string combine = "union";
  bool spline = false;
  int supersample = 2;
};

// What `pinhole measure` lists when neither the command line nor the stack says:
// the example plans' floor, so noise specks are counted, not listed.
inline constexpr double kDefaultMinObjectUm3 = 10.0;

struct MeasureArgs {
  std::string stack;
  std::vector<std::string> stacks;  // every STACK given (several: batch_measure.hpp); stack = the first
  std::string channel;  // name or index; empty = the first
  std::string method = "marching-cubes";
  std::string iso = "auto";
  std::string vertices = "exact";
  std::string ambiguity = "asymptotic";
  std::string voxel_um;                   // "X,Y,Z"
  std::string prefilter = "gaussian-3d";  // the library default
  std::string blur_sigma_um;              // "X,Y,Z" or empty
  std::string gaussian_sigma_um;          // "X,Y,Z" or empty = the measurer's default
  std::string local_operator;  // NAME[:SIZE] per slice before the measurer; empty = none
  std::string unmix;           // bleed-through matrix file; empty = none (corrected_planes.hpp)
  int bleach_passes = 0;       // > 0: bleach-normalise as this many interleaved passes
  EllipseFitOptions ellipse_fit;
  std::string min_cube;  // dividing cubes: the smallest cube in voxel edges, "0.0625" or "1/16"
  int levels = -1;       // dividing cubes: or as 1 / 2^levels; -1 = neither given
  double min_object_um3 = kDefaultMinObjectUm3;
  double axial_scale = 1.0;
  int auto_iso_stride = 1;
  int threads = 1;
  bool json = false;
  std::string mesh;             // output .ply / .stl; empty = none
  int mesh_object = -1;         // only this object's surface; -1 = all
  bool no_stack_settings = false;  // marching cubes: ignore the settings the stack recorded
  bool force = false;              // --mesh may write over an existing file
  std::set<std::string> given;  // the options on the command line, e.g. "--vertices"
};


// `pinhole measure`'s options into args, and which of them a parse gave
// (args.given): the command's own, and what pinhole reproduce measures with.
void add_measure_options(CLI::App& cmd, MeasureArgs& args);
void note_given_options(const CLI::App& cmd, MeasureArgs& args);

int channel_index(const acquisition::StackInfo& info, const std::string& wanted);
// "X,Y,Z" as three numbers; `option` names the flag in the message.
std::array<double, 3> parse_triple(const std::string& text, const std::string& option,
                                   bool allow_zero);
std::array<double, 3> voxel_size(const acquisition::StackInfo& info, const std::string& given);
// --iso: "auto" (empty), a number, or several numbers "L1,L2,..." (a threshold series).
std::vector<double> iso_levels(const std::string& text);
processing::SliceView plane_view(const drivers::Frame& plane);

// Every level's objects, the report's own level first.
nlohmann::json iso_series_json(const std::string& channel,
                               const processing::MeasurementResult& first,
                               const std::vector<processing::MeasurementResult>& others);
// One measurement of a saved stack, before it is printed.
struct MeasuredStack {
  acquisition::StackInfo info;
  std::array<double, 3> voxel{};
  std::string channel;
  nlohmann::json report;
  std::vector<std::string> notes;  // lines printed after the header (where the settings came from)
  std::string header;              // empty: the usual "stack ...: WxHxD, ..." line
};

// `pinhole measure`'s work without its printing, for --method marching-cubes,
// dividing-cubes and ellipse-fit (pinhole reproduce measures through it too).
// Throws BadInput, acquisition::TiffError or std::invalid_argument as the
// command reports them.
MeasuredStack measure_stack(const MeasureArgs& args);

// The report as JSON (--json) or as the header line and tables.
void print_report(const MeasureArgs& args, const MeasuredStack& measured);

// Refuses options that do not apply to the chosen --method (BadInput).
void check_method_options(const MeasureArgs& args);
MeasuredStack measure_with_dividing_cubes(const MeasureArgs& args);

}  // namespace pinhole::cli
