// Restarts the test binary under umockdev's preload library before main(), so
// libusb's view of /sys and /dev is the testbed's. ctest and gtest discovery
// run the binary plainly; this makes both work unchanged.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <cstring>

namespace {

bool preloaded() {
  const char* preload = std::getenv("LD_PRELOAD");
  return preload && std::strstr(preload, "libumockdev-preload");
}

__attribute__((constructor)) void reexec_under_umockdev(int argc, char** argv, char**) {
  if (preloaded()) return;
  if (std::getenv("PINHOLE_UMOCKDEV_REEXEC")) {
    std::fprintf(stderr, "umockdev_reexec: libumockdev-preload still not in LD_PRELOAD after re-exec\n");
    return;
  }
  setenv("PINHOLE_UMOCKDEV_REEXEC", "1", 1);
  // The preload library comes first in LD_PRELOAD, before the sanitizer runtime.
  std::string asan = std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : "";
  setenv("ASAN_OPTIONS", (asan.empty() ? "" : asan + ":") .append("verify_asan_link_order=0").c_str(), 1);
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return;
  self[n] = '\0';
  std::vector<char*> args;
  args.push_back(const_cast<char*>("umockdev-wrapper"));
  args.push_back(self);
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);
  args.push_back(nullptr);
  execvp("umockdev-wrapper", args.data());
  std::perror("umockdev_reexec: exec umockdev-wrapper");
  std::_Exit(127);
}

}  // namespace
