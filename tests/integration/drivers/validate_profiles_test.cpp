// `pinhole validate` of profiles naming real hardware (aravis, v4l2,
// thorlabs-apt): every key of their sections is read as the driver reads it,
// with file:line:column in each error, and no device is opened.
#include <algorithm>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "run_command.hpp"
#include "temp_file.hpp"

using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kSource = PINHOLE_SOURCE_DIR;
const std::string kPinhole = PINHOLE_BIN;

const std::string kHeader =
    "name: rig\n"
    "pixel_um: 0.2\n"
    "simulation:\n"
    "  seed: 1\n"
    "  realtime: false\n"
    "  dyes: " + kSource + "/config/dyes.yaml\n"
    "  specimen: " + kSource + "/config/specimens/bead.yaml\n"
    "  objective: {na: 1.4, immersion_index: 1.518, sample_index: 1.518, coverslip_z_um: 0}\n"
    "  pinhole_au: 1.0\n"
    "  pixel_um: 0.2\n"
    "  field_px: [64, 48]\n"
    "  faults: []\n"
    "light_path:\n"
    "  driver: sim\n"
    "  name: lasers\n"
    "  laser_lines_nm: [488, 561]\n";
const std::string kSimStage = "stage:\n  driver: sim\n  name: focus\n  travel_um: [-100, 100]\n";
const std::string kApt = "stage:\n  driver: thorlabs-apt\n  name: focus\n  travel_um: [0, 12000]\n";
const std::string kAptCounts = kApt + "  counts_per_um: 34.304\n";
const std::string kAravis = "detector:\n  driver: aravis\n  name: camera\n";
const std::string kV4l2 = "detector:\n  driver: v4l2\n  name: camera\n";

// One bad entry: the rest of the profile, then the section under test ending in
// the entry, whose last line is where the error must point.
struct Case {
  std::string other;     // the other device section
  std::string section;   // the section under test, without its last line
  std::string last;      // the last line: the bad key or value
  bool at_key;           // the error points at the key (else at the value)
  std::string expected;  // key path and message
};

std::string profile(const Case& c) { return kHeader + c.other + c.section + c.last + "\n"; }

// 1-based line and column of the key or value of the profile's last line.
std::pair<int, int> position(const Case& c) {
  const std::string text = profile(c);
  const int line = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  const auto indent = c.last.find_first_not_of(' ');
  const auto value = c.last.find(": ") + 2;
  return {line, static_cast<int>(c.at_key ? indent : value) + 1};
}

std::string validate(const pinhole::test::TempDir& dir, const std::string& text, int* exit_code = nullptr) {
  const auto file = dir.write("rig.yaml", text);
  const auto run = run_command(kPinhole + " validate " + file.string());
  if (exit_code) *exit_code = run.exit_code;
  return run.out + run.err;
}

void expect_error(const Case& c) {
  pinhole::test::TempDir dir;
  int exit_code = 0;
  const std::string out = validate(dir, profile(c), &exit_code);
  const auto [line, column] = position(c);
  EXPECT_EQ(exit_code, 2) << out;
  EXPECT_THAT(out, HasSubstr("rig.yaml:" + std::to_string(line) + ":" + std::to_string(column) + ": " + c.expected))
      << profile(c);
}

}  // namespace

TEST(ValidateRealProfiles, ShippedAndWellFormedProfilesAreValidWithoutOpeningDevices) {
  // Nothing is attached here: a check that opened the camera or the controller would fail.
  for (const char* name : {"aravis-apt", "aravis-sim-stage", "v4l2-sim-stage"}) {
    pinhole::test::TempDir dir;
    const auto run = run_command(kPinhole + " validate " + kSource + "/config/hardware/" + name + ".yaml");
    EXPECT_EQ(run.exit_code, 0) << name << ": " << run.out << run.err;
    EXPECT_THAT(run.out, HasSubstr("valid hardware profile")) << name;
  }
  pinhole::test::TempDir dir;
  int exit_code = -1;
  const std::string out =
      validate(dir, kHeader + kAptCounts + "  serial: \"83000001\"\n  channel: 2\n" + kV4l2 + "  device: /dev/video3\n",
               &exit_code);
  EXPECT_EQ(exit_code, 0) << out;
}

TEST(ValidateRealProfiles, ThorlabsAptStageKeys) {
  const std::vector<Case> cases = {
      {kAravis, kAptCounts, "  speed: 3", true, "stage.speed is not a known key"},
      {kAravis, kAptCounts, "  serial: \"\"", false, "stage.serial must be a non-empty USB serial number"},
      {kAravis, kAptCounts, "  serial: [1, 2]", false, "stage.serial must be a text value"},
      {kAravis, "stage:\n  driver: thorlabs-apt\n  travel_um: [0, 1]\n  counts_per_um: 1\n", "  name: {a: 1}", false, "stage.name must be a text value"},
      {kAravis, kAptCounts, "  channel: 5", false, "stage.channel must be between 1 and 4 (got 5)"},
      {kAravis, kAptCounts, "  channel: 1.5", false, "stage.channel must be an integer"},
      {kAravis, kApt, "  counts_per_um: -2", false, "stage.counts_per_um must be between"},
      {kAravis, kApt, "  counts_per_um: many", false, "stage.counts_per_um must be a number"},
      {kAravis, kAptCounts, "  home_on_open: yes", false,
       "stage.home_on_open must be true or false"},
      {kAravis, kAptCounts + "  timeouts_ms:\n", "    reply: 0", false,
       "stage.timeouts_ms.reply must be between 1 and 60000 (got 0)"},
      {kAravis, kAptCounts + "  timeouts_ms:\n", "    move: 2.5", false, "stage.timeouts_ms.move must be an integer"},
      {kAravis, kAptCounts + "  timeouts_ms:\n", "    hurry: 3", true, "stage.timeouts_ms.hurry is not a known key"},
      {kAravis, kAptCounts + "  usb:\n", "    id: 0403-faf0", false, "stage.usb.id must be VID:PID in hex"},
      {kAravis, kAptCounts + "  usb:\n", "    latency_timer_ms: 300", false,
       "stage.usb.latency_timer_ms must be between 1 and 255 (got 300)"},
      {kAravis, kAptCounts + "  usb:\n", "    purge_dwell_ms: fast", false, "stage.usb.purge_dwell_ms must be an integer"},
      {kAravis, kAptCounts + "  usb:\n", "    timeout_ms: 5", false, "stage.usb.timeout_ms must be between 10 and 60000"},
      {kAravis, kAptCounts + "  usb:\n", "    baud: 9600", true, "stage.usb.baud is not a known key"},
  };
  for (const Case& c : cases) expect_error(c);
}

TEST(ValidateRealProfiles, ThorlabsAptTravelAndRequiredKeys) {
  // travel_um is checked as a whole (its own position), counts_per_um is required.
  pinhole::test::TempDir dir;
  const std::string travel = kHeader + kAravis + kApt.substr(0, kApt.find("  travel_um")) +
                             "  counts_per_um: 34.304\n  travel_um: [10, 0]\n";
  EXPECT_THAT(validate(dir, travel), HasSubstr("stage.travel_um must be [min, max] with min < max"));
  const std::string far = kHeader + kAravis + kApt.substr(0, kApt.find("  travel_um")) +
                          "  counts_per_um: 34.304\n  travel_um: [0, 1.0e9]\n";
  EXPECT_THAT(validate(dir, far), HasSubstr("beyond the controller's 32-bit range"));
  EXPECT_THAT(validate(dir, kHeader + kAravis + kApt), HasSubstr("stage.counts_per_um is required"));
}

TEST(ValidateRealProfiles, AravisDetectorKeys) {
  const std::vector<Case> cases = {
      {kSimStage, kAravis, "  fps: 30", true, "detector.fps is not a known key"},
      {kSimStage, "detector:\n  driver: aravis\n", "  name: [a]", false, "detector.name must be a text value"},
      {kSimStage, kAravis + "  device:\n", "    name: x", true, "detector.device.name is not a known key"},
      {kSimStage, kAravis + "  device:\n", "    id: \"\"", false, "detector.device.id must not be empty"},
      {kSimStage, kAravis + "  device:\n", "    serial: [1]", false, "detector.device.serial must be a text value"},
      {kSimStage, kAravis, "  fake_interface: 1", false, "detector.fake_interface must be true or false"},
      {kSimStage, kAravis, "  buffers: 1", false, "detector.buffers must be between 2 and 1024 (got 1)"},
      {kSimStage, kAravis, "  buffers: 8.5", false, "detector.buffers must be an integer"},
      {kSimStage, kAravis, "  trigger: hardware", false, "detector.trigger must be one of plan, software, free-run"},
      {kSimStage, kAravis, "  frame_rate_hz: 0", false, "detector.frame_rate_hz must be between"},
      {kSimStage, kAravis + "  gv:\n", "    packet_size: 100", false,
       "detector.gv.packet_size must be between 576 and 16384 (got 100)"},
      {kSimStage, kAravis + "  gv:\n", "    packet_timeout_ms: 0", false,
       "detector.gv.packet_timeout_ms must be between 1 and 10000 (got 0)"},
      {kSimStage, kAravis + "  gv:\n", "    frame_retention_ms: 1.5", false,
       "detector.gv.frame_retention_ms must be an integer"},
      {kSimStage, kAravis + "  gv:\n", "    packet_resend: sometimes", false,
       "detector.gv.packet_resend must be true or false"},
      {kSimStage, kAravis + "  gv:\n", "    jumbo: true", true, "detector.gv.jumbo is not a known key"},
  };
  for (const Case& c : cases) expect_error(c);
  pinhole::test::TempDir dir;
  EXPECT_THAT(validate(dir, kHeader + kSimStage + kAravis + "  device: {id: a, serial: b}\n"),
              HasSubstr("detector.device must name exactly one of id, serial, address"));
}

TEST(ValidateRealProfiles, V4l2DetectorKeys) {
  const std::vector<Case> cases = {
      {kSimStage, kV4l2, "  fps: 30", true, "detector.fps is not a known key"},
      {kSimStage, "detector:\n  driver: v4l2\n", "  name: [a]", false, "detector.name must be a text value"},
      {kSimStage, kV4l2, "  device: video0", false, "detector.device must be an absolute path like /dev/video0"},
      {kSimStage, kV4l2, "  device: [/dev/video0]", false, "detector.device must be a text value"},
      {kSimStage, kV4l2, "  buffers: 64", false, "detector.buffers must be between 2 and 32 (got 64)"},
      {kSimStage, kV4l2, "  buffers: four", false, "detector.buffers must be an integer"},
  };
  for (const Case& c : cases) expect_error(c);
}

TEST(ValidateRealProfiles, SimulatedSectionsOfAMixedRigAreCheckedToo) {
  pinhole::test::TempDir dir;
  int exit_code = 0;
  const std::string text = kHeader + kAravis + "stage:\n  driver: sim\n  name: focus\n  speed: 3\n";
  const std::string out = validate(dir, text, &exit_code);
  EXPECT_EQ(exit_code, 2) << out;
  EXPECT_THAT(out, HasSubstr("stage.speed is not a known key"));
}

// The profile's objective, which the stack's OME Instrument names: every key is
// optional and checked, on rigs with real devices as on simulated ones.
TEST(ValidateRealProfiles, ObjectiveKeys) {
  const std::string rig = kSimStage + kAravis;
  const std::string objective = "objective:\n  model: \"CFI Plan Apo 60x\"\n";
  const std::vector<Case> cases = {
      {rig, objective, "  lens: 60x", true, "objective.lens is not a known key"},
      {rig, objective, "  immersion: honey", false,
       "objective.immersion must be one of oil, water, water-dipping, air, multi, glycerol, other, Oil, Water, "
       "WaterDipping, Air, Multi, Glycerol, Other (got 'honey')"},
      {rig, objective, "  correction: planapo", false, "objective.correction must be one of UV, PlanApo"},
      {rig, objective, "  magnification: 0", false, "objective.magnification must be between 0.1 and 1000 (got 0)"},
      {rig, objective, "  na: 1.2", false, "objective.na must equal simulation.objective.na (1.4) on a simulated rig"},
      // An all-simulated rig is checked by building it.
      {kSimStage + "detector:\n  driver: sim\n  name: pmt\n", objective, "  na: 2", false,
       "objective.na must be between 0.01 and 1.7 (got 2)"},
  };
  for (const Case& c : cases) expect_error(c);
  pinhole::test::TempDir dir;
  int exit_code = -1;
  const std::string out = validate(dir,
                                   kHeader + rig + "objective: {manufacturer: Nikon, serial: \"5\", magnification: 60, "
                                                   "na: 1.4, immersion: water-dipping, correction: Apo}\n",
                                   &exit_code);
  EXPECT_EQ(exit_code, 0) << out;
  // The OME model's own spelling is accepted too.
  const std::string ome = validate(dir, kHeader + rig + "objective: {immersion: WaterDipping}\n", &exit_code);
  EXPECT_EQ(exit_code, 0) << ome;
}
