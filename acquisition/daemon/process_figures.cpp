#include "process_figures.hpp"

#include <malloc.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

void process_figures(ServiceCounters& c) {
  {
    std::ifstream statm("/proc/self/statm");
    std::uint64_t pages = 0, resident = 0;
    if (statm >> pages >> resident)
      c.resident_bytes = resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
  }
  const struct mallinfo2 m = ::mallinfo2();
  c.heap_in_use_bytes = m.uordblks + m.hblkhd;
  std::error_code ec;
  for (auto it = fs::directory_iterator("/proc/self/fd", ec); !ec && it != fs::directory_iterator();
       it.increment(ec)) {
    ++c.open_fds;
  }
  if (c.open_fds > 0) --c.open_fds;  // the iterator's own
  for (auto it = fs::directory_iterator("/proc/self/task", ec);
       !ec && it != fs::directory_iterator(); it.increment(ec)) {
    ++c.threads;
  }
}

}  // namespace pinhole::acquisition::daemon
