// Disk space: a scan that cannot fit is refused before it starts (exit 2), and
// a disk that fills during the scan aborts it with every plane so far intact.
// Two ways to run out: RLIMIT_FSIZE (prlimit; any user, any machine: writes fail
// with EFBIG), and a real 4 MiB tmpfs in a private mount namespace (unshare;
// ENOSPC), skipped where namespaces are not permitted.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_command.hpp"
#include "scan_process.hpp"
#include "sim_fault_profile.hpp"

namespace pinhole::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

const std::string kPinhole = PINHOLE_BIN;

std::vector<std::vector<std::uint8_t>> reference_planes(const TempDir& dir, const fs::path& plan) {
  const CommandResult ref = run_command(kPinhole + " scan " + plan.string() + " -q --out " + (dir.path() / "ref").string());
  if (ref.exit_code != 0) throw std::runtime_error("reference scan failed: " + ref.err);
  return stack_planes(dir.path() / "ref" / (plan.stem().string() + ".ome.tif"));
}

TEST(DiskSpace, FileSizeLimitMidScanAbortsWithTheDataSoFarIntact) {
  TempDir dir;
  const auto plan = write_quick_plan(dir.path(), "fsize");
  const auto reference = reference_planes(dir, plan);
  const fs::path out = dir.path() / "out";
  // Room for 20 of the 38 planes of 16 KiB.
  const CommandResult r = run_command("prlimit --fsize=" + std::to_string(20 * 16384 + 8000) + " -- " + kPinhole +
                                      " scan " + plan.string() + " -q --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("disk full"));
  const json report = json::parse(read_text(out / "fsize.report.json"));
  EXPECT_EQ(report["scan"]["state"], "failed");
  EXPECT_EQ(report["scan"]["fault"]["kind"], "disk_full");
  EXPECT_EQ(report["scan"]["fault"]["device"], "stack-writer");
  const int written = report["scan"]["planes_written"];
  EXPECT_GE(written, 15);
  EXPECT_LE(written, 20);
  // Finished (the z-ordered copy fits under the limit) or left for recovery: either way the planes are whole.
  fs::path stack = out / "fsize.ome.tif";
  if (!fs::exists(stack)) {
    EXPECT_EQ(report["scan"]["stack_file"], "fsize.ome.tif.partial");
    const CommandResult rec = run_command(kPinhole + " recover " + (out / "fsize.ome.tif.partial").string());
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
  }
  const auto planes = stack_planes(stack);
  ASSERT_EQ(static_cast<int>(planes.size()), written);
  for (std::size_t z = 0; z < planes.size(); ++z) EXPECT_EQ(planes[z], reference[z]) << z;
}

// Runs `script` as root of a private mount namespace with a 4 MiB tmpfs at $T.
CommandResult in_small_tmpfs(const TempDir& dir, const std::string& script) {
  const fs::path mount = dir.path() / "tmpfs";
  fs::create_directories(mount);
  const fs::path file = dir.path() / "script.sh";
  std::ofstream(file) << "set -e\nmount -t tmpfs -o size=4m pinhole-test " << mount.string() << "\nT=" << mount.string()
                      << "\n" << script << "\n";
  return run_command("unshare -rm sh " + file.string());
}

bool namespaces_permitted() { return run_command("unshare -rm true").exit_code == 0; }

TEST(DiskSpace, ScanLargerThanTheFreeSpaceIsRefusedBeforeItStarts) {
  if (!namespaces_permitted()) GTEST_SKIP() << "unshare -rm not permitted here";
  TempDir dir;
  // 4 MiB free; 300 planes of 16 KiB need 4.7 MiB, twice that with the z-ordered copy.
  const auto plan = write_quick_plan(dir.path(), "big", kConfigDir + "/hardware/sim.yaml", 300);
  const CommandResult r =
      in_small_tmpfs(dir, "rc=0; " + kPinhole + " scan " + plan.string() + " -q --out $T/out || rc=$?; echo rc=$rc; ls $T/out");
  EXPECT_THAT(r.out, HasSubstr("rc=2"));
  EXPECT_THAT(r.err, HasSubstr("not enough free space for this scan: it needs 11.6 MiB"));
  EXPECT_THAT(r.err, HasSubstr("4.0 MiB are free"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("big.ome.tif")));  // nothing started, nothing written
}

TEST(DiskSpace, DaemonRefusesAScanItsStateDirCannotHoldWith409) {
  if (!namespaces_permitted()) GTEST_SKIP() << "unshare -rm not permitted here";
  TempDir dir;
  const fs::path plan = dir.path() / "big.yaml";
  std::ofstream(plan) << "name: big\nhardware: ../hardware/sim.yaml\n"
                      << "stack: {start_um: 0.0, step_um: 0.1, slices: 300}\n"
                      << "detector: {roi: {x: 192, y: 192, width: 128, height: 128}}\n"
                      << "channels:\n  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, pixel_dwell_us: 4.0}\n";
  const CommandResult r = in_small_tmpfs(
      dir, std::string(PINHOLED_BIN) + " --hardware " + kConfigDir + "/hardware/sim.yaml --listen 127.0.0.1:0" +
               " --state-dir $T/state --port-file $T/port > " + (dir.path() / "daemon.out").string() + " 2>&1 &\n" +
               "pid=$!\nwhile [ ! -s $T/port ]; do sleep 0.01; done\n"
               "curl -s -o " + (dir.path() / "body.json").string() + " -w 'http=%{http_code}\\n'" +
               " -H 'Content-Type: application/yaml' --data-binary @" + plan.string() +
               " http://127.0.0.1:$(cat $T/port)/api/v1/scans\n"
               "curl -s -o /dev/null -w 'health=%{http_code}\\n' http://127.0.0.1:$(cat $T/port)/api/v1/health\n"
               "kill $pid; wait $pid || true\n");
  EXPECT_THAT(r.out, HasSubstr("http=409")) << r.err << read_text(dir.path() / "daemon.out");
  EXPECT_THAT(r.out, HasSubstr("health=200"));  // refused, not broken
  const json body = json::parse(read_text(dir.path() / "body.json"));
  EXPECT_THAT(body.dump(), HasSubstr("not enough free space for this scan"));
}

TEST(DiskSpace, DiskFillingUpMidScanAbortsWithTheDataSoFarIntactAndRecoverable) {
  if (!namespaces_permitted()) GTEST_SKIP() << "unshare -rm not permitted here";
  TempDir dir;
  // Paced like the instrument (~70 ms a frame), so the disk fills while the scan runs.
  const auto profile = write_sim_profile_with_faults(dir.path() / "hw", "[]");
  std::string text = read_text(profile);
  text.replace(text.find("realtime: false"), 15, "realtime: true");
  std::ofstream(profile) << text;
  const auto plan = write_quick_plan(dir.path(), "full", profile.string(), 38);
  const auto reference = reference_planes(dir, plan);
  const fs::path keep = dir.path() / "kept";
  fs::create_directories(keep);
  // Another process fills the disk once the scan has written 10 planes (160 KiB).
  const CommandResult r = in_small_tmpfs(
      dir, kPinhole + " scan " + plan.string() + " -q --out $T/out > " + (keep / "scan.out").string() + " 2>&1 &\n" +
               "pid=$!\n"
               "while [ \"$(stat -c %s $T/out/full.ome.tif.partial 2>/dev/null || echo 0)\" -lt 163840 ]; do sleep 0.001; done\n"
               // Written until the disk is full: a fallocate of the free space
               // read a moment before fails outright when the scan writes in
               // between (under load), and the scan then completes.
               "dd if=/dev/zero of=$T/filler bs=64k 2>/dev/null || true\n"
               "set +e; wait $pid; echo rc=$?; set -e\n"
               "cp $T/out/* " + keep.string() + "/\n"
               "rm $T/filler\n" + kPinhole + " recover $T/out/full.ome.tif.partial > " + (keep / "recover.out").string() +
               " 2>&1 || true\n"
               "cp $T/out/full.ome.tif " + (keep / "recovered.ome.tif").string() + "\n");
  ASSERT_THAT(r.out, HasSubstr("rc=1")) << r.err << read_text(keep / "scan.out");
  EXPECT_THAT(read_text(keep / "scan.out"), HasSubstr("No space left on device"));
  const json report = json::parse(read_text(keep / "full.report.json"));  // written into its reserved blocks
  EXPECT_EQ(report["scan"]["fault"]["kind"], "disk_full");
  EXPECT_EQ(report["scan"]["stack_file"], "full.ome.tif.partial");  // no room for the z-ordered copy
  const int written = report["scan"]["planes_written"];
  EXPECT_GE(written, 10);
  const auto planes = stack_planes(keep / "recovered.ome.tif");
  EXPECT_EQ(static_cast<int>(planes.size()), written) << read_text(keep / "recover.out");
  for (std::size_t z = 0; z < planes.size(); ++z) EXPECT_EQ(planes[z], reference[z]) << z;
}


TEST(DiskSpace, NoRoomForTheZOrderedCopyIsDiskFullAndTheCliSaysHowToRecover) {
  if (!namespaces_permitted()) GTEST_SKIP() << "unshare -rm not permitted here";
  TempDir dir;
  const auto profile = write_sim_profile_with_faults(dir.path() / "hw", "[]");
  std::string text = read_text(profile);
  text.replace(text.find("realtime: false"), 15, "realtime: true");
  std::ofstream(profile) << text;
  const auto plan = write_quick_plan(dir.path(), "copy", profile.string(), 38);
  const auto reference = reference_planes(dir, plan);
  const fs::path keep = dir.path() / "kept";
  fs::create_directories(keep);
  // Once 30 of the 38 planes are in, the disk is filled to 200 kB short: room
  // for the last planes of the partial file, none for its z-ordered copy.
  const CommandResult r = in_small_tmpfs(
      dir, kPinhole + " scan " + plan.string() + " --out $T/out > " + (keep / "scan.out").string() + " 2>&1 &\n" +
               "pid=$!\n"
               "while [ \"$(stat -c %s $T/out/copy.ome.tif.partial 2>/dev/null || echo 0)\" -lt 491520 ]; do sleep 0.001; done\n"
               "fallocate -l $(( $(stat -f -c '%a * %S' $T) - 200000 )) $T/filler\n"
               "set +e; wait $pid; echo rc=$?; set -e\n"
               "cp $T/out/* " + keep.string() + "/\n"
               "rm $T/filler\n" + kPinhole + " recover $T/out/copy.ome.tif.partial > " + (keep / "recover.out").string() +
               " 2>&1 || true\n"
               "cp $T/out/copy.ome.tif " + (keep / "recovered.ome.tif").string() + "\n");
  const std::string said = read_text(keep / "scan.out");
  ASSERT_THAT(r.out, HasSubstr("rc=1")) << r.err << said;
  const json report = json::parse(read_text(keep / "copy.report.json"));
  EXPECT_EQ(report["scan"]["fault"]["kind"], "disk_full") << report["scan"].dump(1);
  EXPECT_THAT(report["scan"]["reason"].get<std::string>(), HasSubstr("No space left on device"));
  EXPECT_THAT(report["scan"]["reason"].get<std::string>(), HasSubstr("while the stack was put in z order"));
  EXPECT_EQ(report["scan"]["stack_file"], "copy.ome.tif.partial");
  EXPECT_EQ(report["scan"]["planes_written"], 38);
  // The CLI names the file the planes are in, and how to finish it.
  EXPECT_THAT(said, HasSubstr("copy.ome.tif.partial\n"));
  EXPECT_THAT(said, HasSubstr("pinhole recover "));
  EXPECT_EQ(stack_planes(keep / "recovered.ome.tif"), reference) << read_text(keep / "recover.out");
}

}  // namespace
}  // namespace pinhole::test
