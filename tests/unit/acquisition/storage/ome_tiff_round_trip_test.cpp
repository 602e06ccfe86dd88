// OmeTiffWriter -> StackReader: what goes in, in acquisition order, comes out in z order.

#include <gtest/gtest.h>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition {
namespace {

using drivers::PixelFormat;
using test::acquisition_order;
using test::make_frame;
using test::make_layout;

struct Case {
  PixelFormat format;
  int size_c;
  int passes;
  bool frame_sequential;
  TiffCompression compression;
  BigTiffMode bigtiff;
};

std::string case_name(const testing::TestParamInfo<Case>& info) {
  const Case& k = info.param;
  std::string n = k.format == PixelFormat::Mono16 ? "u16" : "u8";
  n += "_c" + std::to_string(k.size_c) + "_passes" + std::to_string(k.passes);
  n += k.frame_sequential ? "_frameseq" : "_stackseq";
  n += k.compression == TiffCompression::None ? "" : k.compression == TiffCompression::Lzw ? "_lzw" : "_deflate";
  n += k.bigtiff == BigTiffMode::Always ? "_bigtiff" : "";
  return n;
}

class RoundTrip : public testing::TestWithParam<Case> {};

TEST_P(RoundTrip, ReaderSeesWrittenPlanesInZOrder) {
  const Case& k = GetParam();
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "stack.ome.tif";
  // 37 x 29: odd sizes, so rows and strips do not line up with anything.
  const StackLayout L = make_layout(37, 29, k.format, 12, k.size_c);
  OmeTiffWriter writer(path, L, {k.compression, k.bigtiff, "pinhole-test"});
  for (const PlaneIndex& p : acquisition_order(L.size_z, L.size_c, k.passes, k.frame_sequential))
    writer.write(make_frame(L, p.z, p.c));
  EXPECT_TRUE(std::filesystem::exists(writer.partial_path()));
  EXPECT_FALSE(std::filesystem::exists(path));

  const ClosedStack closed = writer.close();
  EXPECT_TRUE(closed.complete);
  EXPECT_EQ(closed.path, path);
  EXPECT_EQ(closed.size_z, 12);
  EXPECT_EQ(closed.size_c, k.size_c);
  EXPECT_EQ(closed.in_stack.size(), static_cast<std::size_t>(12 * k.size_c));
  EXPECT_TRUE(closed.set_aside.empty());
  EXPECT_TRUE(closed.missing.empty());
  EXPECT_EQ(closed.bigtiff, k.bigtiff == BigTiffMode::Always);
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(writer.partial_path()));

  StackReader reader(path);
  const StackInfo& info = reader.info();
  EXPECT_EQ(info.kind, StackKind::Ome);
  EXPECT_EQ(info.size_x, 37u);
  EXPECT_EQ(info.size_y, 29u);
  EXPECT_EQ(info.size_z, 12);
  EXPECT_EQ(info.size_c, k.size_c);
  EXPECT_EQ(info.format, k.format);
  EXPECT_EQ(info.bigtiff, k.bigtiff == BigTiffMode::Always);
  EXPECT_FALSE(info.marked_incomplete);
  ASSERT_TRUE(info.voxel_um.complete());
  EXPECT_DOUBLE_EQ(*info.voxel_um.x, 0.1946);
  EXPECT_DOUBLE_EQ(*info.voxel_um.y, 0.1946);
  EXPECT_DOUBLE_EQ(*info.voxel_um.z, 0.25);
  for (int c = 0; c < k.size_c; ++c) {
    EXPECT_EQ(info.channel_names[static_cast<std::size_t>(c)], L.channels[static_cast<std::size_t>(c)].name);
    for (int z = 0; z < L.size_z; ++z) {
      const drivers::Frame f = reader.read_plane(c, z);
      test::expect_pattern(f, z, c);
      const double readback = make_frame(L, z, c).meta.z_readback_um;
      ASSERT_TRUE(info.plane_position_z_um(c, z).has_value());
      EXPECT_DOUBLE_EQ(*info.plane_position_z_um(c, z), readback);
      EXPECT_DOUBLE_EQ(f.meta.z_readback_um, readback);
      EXPECT_EQ(f.meta.channel, L.channels[static_cast<std::size_t>(c)].name);
      EXPECT_EQ(f.meta.grid_index, z);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Storage, RoundTrip,
    testing::Values(Case{PixelFormat::Mono8, 1, 1, true, TiffCompression::None, BigTiffMode::Auto},
                    Case{PixelFormat::Mono16, 1, 1, true, TiffCompression::None, BigTiffMode::Auto},
                    Case{PixelFormat::Mono8, 2, 2, true, TiffCompression::None, BigTiffMode::Auto},
                    Case{PixelFormat::Mono16, 2, 2, true, TiffCompression::None, BigTiffMode::Auto},
                    Case{PixelFormat::Mono16, 2, 2, false, TiffCompression::None, BigTiffMode::Auto},
                    Case{PixelFormat::Mono8, 3, 3, false, TiffCompression::None, BigTiffMode::Auto},
                    Case{PixelFormat::Mono16, 2, 2, true, TiffCompression::Lzw, BigTiffMode::Auto},
                    Case{PixelFormat::Mono8, 2, 1, true, TiffCompression::Deflate, BigTiffMode::Auto},
                    Case{PixelFormat::Mono16, 2, 2, true, TiffCompression::None, BigTiffMode::Always}),
    case_name);

TEST(RoundTripIncomplete, CancelledInPassTwoKeepsTheCompleteRunAndSetsTheRestAside) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "cancelled.ome.tif";
  const StackLayout L = make_layout(16, 8, PixelFormat::Mono16, 10, 2);
  OmeTiffWriter writer(path, L);
  // Dual pass, frame-sequential: pass 1 = 0,2,4,6,8; pass 2 cancelled after grid 1 and 3.
  auto order = acquisition_order(L.size_z, L.size_c, 2, true);
  order.resize(10 + 4);
  for (const PlaneIndex& p : order) writer.write(make_frame(L, p.z, p.c));
  const ClosedStack closed = writer.close();

  EXPECT_FALSE(closed.complete);
  EXPECT_EQ(closed.first_grid_index, 0);
  EXPECT_EQ(closed.size_z, 5);  // grid 0..4 have both channels
  EXPECT_EQ(closed.size_c, 2);
  EXPECT_EQ(closed.set_aside, (std::vector<PlaneIndex>{{6, 0}, {6, 1}, {8, 0}, {8, 1}}));
  EXPECT_EQ(closed.missing, (std::vector<PlaneIndex>{{5, 0}, {5, 1}, {7, 0}, {7, 1}, {9, 0}, {9, 1}}));

  StackReader reader(path);
  const StackInfo& info = reader.info();
  EXPECT_TRUE(info.marked_incomplete);
  EXPECT_EQ(info.size_z, 5);
  EXPECT_EQ(info.size_c, 2);
  for (int c = 0; c < 2; ++c)
    for (int z = 0; z < 5; ++z) test::expect_pattern(reader.read_plane(c, z), z, c);
}

TEST(RoundTripIncomplete, RunNotStartingAtZeroIsRenumberedButKeepsItsPositions) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "down.ome.tif";
  const StackLayout L = make_layout(8, 8, PixelFormat::Mono8, 10, 1);
  OmeTiffWriter writer(path, L);
  for (int z = 9; z >= 6; --z) writer.write(make_frame(L, z, 0));  // a downward pass, cancelled
  const ClosedStack closed = writer.close();
  EXPECT_EQ(closed.first_grid_index, 6);
  EXPECT_EQ(closed.size_z, 4);

  StackReader reader(path);
  ASSERT_EQ(reader.info().size_z, 4);
  for (int z = 0; z < 4; ++z) {
    test::expect_pattern(reader.read_plane(0, z), z + 6, 0);
    EXPECT_DOUBLE_EQ(*reader.info().plane_position_z_um(0, z), make_frame(L, z + 6, 0).meta.z_readback_um);
  }
}

TEST(RoundTripIncomplete, StackSequentialCancelledInSecondChannel) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "stackseq.ome.tif";
  const StackLayout L = make_layout(8, 8, PixelFormat::Mono8, 6, 2);
  OmeTiffWriter writer(path, L);
  auto order = acquisition_order(L.size_z, L.size_c, 1, false);
  order.resize(6 + 2);  // channel 0 complete, channel 1 at grid 0 and 1
  for (const PlaneIndex& p : order) writer.write(make_frame(L, p.z, p.c));
  const ClosedStack closed = writer.close();
  EXPECT_EQ(closed.size_z, 2);
  EXPECT_EQ(closed.size_c, 2);
  EXPECT_EQ(closed.set_aside, (std::vector<PlaneIndex>{{2, 0}, {3, 0}, {4, 0}, {5, 0}}));
  StackReader reader(path);
  EXPECT_EQ(reader.info().size_z, 2);
  test::expect_pattern(reader.read_plane(1, 1), 1, 1);
}

TEST(RoundTripIncomplete, NoPositionWithEveryChannelFallsBackToOneChannel) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "onechannel.ome.tif";
  const StackLayout L = make_layout(8, 8, PixelFormat::Mono16, 6, 2);
  OmeTiffWriter writer(path, L);
  for (int z = 0; z < 3; ++z) writer.write(make_frame(L, z, 1));
  const ClosedStack closed = writer.close();
  EXPECT_EQ(closed.size_c, 1);
  EXPECT_EQ(closed.channels, std::vector<int>{1});
  StackReader reader(path);
  ASSERT_EQ(reader.info().size_c, 1);
  EXPECT_EQ(reader.info().channel_names[0], "red");
  EXPECT_EQ(reader.info().size_z, 3);
  test::expect_pattern(reader.read_plane(0, 2), 2, 1);
}

TEST(RoundTripIncomplete, NothingWrittenLeavesNoFile) {
  pinhole::test::TempDir dir;
  const auto path = dir.path() / "empty.ome.tif";
  OmeTiffWriter writer(path, make_layout(8, 8, PixelFormat::Mono8, 3, 1));
  const ClosedStack closed = writer.close();
  EXPECT_TRUE(closed.path.empty());
  EXPECT_EQ(closed.missing.size(), 3u);
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(writer.partial_path()));
}

}  // namespace
}  // namespace pinhole::acquisition
