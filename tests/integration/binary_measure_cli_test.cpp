// `pinhole measure --method binary-crofton | binary-faces` on mask TIFFs:
// the numbers of a voxelised ball against its analytic area, and the
// refusals (a stack that is not a mask, options that apply to marching cubes).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "run_command.hpp"
#include "temp_file.hpp"

using nlohmann::json;
using pinhole::test::run_command;
using ::testing::HasSubstr;

namespace {

const std::string kPinhole = PINHOLE_BIN;
constexpr double kDx = 0.1946, kDz = 0.2622, kRadius = 2.5;
const std::string kVoxel = " --voxel-um 0.1946,0.1946,0.2622";

// A plain multi-page TIFF, one page per plane (no voxel size in it).
template <typename Pixel>
void write_stack(const std::filesystem::path& path, int w, int h,
                 const std::vector<std::vector<Pixel>>& planes) {
  TIFF* tif = TIFFOpen(path.c_str(), "w");
  if (!tif) throw std::runtime_error("cannot create " + path.string());
  for (const auto& plane : planes) {
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, w);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, h);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 8 * sizeof(Pixel));
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, h);
    TIFFWriteEncodedStrip(tif, 0, const_cast<Pixel*>(plane.data()), plane.size() * sizeof(Pixel));
    TIFFWriteDirectory(tif);
  }
  TIFFClose(tif);
}

// A ball of kRadius um, a voxel `in` when its centre is inside.
template <typename Pixel>
std::vector<std::vector<Pixel>> ball(int w, int h, int d, Pixel in) {
  std::vector<std::vector<Pixel>> planes(d, std::vector<Pixel>(std::size_t(w) * h, 0));
  const double cx = 16.3 * kDx, cy = 15.8 * kDx, cz = 12.4 * kDz;
  for (int z = 0; z < d; ++z)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double r2 =
            std::pow(x * kDx - cx, 2) + std::pow(y * kDx - cy, 2) + std::pow(z * kDz - cz, 2);
        if (r2 < kRadius * kRadius) planes[z][std::size_t(y) * w + x] = in;
      }
  return planes;
}

class BinaryMeasureCli : public ::testing::Test {
 protected:
  void SetUp() override {
    mask_ = dir_.path() / "mask.tif";
    write_stack(mask_, 32, 32, ball<std::uint8_t>(32, 32, 25, 255));
  }
  json measure(const std::string& options) {
    const auto r =
        run_command(kPinhole + " measure --json" + kVoxel + " " + options + " " + mask_.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }
  pinhole::test::TempDir dir_;
  std::filesystem::path mask_;
};

double area_error(const json& report) {
  return report["objects"][0]["area_um2"].get<double>() /
             (4 * std::numbers::pi * kRadius * kRadius) -
         1;
}

TEST_F(BinaryMeasureCli, CroftonWithinAPercentFacesAndMarchingCubesHigh) {
  const json crofton = measure("--method binary-crofton");
  ASSERT_EQ(crofton["objects"].size(), 1u);
  EXPECT_EQ(crofton["method"], "binary-crofton");
  EXPECT_EQ(crofton["schema"], "pinhole.binary-measure/1");
  EXPECT_LT(std::abs(area_error(crofton)), 0.01);
  const double volume = 4.0 / 3 * std::numbers::pi * std::pow(kRadius, 3);
  EXPECT_NEAR(crofton["objects"][0]["volume_um3"].get<double>() / volume, 1, 0.01);
  EXPECT_GT(area_error(measure("--method binary-faces")), 0.4);
  EXPECT_GT(area_error(measure("--iso 127.5 --prefilter none")),
            0.05);  // marching cubes on the mask
  // A 16-bit 0 / 1 mask is the same mask.
  write_stack(mask_, 32, 32, ball<std::uint16_t>(32, 32, 25, 1));
  EXPECT_EQ(measure("--method binary-crofton")["objects"], crofton["objects"]);
}

TEST_F(BinaryMeasureCli, TextTableListsTheObject) {
  const auto r =
      run_command(kPinhole + " measure --method binary-crofton" + kVoxel + " " + mask_.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("binary-crofton"));
  EXPECT_THAT(r.out, HasSubstr("area_um2"));
}

TEST_F(BinaryMeasureCli, RefusesAStackThatIsNotAMaskUnlessGivenALevel) {
  auto planes = ball<std::uint8_t>(32, 32, 25, 255);
  planes[12][16 * 32 + 16] = 128;  // a third value, inside the ball
  write_stack(mask_, 32, 32, planes);
  const auto r =
      run_command(kPinhole + " measure --method binary-crofton" + kVoxel + " " + mask_.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.err, HasSubstr("not a binary mask: plane 12 has value 128 at x 16, y 16"));
  EXPECT_THAT(r.err, HasSubstr("--iso"));
  EXPECT_EQ(measure("--method binary-crofton --iso 100")["objects"].size(), 1u);
  // Two values, neither 0: everything would be in.
  for (auto& p : planes)
    for (auto& v : p) v = v ? 2 : 1;
  write_stack(mask_, 32, 32, planes);
  EXPECT_EQ(run_command(kPinhole + " measure --method binary-faces" + kVoxel + " " + mask_.string())
                .exit_code,
            2);
}

TEST_F(BinaryMeasureCli, RefusesMarchingCubesOptions) {
  for (const char* options :
       {"--mesh out.ply", "--prefilter median-2d", "--iso 1,2", "--blur-sigma-um 0.1,0.1,0.3"}) {
    const auto r = run_command(kPinhole + " measure --method binary-crofton " + options + kVoxel +
                               " " + mask_.string());
    EXPECT_EQ(r.exit_code, 2) << options;
    EXPECT_THAT(r.err, HasSubstr("pinhole measure:")) << options;
  }
}

}  // namespace
