// Stacks written by OmeTiffWriter opened by tifffile and ImageJ, and stacks
// written by tifffile and ImageJ opened by StackReader. The real programs run
// as subprocesses: /usr/bin/python3 (Debian's python3-tifffile, not whatever
// python3 is first on PATH) and ImageJ 1.x headless through IJInfo.java.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "run_command.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition {
namespace {

using drivers::PixelFormat;
using json = nlohmann::json;
using pinhole::test::run_command;
using pinhole::test::TempDir;
using testing::HasSubstr;

const std::string kPython = "/usr/bin/python3";
const std::string kReaders = PINHOLE_READERS_DIR;
const std::string kImageJJar = "/usr/share/java/ij.jar";

std::string quote(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

bool have_tifffile() {
  return std::filesystem::exists(kPython) && run_command(kPython + " -c 'import tifffile, numpy'").exit_code == 0;
}

bool have_imagej() {
  return std::filesystem::exists(kImageJJar) && run_command("javac -version").exit_code == 0 &&
         run_command("java -version").exit_code == 0;
}

#define REQUIRE_TIFFFILE()                                                                          \
  if (!have_tifffile())                                                                             \
  GTEST_SKIP() << kPython << " with tifffile and numpy is missing (tools/install-deps.sh installs " \
               << "python3-tifffile and python3-numpy)"

#define REQUIRE_IMAGEJ()                                                                             \
  if (!have_imagej())                                                                                \
  GTEST_SKIP() << "ImageJ (" << kImageJJar << ") or a JDK is missing (tools/install-deps.sh installs " \
               << "imagej and openjdk-17-jdk-headless)"

struct Written {
  StackLayout layout;
  ClosedStack closed;
};

Written write_stack(const std::filesystem::path& path, PixelFormat format, int size_z, int size_c, int passes,
                    bool frame_sequential, OmeTiffWriterOptions options = {}, std::size_t keep = SIZE_MAX) {
  Written w{test::make_layout(40, 30, format, size_z, size_c), {}};
  OmeTiffWriter writer(path, w.layout, options);
  auto order = test::acquisition_order(size_z, size_c, passes, frame_sequential);
  if (keep < order.size()) order.resize(keep);
  for (const PlaneIndex& p : order) writer.write(test::make_frame(w.layout, p.z, p.c));
  w.closed = writer.close();
  return w;
}

json tifffile_inspect(const std::filesystem::path& file, const std::filesystem::path& raw) {
  const auto r = run_command(kPython + " " + quote(kReaders + "/tifffile_inspect.py") + " " + quote(file) + " " + quote(raw));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? json::parse(r.out) : json::object();
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Series 0 as tifffile returns it (Z, C, Y, X; C dropped when 1), as bytes.
std::vector<std::uint8_t> expected_series(const StackLayout& L, int first_z, int size_z) {
  std::vector<std::uint8_t> out;
  for (int z = first_z; z < first_z + size_z; ++z)
    for (int c = 0; c < L.size_c; ++c) {
      const auto f = test::make_frame(L, z, c);
      out.insert(out.end(), f.pixels.begin(), f.pixels.end());
    }
  return out;
}

// ---------------------------------------------------------------- (a) tifffile reads ours

struct OurCase {
  const char* name;
  PixelFormat format;
  int size_c;
  int passes;
  bool frame_sequential;
  TiffCompression compression;
  BigTiffMode bigtiff;
  // Auto writes BigTIFF above this planned size: lowered, a small stack goes the way of one over 4 GiB.
  std::uint64_t classic_limit_bytes;
};

class TifffileReadsOurs : public testing::TestWithParam<OurCase> {};

TEST_P(TifffileReadsOurs, ShapeMetadataAndPixels) {
  REQUIRE_TIFFFILE();
  const OurCase& k = GetParam();
  TempDir dir;
  const auto path = dir.path() / "ours.ome.tif";
  const int size_z = 14;
  OmeTiffWriterOptions options{k.compression, k.bigtiff, "pinhole-test"};
  options.classic_limit_bytes = k.classic_limit_bytes;
  const Written w = write_stack(path, k.format, size_z, k.size_c, k.passes, k.frame_sequential, options);
  const json t = tifffile_inspect(path, dir.path() / "series0.raw");
  ASSERT_FALSE(t.empty());

  EXPECT_TRUE(t["is_ome"].get<bool>());
  const bool bigtiff = k.bigtiff == BigTiffMode::Always || k.classic_limit_bytes < kClassicTiffLimitBytes;
  EXPECT_EQ(w.closed.bigtiff, bigtiff);
  EXPECT_EQ(t["is_bigtiff"].get<bool>(), bigtiff);
  ASSERT_EQ(t["series"].size(), 1u);
  const json shape = k.size_c == 1 ? json{size_z, 30, 40} : json{size_z, k.size_c, 30, 40};
  EXPECT_EQ(t["series"][0]["shape"], shape);
  EXPECT_EQ(t["series"][0]["axes"], k.size_c == 1 ? "ZYX" : "ZCYX");
  EXPECT_EQ(t["series"][0]["dtype"], k.format == PixelFormat::Mono16 ? "uint16" : "uint8");

  const json& px = t["pixels"];
  EXPECT_EQ(px["SizeX"], 40);
  EXPECT_EQ(px["SizeY"], 30);
  EXPECT_EQ(px["SizeZ"], size_z);
  EXPECT_EQ(px["SizeC"], k.size_c);
  EXPECT_EQ(px["SizeT"], 1);
  EXPECT_DOUBLE_EQ(px["PhysicalSizeX"].get<double>(), 0.1946);
  EXPECT_DOUBLE_EQ(px["PhysicalSizeY"].get<double>(), 0.1946);
  EXPECT_DOUBLE_EQ(px["PhysicalSizeZ"].get<double>(), 0.25);
  for (const char* unit : {"PhysicalSizeXUnit", "PhysicalSizeYUnit", "PhysicalSizeZUnit"}) EXPECT_EQ(px[unit], "µm");

  ASSERT_EQ(t["channels"].size(), static_cast<std::size_t>(k.size_c));
  for (int c = 0; c < k.size_c; ++c) {
    const json& ch = t["channels"][static_cast<std::size_t>(c)];
    const StackChannel& want = w.layout.channels[static_cast<std::size_t>(c)];
    EXPECT_EQ(ch["Name"], want.name);
    EXPECT_EQ(ch["Fluor"], want.fluor);
    EXPECT_DOUBLE_EQ(ch["ExcitationWavelength"].get<double>(), *want.excitation_nm);
    EXPECT_DOUBLE_EQ(ch["EmissionWavelength"].get<double>(), *want.emission_nm);
    EXPECT_EQ(ch["ExcitationWavelengthUnit"], "nm");
  }

  // Plane elements in z order, each at its stage read-back, z strictly increasing per channel.
  const json& planes = t["planes"];
  ASSERT_EQ(planes.size(), static_cast<std::size_t>(size_z * k.size_c));
  std::vector<double> last(static_cast<std::size_t>(k.size_c), -1e9);
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const int z = planes[i]["TheZ"], c = planes[i]["TheC"];
    EXPECT_EQ(z, static_cast<int>(i) / k.size_c);
    EXPECT_EQ(c, static_cast<int>(i) % k.size_c);
    EXPECT_EQ(planes[i]["PositionZUnit"], "µm");
    const double position = planes[i]["PositionZ"].get<double>();
    EXPECT_DOUBLE_EQ(position, test::make_frame(w.layout, z, c).meta.z_readback_um);
    EXPECT_GT(position, last[static_cast<std::size_t>(c)]);
    last[static_cast<std::size_t>(c)] = position;
  }

  EXPECT_EQ(read_bytes(dir.path() / "series0.raw"), expected_series(w.layout, 0, size_z)) << "pixel values";
}

INSTANTIATE_TEST_SUITE_P(
    Readers, TifffileReadsOurs,
    testing::Values(OurCase{"u8_one_channel", PixelFormat::Mono8, 1, 1, true, TiffCompression::None, BigTiffMode::Auto,
                            kClassicTiffLimitBytes},
                    OurCase{"u16_dual_pass_frame_sequential", PixelFormat::Mono16, 2, 2, true, TiffCompression::None,
                            BigTiffMode::Auto, kClassicTiffLimitBytes},
                    OurCase{"u16_dual_pass_stack_sequential_deflate", PixelFormat::Mono16, 2, 2, false,
                            TiffCompression::Deflate, BigTiffMode::Auto, kClassicTiffLimitBytes},
                    OurCase{"u8_three_passes_bigtiff", PixelFormat::Mono8, 2, 3, true, TiffCompression::None,
                            BigTiffMode::Always, kClassicTiffLimitBytes},
                    // Auto, with the planned size over the (lowered) limit: BigTIFF by size.
                    OurCase{"u16_dual_pass_bigtiff_by_size", PixelFormat::Mono16, 2, 2, true, TiffCompression::None,
                            BigTiffMode::Auto, 4096}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(TifffileReadsOurIncomplete, MainSeriesIsTheCompleteRunAndTheRestIsKept) {
  REQUIRE_TIFFFILE();
  TempDir dir;
  const auto path = dir.path() / "cancelled.ome.tif";
  // Dual pass over 14 positions, 2 channels, frame-sequential; cancelled after
  // pass 1 (7 positions) and 3 positions of pass 2 (grid 1, 3, 5).
  const Written w = write_stack(path, PixelFormat::Mono16, 14, 2, 2, true, {}, (7 + 3) * 2);
  ASSERT_EQ(w.closed.size_z, 7);  // grid 0..6 complete
  const json t = tifffile_inspect(path, dir.path() / "series0.raw");
  ASSERT_FALSE(t.empty());
  EXPECT_TRUE(t["is_ome"].get<bool>());
  ASSERT_EQ(t["series"].size(), 3u) << t.dump();
  EXPECT_EQ(t["series"][0]["shape"], (json{7, 2, 30, 40}));
  EXPECT_EQ(t["series"][1]["shape"], (json{3, 30, 40})) << "channel 0 at grid 8, 10, 12";
  EXPECT_EQ(t["series"][2]["shape"], (json{3, 30, 40}));
  EXPECT_EQ(t["pixels"]["SizeZ"], 7);
  EXPECT_EQ(read_bytes(dir.path() / "series0.raw"), expected_series(w.layout, 0, 7));
}

// ---------------------------------------------------------------- (b) ImageJ reads ours

class ImageJ : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!have_imagej()) return;
    classes_ = new TempDir;
    const auto r = run_command("javac -cp " + kImageJJar + " -d " + quote(classes_->path()) + " " +
                               quote(kReaders + "/IJInfo.java"));
    compile_error_ = r.exit_code == 0 ? "" : "javac IJInfo.java failed: " + r.err;
  }
  static void TearDownTestSuite() {
    delete classes_;
    classes_ = nullptr;
  }
  void SetUp() override {
    REQUIRE_IMAGEJ();
    ASSERT_EQ(compile_error_, "");
  }

  static std::string ij_info(const std::filesystem::path& file, const std::string& extra = "") {
    const auto r = run_command("java -Djava.awt.headless=true -cp " + kImageJJar + ":" + quote(classes_->path()) +
                               " IJInfo " + quote(file) + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  }

  static inline TempDir* classes_ = nullptr;
  static inline std::string compile_error_;
};

TEST_F(ImageJ, SeesDimensionsPixelSizeAndZOrder) {
  TempDir dir;
  for (const auto& [size_c, passes] : {std::pair{1, 2}, std::pair{2, 2}, std::pair{2, 1}}) {
    SCOPED_TRACE(testing::Message() << size_c << " channel(s), " << passes << " pass(es)");
    const auto path = dir.path() / ("ours" + std::to_string(size_c) + std::to_string(passes) + ".ome.tif");
    const Written w = write_stack(path, PixelFormat::Mono16, 10, size_c, passes, true);
    const std::string out = ij_info(path);
    // ImageJ's own reader ignores OME-XML: one stack of SizeZ x SizeC images, in IFD order.
    EXPECT_THAT(out, HasSubstr("dims w=40 h=30 c=1 slices=" + std::to_string(10 * size_c) + " frames=1 bitDepth=16"));
    EXPECT_THAT(out, HasSubstr("calibration pw=0.1946 ph=0.1946 pd=1 unit=\u00B5m"));
    std::string first = "first_pixels";
    for (int z = 0; z < 10; ++z)
      for (int c = 0; c < size_c; ++c) {
        first += ' ';
        first += std::to_string(test::pattern(0, 0, z, c, PixelFormat::Mono16));
      }
    EXPECT_THAT(out, HasSubstr(first + "\n")) << "planes in z order, channels interleaved";
  }
}

TEST_F(ImageJ, StackSavedByImageJReadsBack) {
  TempDir dir;
  const auto ours = dir.path() / "ours.ome.tif";
  const auto saved = dir.path() / "saved_by_imagej.tif";
  const Written w = write_stack(ours, PixelFormat::Mono16, 6, 1, 2, true);
  ij_info(ours, " --save-as " + quote(saved));
  ASSERT_TRUE(std::filesystem::exists(saved));

  StackReader r(saved);
  EXPECT_EQ(r.info().kind, StackKind::ImageJ);
  EXPECT_EQ(r.info().size_z, 6);
  EXPECT_EQ(r.info().size_c, 1);
  ASSERT_TRUE(r.info().voxel_um.x) << "ImageJ writes unit=\\u00B5m, which must be understood";
  EXPECT_NEAR(*r.info().voxel_um.x, 0.1946, 1e-6);
  for (int z = 0; z < 6; ++z) test::expect_pattern(r.read_plane(0, z), z, 0);
}

// ---------------------------------------------------------------- (c) StackReader reads tifffile's

struct TheirCase {
  const char* kind;
  StackKind expect_kind;
  int size_c;
  PixelFormat format;
  std::optional<double> x_um, z_um;
  std::vector<std::string> names;
};

class StackReaderReadsTifffile : public testing::TestWithParam<TheirCase> {};

TEST_P(StackReaderReadsTifffile, LayoutVoxelSizeAndPixels) {
  REQUIRE_TIFFFILE();
  const TheirCase& k = GetParam();
  TempDir dir;
  const auto path = dir.path() / (std::string(k.kind) + ".tif");
  const auto r = run_command(kPython + " " + quote(kReaders + "/tifffile_write.py") + " " + k.kind + " " + quote(path));
  ASSERT_EQ(r.exit_code, 0) << r.err;

  StackReader reader(path);
  const StackInfo& info = reader.info();
  EXPECT_EQ(info.kind, k.expect_kind);
  EXPECT_EQ(info.size_x, 24u);
  EXPECT_EQ(info.size_y, 20u);
  EXPECT_EQ(info.size_z, 5);
  EXPECT_EQ(info.size_c, k.size_c);
  EXPECT_EQ(info.format, k.format);
  EXPECT_EQ(info.voxel_um.x.has_value(), k.x_um.has_value());
  if (k.x_um && info.voxel_um.x) { EXPECT_NEAR(*info.voxel_um.x, *k.x_um, 1e-6); }
  if (k.x_um && info.voxel_um.y) { EXPECT_NEAR(*info.voxel_um.y, *k.x_um, 1e-6); }
  EXPECT_EQ(info.voxel_um.z.has_value(), k.z_um.has_value());
  if (k.z_um && info.voxel_um.z) { EXPECT_NEAR(*info.voxel_um.z, *k.z_um, 1e-9); }
  if (!k.names.empty()) { EXPECT_EQ(info.channel_names, k.names); }
  for (int c = 0; c < info.size_c; ++c)
    for (int z = 0; z < info.size_z; ++z) test::expect_pattern(reader.read_plane(c, z), z, c);
}

const std::vector<std::string> kNames{"green", "red"};

INSTANTIATE_TEST_SUITE_P(
    Readers, StackReaderReadsTifffile,
    testing::Values(TheirCase{"ome16", StackKind::Ome, 2, PixelFormat::Mono16, 0.2, 0.5, kNames},
                    TheirCase{"ome8_tiled_zlib", StackKind::Ome, 2, PixelFormat::Mono8, 0.2, 0.5, kNames},
                    TheirCase{"ome16_nm_bigendian", StackKind::Ome, 2, PixelFormat::Mono16, 0.2, 0.5, kNames},
                    TheirCase{"ome16_bigtiff", StackKind::Ome, 2, PixelFormat::Mono16, 0.2, 0.5, kNames},
                    TheirCase{"imagej16", StackKind::ImageJ, 2, PixelFormat::Mono16, 0.2, 0.5, {}},
                    TheirCase{"imagej8_escaped_micron", StackKind::ImageJ, 2, PixelFormat::Mono8, 0.2, 0.5, {}},
                    TheirCase{"plain8", StackKind::Plain, 1, PixelFormat::Mono8, std::nullopt, std::nullopt, {}},
                    TheirCase{"shaped16_zcyx", StackKind::Plain, 2, PixelFormat::Mono16, std::nullopt, std::nullopt, {}},
                    TheirCase{"plain16_cm", StackKind::Plain, 1, PixelFormat::Mono16, 0.2, std::nullopt, {}}),
    [](const auto& info) { return std::string(info.param.kind); });

TEST(StackReaderRejectsTifffile, FloatRgbAndUnlabelledDimensions) {
  REQUIRE_TIFFFILE();
  TempDir dir;
  const std::pair<const char*, const char*> cases[] = {
      {"float32", "32-bit floating-point samples are not supported"},
      {"rgb", "3 samples per pixel"},
      {"shaped8_no_axes", "has a dimension that is neither z nor channel"}};
  for (const auto& [kind, message] : cases) {
    const auto path = dir.path() / (std::string(kind) + ".tif");
    const auto r = run_command(kPython + " " + quote(kReaders + "/tifffile_write.py") + " " + kind + " " + quote(path));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_THAT([&] { StackReader s(path); },
                testing::ThrowsMessage<TiffError>(testing::AllOf(HasSubstr(path.string()), HasSubstr(message))));
  }
}

}  // namespace
}  // namespace pinhole::acquisition
