// `pinhole measure` over many stacks (batch_measure.hpp): workers take the
// stacks in turn; the table is written in the inputs' order as each next stack
// is done, so a long batch's table grows while it runs.
#include "batch_measure.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "batch_table.hpp"
#include "commands.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"

namespace pinhole::cli {
namespace fs = std::filesystem;

namespace {

struct Outcome {
  std::string rows;   // the table's rows for the stack
  std::string error;  // why it was not measured; empty: measured
  std::vector<std::string> warnings;
};

Outcome measure_one(MeasureArgs args, const fs::path& stack, bool jsonl) {
  args.stack = stack.string();
  Outcome out;
  try {
    const MeasuredStack m = measure_stack(args);
    const std::string file = stack.string();
    out.rows = jsonl ? jsonl_rows(file, m.channel, m.report) : csv_rows(file, m.channel, m.report);
    if (m.report.contains("warnings"))
      for (const auto& w : m.report["warnings"])
        out.warnings.push_back(file + ": warning: " + w.get<std::string>());
  } catch (const BadInput& e) {
    out.error = e.what();
  } catch (const acquisition::TiffError& e) {
    out.error = e.what();
  } catch (const std::exception& e) {  // invalid_argument from the measurer, a failed read, memory
    out.error = stack.string() + ": " + e.what();
  }
  return out;
}

class ProgressBar {
 public:
  ProgressBar(bool shown, std::size_t total) : shown_(shown), total_(total) {}
  void draw(std::size_t done, std::size_t failed) {
    if (!shown_) return;
    constexpr int kWidth = 30;
    const int filled = total_ ? int(kWidth * done / total_) : kWidth;
    std::fprintf(stderr, "\r[%s%s] %zu/%zu stacks%s", std::string(std::size_t(filled), '#').c_str(),
                 std::string(std::size_t(kWidth - filled), ' ').c_str(), done, total_,
                 failed ? fmt::format(", {} failed", failed).c_str() : "");
    std::fflush(stderr);
    drawn_ = true;
  }
  // Before a line of its own on stderr: the bar's line cleared.
  void clear() {
    if (drawn_) std::fprintf(stderr, "\r\033[K");
    drawn_ = false;
  }

 private:
  bool shown_;
  std::size_t total_;
  bool drawn_ = false;
};

}  // namespace

void add_batch_options(CLI::App& cmd, BatchOptions& o) {
  cmd.add_option("--jobs", o.jobs, "several stacks: measure this many at once (default 1)")
      ->check(CLI::Range(1, 256));
  cmd.add_option("--table", o.table,
                 "several stacks: the table's format, csv or jsonl (one row per object per stack)")
      ->check(CLI::IsMember({"csv", "jsonl"}));
  cmd.add_option("--output", o.output,
                 "several stacks: write the table to this file (default: stdout)");
  cmd.add_flag("!--no-progress", o.progress, "several stacks: no progress bar on stderr");
}

bool is_batch(const MeasureArgs& args, const BatchOptions&, const CLI::App& cmd) {
  if (args.stacks.size() > 1) return true;
  for (const char* option : {"--jobs", "--table", "--output", "--no-progress"})
    if (cmd.count(option) > 0) return true;
  const std::vector<fs::path> one =
      args.stacks.empty() ? std::vector<fs::path>{} : stacks_of_input(args.stacks[0]);
  return one.size() != 1 || one[0].string() != args.stacks[0];
}

int measure_batch(const MeasureArgs& args, const BatchOptions& options) {
  if (args.json)
    throw BadInput("--json prints one stack's report; for several stacks use --table jsonl");
  if (!args.mesh.empty())
    throw BadInput("--mesh writes one stack's surface; it cannot be given with several stacks");
  if (args.method == "binary-crofton" || args.method == "binary-faces")
    throw BadInput("--method " + args.method + " measures one stack at a time");

  std::vector<fs::path> stacks;
  std::vector<std::string> input_errors;
  for (const std::string& input : args.stacks) {
    std::vector<fs::path> found = stacks_of_input(input);
    if (found.empty()) {
      input_errors.push_back(input + ": " +
                             (fs::is_directory(input) ? "no .tif or .tiff files in the directory"
                                                      : "no file matches the pattern"));
    }
    stacks.insert(stacks.end(), found.begin(), found.end());
  }

  std::FILE* table = stdout;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(nullptr, &std::fclose);
  if (!options.output.empty()) {
    file.reset(std::fopen(options.output.c_str(), "w"));
    if (!file) throw BadInput("--output " + options.output + ": cannot be written");
    table = file.get();
  }
  const bool jsonl = options.table == "jsonl";
  if (!jsonl) std::fputs(csv_header().c_str(), table);

  ProgressBar bar(options.progress && isatty(STDERR_FILENO), stacks.size());
  std::size_t failed = 0;
  for (const std::string& e : input_errors) {
    std::fprintf(stderr, "pinhole measure: %s\n", e.c_str());
    ++failed;
  }

  std::vector<std::optional<Outcome>> outcomes(stacks.size());
  std::mutex mutex;
  std::condition_variable ready;
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < stacks.size(); i = next++) {
      Outcome o = measure_one(args, stacks[i], jsonl);
      const std::lock_guard<std::mutex> lock(mutex);
      outcomes[i] = std::move(o);
      ready.notify_all();
    }
  };
  const int jobs = std::max(1, std::min<int>(options.jobs, int(stacks.size())));
  std::vector<std::thread> workers;
  for (int j = 0; j < jobs; ++j) workers.emplace_back(work);

  bar.draw(0, failed);
  for (std::size_t i = 0; i < stacks.size(); ++i) {
    Outcome o;
    {
      std::unique_lock<std::mutex> lock(mutex);
      ready.wait(lock, [&] { return outcomes[i].has_value(); });
      o = std::move(*outcomes[i]);
      outcomes[i].reset();
    }
    bar.clear();
    for (const std::string& w : o.warnings)
      std::fprintf(stderr, "pinhole measure: %s\n", w.c_str());
    if (!o.error.empty()) {
      std::fprintf(stderr, "pinhole measure: %s (skipped)\n", o.error.c_str());
      ++failed;
    }
    std::fputs(o.rows.c_str(), table);
    std::fflush(table);
    bar.draw(i + 1, failed);
  }
  for (std::thread& t : workers) t.join();
  bar.clear();
  const std::size_t total = stacks.size() + input_errors.size();
  if (failed > 0) {
    std::fprintf(stderr, "pinhole measure: %zu of %zu stacks measured, %zu failed\n",
                 total - failed, total, failed);
  }
  if (file && std::fclose(file.release()) != 0) {
    std::fprintf(stderr, "pinhole measure: --output %s: could not be written completely\n",
                 options.output.c_str());
    return kExitFailed;
  }
  return failed > 0 ? kExitFailed : kExitOk;
}

}  // namespace pinhole::cli
