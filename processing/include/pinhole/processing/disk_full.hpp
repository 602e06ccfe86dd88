#pragma once
// A write that found no room on its file system (ENOSPC, EDQUOT, EFBIG): its
// own type, so that whoever catches it (the scan runner's disk_full fault)
// need not read the message.

#include <stdexcept>

namespace pinhole::processing {

class DiskFull : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Whether errno value `err` means the file system had no room for the write.
bool is_out_of_space(int err);

}  // namespace pinhole::processing
