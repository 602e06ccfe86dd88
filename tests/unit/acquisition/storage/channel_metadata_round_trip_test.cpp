// OmeTiffWriter -> StackReader for what a stack says of each channel beyond
// its pixels: the measurement settings recorded per channel and the optics,
// in a finished stack and in one recovered from a partial file.
#include <gtest/gtest.h>

#include <fstream>

#include "pinhole/acquisition/storage/ome_tiff_writer.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/stack_recovery.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition {
namespace {

using drivers::PixelFormat;
namespace fs = std::filesystem;

const KeyValues kRed = {
    {"iso", "auto"}, {"min_object_um3", "10"}, {"blur_sigma_um", "0.08,0.08,0.25"}};

StackLayout layout_with_settings() {
  StackLayout L = test::make_layout(16, 8, PixelFormat::Mono8, 3, 2);
  L.channels[1].measurement = kRed;  // green was not measured
  return L;
}

drivers::Frame frame_with_objective(const StackLayout& L, int z, int c) {
  drivers::Frame f = test::make_frame(L, z, c);
  f.meta.objective = drivers::FrameObjective{"", "63x", "", 63.0, 1.4, "Oil", "PlanApo"};
  return f;
}

void expect_channel_metadata(const StackInfo& info) {
  ASSERT_EQ(info.recorded_measurement.size(), 2u);
  EXPECT_EQ(info.recorded_measurement[0], std::nullopt);
  EXPECT_EQ(info.recorded_measurement[1], kRed);
  ASSERT_EQ(info.optics.size(), 2u);
  for (const ChannelOptics& o : info.optics) {
    EXPECT_EQ(o.lens_na, 1.4);
    EXPECT_EQ(o.magnification, 63.0);
    EXPECT_EQ(o.immersion, "Oil");
    EXPECT_EQ(o.refractive_index, std::nullopt);
  }
  EXPECT_EQ(info.optics[0].excitation_nm, 492.0);
  EXPECT_EQ(info.optics[0].emission_nm, 517.0);
  EXPECT_EQ(info.optics[1].emission_nm, 615.0);
}

TEST(ChannelMetadataRoundTrip, TheFinishedStackKeepsEachChannelsSettingsAndOptics) {
  pinhole::test::TempDir dir;
  const StackLayout L = layout_with_settings();
  OmeTiffWriter writer(dir.path() / "s.ome.tif", L);
  for (const PlaneIndex& p : test::acquisition_order(L.size_z, L.size_c, 1, true))
    writer.write(frame_with_objective(L, p.z, p.c));
  writer.close();
  StackReader reader(dir.path() / "s.ome.tif");
  expect_channel_metadata(reader.info());
}

TEST(ChannelMetadataRoundTrip, ARecoveredStackKeepsThemToo) {
  pinhole::test::TempDir dir;
  const StackLayout L = layout_with_settings();
  const fs::path stack = dir.path() / "r.ome.tif";
  {
    OmeTiffWriter writer(stack, L);
    for (const PlaneIndex& p : test::acquisition_order(L.size_z, L.size_c, 1, true))
      writer.write(frame_with_objective(L, p.z, p.c));
    // destroyed without close(): the partial file is what a crash leaves
  }
  const RecoveredStack r = recover_partial_stack(fs::path(stack) += ".partial");
  StackReader reader(r.stack.path);
  expect_channel_metadata(reader.info());
}

TEST(ChannelMetadataRoundTrip, WithoutSettingsOrObjectiveOnlyTheChannelsOwnOpticsAreThere) {
  pinhole::test::TempDir dir;
  const StackLayout L = test::make_layout(16, 8, PixelFormat::Mono8, 3, 1);
  OmeTiffWriter writer(dir.path() / "p.ome.tif", L);
  for (int z = 0; z < 3; ++z) writer.write(test::make_frame(L, z, 0));
  writer.close();
  StackReader reader(dir.path() / "p.ome.tif");
  ASSERT_EQ(reader.info().recorded_measurement.size(), 1u);
  EXPECT_EQ(reader.info().recorded_measurement[0], std::nullopt);
  EXPECT_EQ(reader.info().optics[0].lens_na, std::nullopt);
  EXPECT_EQ(reader.info().optics[0].emission_nm, 517.0);
}

}  // namespace
}  // namespace pinhole::acquisition
