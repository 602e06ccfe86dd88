// Time-lapse scans through the pinhole binary: a small series' report, CSV
// and T-dimension stack (tifffile reads it as TZCYX) with the point stacks
// gone, and series killed midway, while joining and after it, whose complete
// points `pinhole recover` gives back.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "run_command.hpp"
#include "temp_file.hpp"
#include "time_lapse_plan.hpp"

namespace pinhole::test {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

json read_json(const std::filesystem::path& p) {
  return json::parse(read_text(p));
}

pid_t spawn_quiet(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!::freopen("/dev/null", "w", stdout) || !::freopen("/dev/null", "w", stderr)) ::_exit(126);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

int csv_rows(const std::filesystem::path& p) {
  std::ifstream in(p);
  int rows = -1;  // the header
  for (std::string line; std::getline(in, line);) ++rows;
  return rows;
}

TEST(TimeLapseCli, ASmallSeriesGivesTracksACsvAndOneStackWithTime) {
  TempDir dir;
  const auto plan = write_time_lapse_plan(dir.path(), "tl", 3);
  const auto out = dir.path() / "out";
  const auto r = run_command(kPinhole + " scan " + plan.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("point 3 of 3 at "));
  EXPECT_THAT(r.out, HasSubstr("time-lapse tl: completed, 3 of 3 points"));
  EXPECT_THAT(r.out, HasSubstr("max|err|%"));
  const json report = read_json(out / "tl.report.json");
  EXPECT_EQ(report["schema"], "pinhole.time-lapse/1");
  EXPECT_EQ(report["scan"]["state"], "completed");
  ASSERT_EQ(report["points"].size(), 3u);
  for (int p = 0; p < 3; ++p)
    EXPECT_NEAR(report["points"][p]["t_s"].get<double>(), 20.0 * p, 1e-6) << p;
  ASSERT_EQ(report["tracks"].size(), 1u);
  const json& track = report["tracks"][0];
  EXPECT_EQ(track["truth_object"], "chondrocyte-a-1");
  EXPECT_EQ(track["truth_objects_seen"], 1);
  ASSERT_EQ(track["points"].size(), 3u);
  for (const json& p : track["points"]) {
    ASSERT_TRUE(p.contains("volume_um3")) << p.dump();
    EXPECT_LT(std::abs(p["error_pct"]["volume"].get<double>()), 3.0) << p.dump();
    EXPECT_GT(p["sphericity"].get<double>(), 0.5);
  }
  EXPECT_EQ(csv_rows(out / "tl.tracks.csv"), 3);
  // The pixels are on disk once: the point stacks went once the joined one held them; the
  // point reports stay.
  EXPECT_EQ(report["scan"]["point_stacks"], "removed");
  for (int p = 1; p <= 3; ++p) {
    const auto point = out / "tl.points" / fmt::format("tl-t{:03d}", p);
    EXPECT_FALSE(std::filesystem::exists(point.string() + ".ome.tif")) << p;
    EXPECT_TRUE(std::filesystem::exists(point.string() + ".report.json")) << p;
  }
  const auto seen = run_command(kPython + " " + kSource +
                                "/tests/integration/time_lapse/read_time_lapse_with_tifffile.py " +
                                (out / "tl.ome.tif").string());
  ASSERT_EQ(seen.exit_code, 0) << seen.err;
  const json t = json::parse(seen.out);
  EXPECT_EQ(t["full_axes"], "TZCYX");
  EXPECT_EQ(t["full_shape"], json({3, kSlices, 1, kRoi, kRoi}));
  EXPECT_EQ(t["axes"], "TZYX");  // tifffile's squeezed view of one channel
  EXPECT_EQ(t["SizeT"], 3);
  EXPECT_EQ(t["DimensionOrder"], "XYCZT");
  EXPECT_FALSE(t["is_bigtiff"].get<bool>());
  const auto the_t = t["the_t"].get<std::vector<int>>();
  const auto delta_t = t["delta_t"].get<std::vector<double>>();
  ASSERT_EQ(the_t.size(), static_cast<std::size_t>(3 * kSlices));
  for (std::size_t i = 0; i < the_t.size(); ++i) {
    EXPECT_EQ(the_t[i], static_cast<int>(i) / kSlices);
    // Each plane's time since the series' start: its point's start plus its time in the stack.
    EXPECT_GE(delta_t[i], 20.0 * the_t[i]);
    EXPECT_LT(delta_t[i], 20.0 * the_t[i] + 20.0);
  }
  // Bleaching: each of the points before the challenge (at 45 s) is dimmer than the one before it.
  const auto means = t["point_means"].get<std::vector<double>>();
  ASSERT_EQ(means.size(), 3u);
  for (std::size_t p = 1; p < 3; ++p) EXPECT_LT(means[p], means[p - 1]);
}

TEST(TimeLapseCli, AKilledSeriesGivesBackEveryCompletePoint) {
  TempDir dir;
  const auto plan = write_time_lapse_plan(dir.path(), "kl", 30);
  const auto out = dir.path() / "out";
  const pid_t pid = spawn_quiet({kPinhole, "scan", "-q", plan.string(), "--out", out.string()});
  ASSERT_GT(pid, 0);
  // Killed once the series' report lists two points (the third is in flight or about to be).
  const auto report_path = out / "kl.report.json";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int done = 0;
  while (std::chrono::steady_clock::now() < deadline && done < 2) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    try {
      if (std::filesystem::exists(report_path))
        done = static_cast<int>(read_json(report_path)["points"].size());
    } catch (const json::exception&) {
    }
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_GE(done, 2);
  ASSERT_FALSE(std::filesystem::exists(out / "kl.ome.tif"));
  const auto before = read_json(report_path)["points"].size();
  ASSERT_LT(before, 30u) << "the series finished before it was killed";
  const auto r = run_command(kPinhole + " recover " + (out / "kl.points").string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr(fmt::format("recovered {} of 30 time points into ", before)));
  const json report = read_json(report_path);
  EXPECT_EQ(report["scan"]["state"], "interrupted");
  EXPECT_EQ(report["points"].size(), before);
  EXPECT_EQ(csv_rows(out / "kl.tracks.csv"), static_cast<int>(before));
  const auto seen = run_command(kPython + " " + kSource +
                                "/tests/integration/time_lapse/read_time_lapse_with_tifffile.py " +
                                (out / "kl.ome.tif").string());
  ASSERT_EQ(seen.exit_code, 0) << seen.err;
  const json t = json::parse(seen.out);
  EXPECT_EQ(t["full_shape"], json({static_cast<int>(before), kSlices, 1, kRoi, kRoi}));
  // A second recovery finds the same points.
  const auto again = run_command(kPinhole + " recover " + (out / "kl.points").string());
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr(fmt::format("recovered {} of 30", before)));
}

// A three-point series that dies (PINHOLE_CRASH_AT) at `crash` near its end;
// `pinhole recover` must give back all three points, in one joined stack, the
// point stacks gone and nothing partial left.
void expect_recovered_after_death_at(const std::string& crash) {
  TempDir dir;
  const auto plan = write_time_lapse_plan(dir.path(), "cr", 2);
  const auto out = dir.path() / "out";
  const auto died = run_command("PINHOLE_CRASH_AT=" + crash + " " + kPinhole + " scan -q " +
                                plan.string() + " --out " + out.string());
  ASSERT_NE(died.exit_code, 0) << "did not die at " << crash;
  EXPECT_EQ(read_json(out / "cr.report.json")["scan"]["state"], "running");
  const auto r = run_command(kPinhole + " recover " + (out / "cr.points").string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("recovered 2 of 2 time points into "));
  const json report = read_json(out / "cr.report.json");
  EXPECT_EQ(report["points"].size(), 2u);
  EXPECT_EQ(report["scan"]["point_stacks"], "removed");
  EXPECT_FALSE(std::filesystem::exists(out / "cr.ome.tif.partial"));
  for (int p = 1; p <= 2; ++p) {
    const auto point = out / "cr.points" / fmt::format("cr-t{:03d}", p);
    EXPECT_FALSE(std::filesystem::exists(point.string() + ".ome.tif")) << p;
    EXPECT_TRUE(std::filesystem::exists(point.string() + ".report.json")) << p;
  }
  const auto seen = run_command(kPython + " " + kSource +
                                "/tests/integration/time_lapse/read_time_lapse_with_tifffile.py " +
                                (out / "cr.ome.tif").string());
  ASSERT_EQ(seen.exit_code, 0) << seen.err;
  EXPECT_EQ(json::parse(seen.out)["full_shape"], json({2, kSlices, 1, kRoi, kRoi}));
  // Again: the joined stack is found whole and kept.
  const auto again = run_command(kPinhole + " recover " + (out / "cr.points").string());
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_THAT(again.out, HasSubstr("recovered 2 of 2"));
}

TEST(TimeLapseCli, KilledBeforeTheJoinIsInPlaceEveryPointComesBack) {
  expect_recovered_after_death_at("series-join-written");
}

TEST(TimeLapseCli, KilledAfterTheJoinWithPointStacksGoingEveryPointComesBack) {
  expect_recovered_after_death_at("point-stack-removed");
}

TEST(TimeLapseCli, KeepPointStacksKeepsThemBesideTheJoinedOne) {
  TempDir dir;
  const auto plan = write_time_lapse_plan(dir.path(), "kp", 2);
  const auto out = dir.path() / "out";
  const auto r = run_command(kPinhole + " scan -q --keep-point-stacks " + plan.string() +
                             " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(read_json(out / "kp.report.json")["scan"]["point_stacks"], "kept");
  EXPECT_TRUE(std::filesystem::exists(out / "kp.ome.tif"));
  for (int p = 1; p <= 2; ++p)
    EXPECT_TRUE(std::filesystem::exists(out / "kp.points" / fmt::format("kp-t{:03d}.ome.tif", p)));
}

// Each point's 0.5 MiB stack fits in a 4 MiB tmpfs, the eight of them and their joined stack
// do not: refused before the first point (exit code 2), as the daemon refuses it (409).
TEST(TimeLapseCli, ASeriesWhoseJoinWouldNotFitIsRefusedBeforeItStarts) {
  ASSERT_EQ(run_command("unshare -rm true").exit_code, 0) << "unshare -rm not permitted here";
  TempDir dir;
  const auto plan = write_time_lapse_plan(dir.path(), "fs", 8);
  const auto mount = dir.path() / "tmpfs";
  std::filesystem::create_directories(mount);
  std::ofstream(dir.path() / "script.sh")
      << "set -e\nmount -t tmpfs -o size=4m pinhole-test " << mount.string() << "\nrc=0; "
      << kPinhole << " scan -q " << plan.string() << " --out " << mount.string()
      << "/out || rc=$?; echo rc=$rc; ls -R " << mount.string() << "/out\n";
  const auto r = run_command("unshare -rm sh " + (dir.path() / "script.sh").string());
  EXPECT_THAT(r.out, HasSubstr("rc=2"));
  EXPECT_THAT(r.err, HasSubstr("not enough free space for this scan: it needs "));
  EXPECT_THAT(r.err, HasSubstr("every one of the 8 points' stacks and the joined stack beside"));
  EXPECT_THAT(r.out, Not(HasSubstr("fs-t001")));  // no point started
}

// The volume error of the track at each point.
std::vector<double> volume_errors(const json& report) {
  std::vector<double> errors;
  for (const json& p : report["tracks"].at(0)["points"])
    errors.push_back(p["error_pct"]["volume"].get<double>());
  return errors;
}

// The osmotic specimen bleaching 20 times faster (about 5 % a point), so a few
// points show what a series of forty does: a level fixed at the first point's
// sits ever higher on the fading edge, and the cell shrinks in the numbers; a
// level found anew in each point's stack keeps it where it is.
TEST(TimeLapseCli, AFadingDyeBiasesAFixedLevelButNotAPerPointOne) {
  TempDir dir;
  std::string specimen = read_text(kSource + "/config/specimens/chondrocytes-osmotic.yaml");
  const std::string rates = "bleaching: {CMFDA: 0.00005}";
  ASSERT_NE(specimen.find(rates), std::string::npos);
  specimen.replace(specimen.find(rates), rates.size(), "bleaching: {CMFDA: 0.001}");
  const auto fading = dir.write("fading.yaml", specimen);
  const auto run = [&](const std::string& name, const std::string& measure) {
    const auto plan = write_time_lapse_plan(dir.path(), name, 6, fading.string(), measure);
    const auto r = run_command(kPinhole + " scan -q " + plan.string() + " --out " +
                               (dir.path() / name).string());
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    return read_json(dir.path() / name / (name + ".report.json"));
  };
  const json per_point = run("per-point", kMeasureAuto);
  const double first_iso = per_point["points"][0]["iso"].get<double>();
  const json fixed =
      run("fixed", fmt::format("{{iso: {}, min_object_um3: 10, blur_correction: psf}}", first_iso));
  const auto auto_errors = volume_errors(per_point);
  const auto fixed_errors = volume_errors(fixed);
  ASSERT_EQ(auto_errors.size(), 6u);
  ASSERT_EQ(fixed_errors.size(), 6u);
  // The same level at the first point, the same number there.
  EXPECT_NEAR(fixed_errors[0], auto_errors[0], 0.05);
  for (double e : auto_errors) EXPECT_LT(std::abs(e), 1.5);
  EXPECT_LT(fixed_errors.back(), fixed_errors.front() - 3.0)
      << "a fixed level loses volume as the dye fades";
  const auto levels = [](const json& report) {
    std::string s;
    for (const json& p : report["points"]) s += fmt::format(" {:.1f}", p["iso"].get<double>());
    return s;
  };
  std::printf("per-point level:%s\n  volume error %%:", levels(per_point).c_str());
  for (double e : auto_errors) std::printf(" %+.2f", e);
  std::printf("\nfixed level %.1f\n  volume error %%:", first_iso);
  for (double e : fixed_errors) std::printf(" %+.2f", e);
  std::printf("\n");
}

TEST(TimeLapseCli, RecoverRefusesAFolderThatIsNoTimeLapse) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "x.points");
  const auto r = run_command(kPinhole + " recover " + (dir.path() / "x.points").string());
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace pinhole::test
