// libFuzzer: TIFF / OME-TIFF / ImageJ stacks through StackReader, every plane
// read, and the crash recovery walk over the same bytes as a partial file.
// Bad files must end in TiffError.
#include <cstdint>

#include "fuzz_support.hpp"
#include "pinhole/acquisition/storage/stack_reader.hpp"
#include "pinhole/acquisition/storage/stack_recovery.hpp"
#include "pinhole/acquisition/storage/tiff_error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pinhole::acquisition;
  const auto path = pinhole::fuzz::write_input("stack.tif", data, size);
  try {
    StackReader reader(path);
    const StackInfo& info = reader.info();
    for (int c = 0; c < info.size_c; ++c)
      for (int z = 0; z < info.size_z && z < 64; ++z) reader.read_plane(c, z);
  } catch (const TiffError&) {
  }
  const auto partial = pinhole::fuzz::write_input("x.ome.tif.partial", data, size);
  std::error_code ec;
  std::filesystem::remove(pinhole::fuzz::fuzz_root() / "x.ome.tif", ec);
  try {
    recover_partial_stack(partial);
  } catch (const TiffError&) {
  }
  return 0;
}
