// Recovery of a writer that died: the partial file cut at every point a crash
// can leave it (each byte of the tail of a plane, every IFD boundary) and
// damaged the way power loss can; recovery must return exactly the planes that
// were completely written, bit for bit, and never one that was not.
#include "pinhole/acquisition/storage/stack_recovery.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"
#include "storage_fixtures.hpp"
#include "temp_file.hpp"

namespace pinhole::acquisition::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A dual-pass, two-channel acquisition order: z 0,2,4.. then 1,3,5.., both channels at each z.
struct Written {
  StackLayout layout;
  std::vector<PlaneIndex> order;
  std::vector<std::string> file_after;  // the partial file's bytes after each write() returned
};

// bigtiff: the classic-TIFF limit lowered below this small stack's size, so the
// partial file is BigTIFF the way a stack over 4 GiB makes it.
Written write_planes(const fs::path& stack, TiffCompression compression, bool bigtiff = false) {
  Written w;
  w.layout = make_layout(24, 10, PixelFormat::Mono16, 6, 2);
  for (int pass = 0; pass < 2; ++pass)
    for (int z = pass; z < 6; z += 2)
      for (int c = 0; c < 2; ++c) w.order.push_back({z, c});
  OmeTiffWriterOptions options;
  options.compression = compression;
  if (bigtiff) options.classic_limit_bytes = 1024;
  OmeTiffWriter writer(stack, w.layout, options);
  EXPECT_EQ(writer.bigtiff(), bigtiff);
  for (const PlaneIndex& p : w.order) {
    writer.write(make_frame(w.layout, p.z, p.c));
    w.file_after.push_back(bytes_of(writer.partial_path()));
  }
  return w;  // destroyed without close(): as if the process had died
}

bool is_bigtiff_file(const std::string& bytes) { return bytes.size() > 4 && bytes[0] == 'I' && bytes[2] == 43; }

void expect_planes(const fs::path& stack, const Written& w, std::size_t complete) {
  StackReader reader(stack);
  const std::vector<PlaneIndex> kept(w.order.begin(), w.order.begin() + static_cast<std::ptrdiff_t>(complete));
  // Every plane of the main image is one that was written, with its exact pixels.
  const StackInfo& info = reader.info();
  int seen = 0;
  for (int c = 0; c < info.size_c; ++c) {
    for (int z = 0; z < info.size_z; ++z) {
      const drivers::Frame f = reader.read_plane(c, z);
      const PlaneIndex p{f.meta.grid_index, f.meta.channel_index};
      EXPECT_NE(std::find(kept.begin(), kept.end(), p), kept.end()) << "plane z=" << p.z << " c=" << p.c
                                                                     << " was never completely written";
      EXPECT_EQ(f.pixels, make_frame(w.layout, p.z, p.c).pixels) << "z=" << p.z << " c=" << p.c;
      ++seen;
    }
  }
  EXPECT_LE(seen, static_cast<int>(complete));
}

struct Cut {
  TiffCompression compression;
  bool bigtiff;
};

class CutEverywhere : public ::testing::TestWithParam<Cut> {};

TEST_P(CutEverywhere, RecoversExactlyThePlanesCompletelyWritten) {
  pinhole::test::TempDir dir;
  const Written w = write_planes(dir.path() / "full.ome.tif", GetParam().compression, GetParam().bigtiff);
  const std::string& all = w.file_after.back();
  ASSERT_EQ(is_bigtiff_file(all), GetParam().bigtiff);
  // Every cut inside the last bytes of each plane and its IFD, plus a stride through the rest.
  std::vector<std::size_t> cuts;
  for (std::size_t i = 0; i < w.file_after.size(); ++i) {
    const std::size_t end = w.file_after[i].size();
    for (std::size_t back = 0; back < 400 && back < end; back += 7) cuts.push_back(end - back);
    cuts.push_back(end + 1);
  }
  for (std::size_t at = 16; at < all.size(); at += 97) cuts.push_back(at);
  int recovered_runs = 0;
  for (const std::size_t cut : cuts) {
    if (cut > all.size()) continue;
    std::size_t complete = 0;
    while (complete < w.file_after.size() && w.file_after[complete].size() <= cut) ++complete;
    const fs::path partial = dir.path() / "cut.ome.tif.partial";
    const fs::path stack = dir.path() / "cut.ome.tif";
    fs::remove(stack);
    std::ofstream(partial, std::ios::binary | std::ios::trunc) << all.substr(0, cut);
    SCOPED_TRACE("cut at byte " + std::to_string(cut) + ", planes complete " + std::to_string(complete));
    if (complete == 0) {
      EXPECT_THROW(recover_partial_stack(partial), TiffError);
      continue;
    }
    const RecoveredStack r = recover_partial_stack(partial);
    ++recovered_runs;
    EXPECT_EQ(r.planes_recovered, static_cast<int>(complete));
    EXPECT_FALSE(fs::exists(partial));
    EXPECT_EQ(r.stack.in_stack.size() + r.stack.set_aside.size(), complete);
    EXPECT_EQ(r.stack.bigtiff, GetParam().bigtiff);
    EXPECT_EQ(StackReader(stack).info().bigtiff, GetParam().bigtiff);
    expect_planes(stack, w, complete);
    if (::testing::Test::HasFailure()) return;  // one cut's failures say enough
  }
  EXPECT_GT(recovered_runs, 100);
}

INSTANTIATE_TEST_SUITE_P(Storage, CutEverywhere,
                         ::testing::Values(Cut{TiffCompression::None, false}, Cut{TiffCompression::Deflate, false},
                                           Cut{TiffCompression::None, true}),
                         [](const auto& info) {
                           return std::string(info.param.compression == TiffCompression::None ? "uncompressed"
                                                                                              : "deflate") +
                                  (info.param.bigtiff ? "_bigtiff" : "");
                         });

TEST(StackRecovery, APlaneWhosePixelsNeverReachedTheDiskIsNotRecovered) {
  // Power loss: the IFD and its link made it to disk, the pixel blocks came back as zeros.
  pinhole::test::TempDir dir;
  const Written w = write_planes(dir.path() / "p.ome.tif", TiffCompression::None);
  std::string bytes = w.file_after[7];
  const std::size_t plane_bytes = 24 * 10 * 2;
  const std::size_t start = w.file_after[6].size();
  std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(start),
            bytes.begin() + static_cast<std::ptrdiff_t>(start + plane_bytes), '\0');
  const fs::path partial = dir.path() / "z.ome.tif.partial";
  std::ofstream(partial, std::ios::binary) << bytes;
  const RecoveredStack r = recover_partial_stack(partial);
  EXPECT_EQ(r.planes_recovered, 7);
  EXPECT_THAT(r.stopped_because, HasSubstr("do not match their CRC-32"));
  expect_planes(dir.path() / "z.ome.tif", w, 7);
}

TEST(StackRecovery, TheRecoveredStackSaysItWasInterruptedAndWhichPlanesExist) {
  pinhole::test::TempDir dir;
  const Written w = write_planes(dir.path() / "m.ome.tif", TiffCompression::None);
  const fs::path partial = dir.path() / "m.ome.tif.partial";
  std::ofstream(partial, std::ios::binary | std::ios::trunc) << w.file_after[8];  // z 0,2,4 + z 1 both channels
  const RecoveredStack r = recover_partial_stack(partial);
  EXPECT_FALSE(r.stack.complete);
  StackReader reader(r.stack.path);
  EXPECT_TRUE(reader.info().marked_incomplete);
  EXPECT_EQ(reader.info().kind, StackKind::Ome);
  EXPECT_EQ(reader.info().size_z, 3);  // grid 0..2 complete in both channels
  EXPECT_EQ(reader.info().size_c, 2);
  const std::string xml = bytes_of(r.stack.path);
  EXPECT_THAT(xml, HasSubstr("interrupted"));
  EXPECT_THAT(xml, HasSubstr("0:0,0:1,1:0,1:1,2:0,2:1,3:0,4:0,4:1"));  // recovered_planes, sorted z:c
}

TEST(StackRecovery, AWholeBigTiffPartialFileBecomesAWholeBigTiffStack) {
  pinhole::test::TempDir dir;
  const Written w = write_planes(dir.path() / "q.ome.tif", TiffCompression::None, true);
  const fs::path partial = dir.path() / "q.ome.tif.partial";
  std::ofstream(partial, std::ios::binary | std::ios::trunc) << w.file_after.back();
  const RecoveredStack r = recover_partial_stack(partial);
  EXPECT_TRUE(r.stack.complete);
  EXPECT_TRUE(r.stack.bigtiff);
  const StackInfo info = StackReader(r.stack.path).info();
  EXPECT_TRUE(info.bigtiff);
  EXPECT_EQ(info.size_z, 6);
  EXPECT_EQ(info.size_c, 2);
  EXPECT_DOUBLE_EQ(*info.voxel_um.x, 0.1946);
  EXPECT_DOUBLE_EQ(*info.voxel_um.z, 0.25);
  for (int c = 0; c < 2; ++c)
    for (int z = 0; z < 6; ++z) {
      EXPECT_EQ(StackReader(r.stack.path).read_plane(c, z).pixels, make_frame(w.layout, z, c).pixels);
      EXPECT_DOUBLE_EQ(*info.plane_position_z_um(c, z), make_frame(w.layout, z, c).meta.z_readback_um);
    }
}

TEST(StackRecovery, RefusesFilesItDidNotWriteAndLeavesThemAlone) {
  pinhole::test::TempDir dir;
  const fs::path junk = dir.write("junk.ome.tif.partial", "not a tiff at all");
  EXPECT_THROW(recover_partial_stack(junk), TiffError);
  EXPECT_TRUE(fs::exists(junk));
  EXPECT_THROW(recover_partial_stack(dir.write("plain.tif", "x")), std::invalid_argument);
}

TEST(StackRecovery, AFileAlreadyFinishedOnlyLosesItsLeftoverPartial) {
  pinhole::test::TempDir dir;
  const StackLayout L = make_layout(8, 4, PixelFormat::Mono8, 2, 1);
  {
    OmeTiffWriter writer(dir.path() / "d.ome.tif", L);
    writer.write(make_frame(L, 0, 0));
    writer.write(make_frame(L, 1, 0));
    const std::string partial = bytes_of(writer.partial_path());
    writer.close();
    // The crash came between the rename of the z-ordered copy and the removal of the partial file.
    std::ofstream(dir.path() / "d.ome.tif.partial", std::ios::binary) << partial;
  }
  const RecoveredStack r = recover_partial_stack(dir.path() / "d.ome.tif.partial");
  EXPECT_TRUE(r.was_finished);
  EXPECT_FALSE(fs::exists(dir.path() / "d.ome.tif.partial"));
  EXPECT_FALSE(StackReader(dir.path() / "d.ome.tif").info().marked_incomplete);
}

}  // namespace
}  // namespace pinhole::acquisition::test
