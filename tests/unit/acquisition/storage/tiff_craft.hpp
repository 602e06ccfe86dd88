#pragma once
// Writes TIFFs the way other programs might (tiled, compressed, big-endian,
// RGB, float, odd descriptions) through libtiff, to feed StackReader.

#include <tiffio.h>

#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "storage_fixtures.hpp"

namespace pinhole::acquisition::test {

struct CraftPage {
  std::uint32_t width = 16;
  std::uint32_t height = 12;
  std::uint16_t bits = 8;
  std::uint16_t samples = 1;
  std::uint16_t sample_format = SAMPLEFORMAT_UINT;
  std::uint16_t photometric = PHOTOMETRIC_MINISBLACK;
  std::uint16_t compression = COMPRESSION_NONE;
  bool tiled = false;
  std::uint32_t tile = 16;
  std::uint32_t rows_per_strip = 5;
  std::optional<std::string> description;
  std::optional<float> resolution;  // pixels per resolution unit, x and y
  std::uint16_t resolution_unit = RESUNIT_NONE;
  int z = 0;  // the pattern this page carries
  int c = 0;
};

// mode: "w" (host order), "wb" (big-endian), "w8" (BigTIFF).
inline void craft_tiff(const std::filesystem::path& path, const std::vector<CraftPage>& pages, const char* mode = "w") {
  TIFF* tif = TIFFOpen(path.c_str(), mode);
  if (!tif) throw std::runtime_error("craft_tiff: cannot create " + path.string());
  for (const CraftPage& p : pages) {
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, p.width);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, p.height);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, p.bits);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, p.samples);
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, p.sample_format);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, p.photometric);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_COMPRESSION, p.compression);
    if (p.description) TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, p.description->c_str());
    if (p.resolution) {
      TIFFSetField(tif, TIFFTAG_XRESOLUTION, *p.resolution);
      TIFFSetField(tif, TIFFTAG_YRESOLUTION, *p.resolution);
      TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, p.resolution_unit);
    }
    const std::size_t bpp = p.bits / 8u * p.samples;
    std::vector<std::uint8_t> image(std::size_t{p.width} * p.height * bpp);
    const PixelFormat f = p.bits == 16 ? PixelFormat::Mono16 : PixelFormat::Mono8;
    for (std::uint32_t y = 0; y < p.height; ++y)
      for (std::uint32_t x = 0; x < p.width; ++x)
        for (std::uint16_t s = 0; s < p.samples; ++s) {
          const std::uint16_t v = pattern(x, y, p.z, p.c, f);
          std::uint8_t* at = image.data() + (std::size_t{y} * p.width + x) * bpp + s * (p.bits / 8u);
          if (p.bits == 8) *at = static_cast<std::uint8_t>(v);
          else if (p.bits == 16) std::memcpy(at, &v, 2);
          else if (p.bits == 32) {
            const float fv = v;
            std::memcpy(at, &fv, 4);
          }
        }
    if (p.tiled) {
      TIFFSetField(tif, TIFFTAG_TILEWIDTH, p.tile);
      TIFFSetField(tif, TIFFTAG_TILELENGTH, p.tile);
      std::vector<std::uint8_t> tile(std::size_t{p.tile} * p.tile * bpp, 0);
      for (std::uint32_t ty = 0; ty < p.height; ty += p.tile)
        for (std::uint32_t tx = 0; tx < p.width; tx += p.tile) {
          std::fill(tile.begin(), tile.end(), 0);
          for (std::uint32_t r = 0; r < p.tile && ty + r < p.height; ++r)
            for (std::uint32_t col = 0; col < p.tile && tx + col < p.width; ++col)
              std::memcpy(tile.data() + (std::size_t{r} * p.tile + col) * bpp,
                          image.data() + ((std::size_t{ty} + r) * p.width + tx + col) * bpp, bpp);
          TIFFWriteTile(tif, tile.data(), tx, ty, 0, 0);
        }
    } else {
      TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, p.rows_per_strip);
      for (std::uint32_t y = 0; y < p.height; ++y)
        TIFFWriteScanline(tif, image.data() + std::size_t{y} * p.width * bpp, y, 0);
    }
    TIFFWriteDirectory(tif);
  }
  TIFFClose(tif);
}

inline std::vector<CraftPage> craft_stack(int size_z, CraftPage page = {}) {
  std::vector<CraftPage> pages;
  for (int z = 0; z < size_z; ++z) {
    page.z = z;
    pages.push_back(page);
    page.description.reset();
  }
  return pages;
}

}  // namespace pinhole::acquisition::test
