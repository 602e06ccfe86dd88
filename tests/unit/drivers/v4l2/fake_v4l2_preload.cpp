// LD_PRELOAD shim: serves FakeV4l2Device (the unit tests' device model) as a
// /dev/videoN to unmodified programs, so the V4L2 detector inside the real
// `pinhole` binary, and v4l2-ctl, go through the real open/ioctl/mmap/poll/
// close calls. There is no kernel driver to load on these machines (no
// v4l2loopback, vivid or CUSE), so this is the black-box route.
//
// The fd handed out is a real eventfd, so the number is unique and close/dup
// behave; only the calls below look at it. Pair with umockdev for programs
// that stat the node and read its sysfs entry (v4l2-ctl).
//
// Knobs (environment, read once):
//   PINHOLE_FAKE_V4L2_DEVICE        node path (default /dev/video0)
//   PINHOLE_FAKE_V4L2_FORMATS       fourccs offered, e.g. GREY,Y16 (default) or YUYV
//   PINHOLE_FAKE_V4L2_SIZE          largest frame, e.g. 640x480
//   PINHOLE_FAKE_V4L2_STALL_AFTER   frames delivered before the device goes quiet
//   PINHOLE_FAKE_V4L2_SHORT_EVERY / _ERROR_EVERY   every Nth frame short / flagged
//   PINHOLE_FAKE_V4L2_CONTROLS      0: no gain or exposure controls
//   PINHOLE_FAKE_V4L2_TRACE         1: log every ioctl on stderr
#undef _FORTIFY_SOURCE  // we define open() and friends ourselves
#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <sys/select.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <chrono>
#include <cstdarg>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "fake_v4l2_device.hpp"

namespace {

using pinhole::test::FakeV4l2Device;

template <class F>
F next(const char* name) {
  return reinterpret_cast<F>(dlsym(RTLD_NEXT, name));
}

long env_number(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

std::uint32_t fourcc(const std::string& s) {
  std::uint32_t f = 0;
  for (std::size_t i = 0; i < 4; ++i) f |= std::uint32_t(static_cast<unsigned char>(i < s.size() ? s[i] : ' ')) << (8 * i);
  return f;
}

struct Shim {
  std::mutex mutex;
  FakeV4l2Device device;
  unsigned minor = 0;
  std::map<int, int> fds;       // our eventfd -> the model's fd
  std::set<const void*> maps;   // buffers mmap() handed out
  bool trace = false;           // PINHOLE_FAKE_V4L2_TRACE=1: every ioctl on stderr

  // Read on the first open(), not on the first intercepted call: under ASan
  // that call (an mmap) comes before the environment is readable.
  bool configured = false;
  void configure() {
    if (configured) return;
    configured = true;
    if (const char* p = std::getenv("PINHOLE_FAKE_V4L2_DEVICE"); p && *p) device.path = p;
    const auto digits = device.path.find_last_not_of("0123456789");
    minor = static_cast<unsigned>(std::strtoul(device.path.c_str() + digits + 1, nullptr, 10));
    if (const char* f = std::getenv("PINHOLE_FAKE_V4L2_FORMATS"); f && *f) {
      // Split by hand: this may run inside the first open() of the process, before iostreams.
      device.formats.clear();
      for (std::string list = f; !list.empty();) {
        const auto comma = list.find(',');
        device.formats.push_back(fourcc(list.substr(0, comma)));
        list = comma == std::string::npos ? "" : list.substr(comma + 1);
      }
    }
    if (const char* s = std::getenv("PINHOLE_FAKE_V4L2_SIZE"); s && *s) {
      unsigned w = 0, h = 0;
      if (std::sscanf(s, "%ux%u", &w, &h) == 2) device.max_width = w, device.max_height = h;
    }
    device.frames_before_stall = static_cast<int>(env_number("PINHOLE_FAKE_V4L2_STALL_AFTER", -1));
    device.short_every = static_cast<int>(env_number("PINHOLE_FAKE_V4L2_SHORT_EVERY", 0));
    device.error_every = static_cast<int>(env_number("PINHOLE_FAKE_V4L2_ERROR_EVERY", 0));
    device.controls = env_number("PINHOLE_FAKE_V4L2_CONTROLS", 1) != 0;
    trace = env_number("PINHOLE_FAKE_V4L2_TRACE", 0) != 0;
  }
  // The model's fd behind one of ours, or -1.
  int model_fd(int fd) {
    const auto it = fds.find(fd);
    return it == fds.end() ? -1 : it->second;
  }
};

// Never destroyed: programs close fds from atexit handlers and static destructors.
Shim& shim() {
  static Shim* s = new Shim;
  return *s;
}

bool is_node(const char* path) {
  if (!path) return false;
  Shim& s = shim();
  std::lock_guard lock(s.mutex);
  s.configure();  // the node's path is a knob too
  return s.device.path == path;
}

int open_node(const char* path, int flags) {
  Shim& s = shim();
  std::lock_guard lock(s.mutex);
  s.configure();
  const int mfd = s.device.open(path, flags);
  if (mfd < 0) return -1;
  const int fd = eventfd(0, (flags & O_CLOEXEC ? EFD_CLOEXEC : 0) | (flags & O_NONBLOCK ? EFD_NONBLOCK : 0));
  if (fd < 0) return -1;
  s.fds[fd] = mfd;
  return fd;
}

mode_t mode_arg(int flags, va_list ap) { return (flags & (O_CREAT | O_TMPFILE)) ? va_arg(ap, mode_t) : 0; }

int any_open(const char* real, const char* path, int flags, mode_t mode) {
  if (is_node(path)) return open_node(path, flags);
  return next<int (*)(const char*, int, ...)>(real)(path, flags, mode);
}
int any_openat(const char* real, int dirfd, const char* path, int flags, mode_t mode) {
  if (is_node(path)) return open_node(path, flags);
  return next<int (*)(int, const char*, int, ...)>(real)(dirfd, path, flags, mode);
}

void fill_stat(struct stat* st) {
  *st = {};
  st->st_mode = S_IFCHR | 0660;
  st->st_rdev = makedev(81, shim().minor);
  st->st_nlink = 1;
  st->st_blksize = 4096;
}

}  // namespace

extern "C" {

int open(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  return any_open("open", path, flags, mode);
}
int open64(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  return any_open("open64", path, flags, mode);
}
int __open_2(const char* path, int flags) { return any_open("open", path, flags, 0); }
int __open64_2(const char* path, int flags) { return any_open("open64", path, flags, 0); }
int openat(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  return any_openat("openat", dirfd, path, flags, mode);
}
int openat64(int dirfd, const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const mode_t mode = mode_arg(flags, ap);
  va_end(ap);
  return any_openat("openat64", dirfd, path, flags, mode);
}
int __openat_2(int dirfd, const char* path, int flags) { return any_openat("openat", dirfd, path, flags, 0); }
int __openat64_2(int dirfd, const char* path, int flags) { return any_openat("openat64", dirfd, path, flags, 0); }

int close(int fd) {
  static const auto real = next<int (*)(int)>("close");
  {
    Shim& s = shim();
    std::lock_guard lock(s.mutex);
    if (const int mfd = s.model_fd(fd); mfd >= 0) {
      s.device.close(mfd);
      s.fds.erase(fd);
    }
  }
  return real(fd);
}

int ioctl(int fd, unsigned long request, ...) {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  Shim& s = shim();
  // A blocking DQBUF waits for a frame, as the kernel's does (the fd's own
  // O_NONBLOCK flag, which fcntl may have changed, says which kind it is).
  const bool blocking = request == VIDIOC_DQBUF && !(fcntl(fd, F_GETFL) & O_NONBLOCK);
  for (;;) {
    {
      std::lock_guard lock(s.mutex);
      const int mfd = s.model_fd(fd);
      if (mfd < 0) break;
      if (blocking) {
        pollfd model{mfd, POLLIN, 0};
        s.device.poll(&model, 1, 0);
      }
      const int r = s.device.ioctl(mfd, request, arg);
      const int e = errno;
      if (s.trace) std::fprintf(stderr, "fakev4l2: ioctl 0x%08lx -> %d (errno %d)\n", request, r, r < 0 ? e : 0);
      if (!(blocking && r < 0 && e == EAGAIN)) return errno = e, r;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  static const auto real = next<int (*)(int, unsigned long, ...)>("ioctl");
  return real(fd, request, arg);
}

void* mmap(void* address, size_t length, int prot, int flags, int fd, off_t offset) {
  {
    Shim& s = shim();
    std::lock_guard lock(s.mutex);
    if (const int mfd = s.model_fd(fd); mfd >= 0) {
      void* p = s.device.mmap(length, prot, flags, mfd, offset);
      if (p != MAP_FAILED) s.maps.insert(p);
      return p;
    }
  }
  static const auto real = next<void* (*)(void*, size_t, int, int, int, off_t)>("mmap");
  return real(address, length, prot, flags, fd, offset);
}
void* mmap64(void* address, size_t length, int prot, int flags, int fd, off64_t offset) {
  return mmap(address, length, prot, flags, fd, static_cast<off_t>(offset));
}

int munmap(void* address, size_t length) {
  {
    Shim& s = shim();
    std::lock_guard lock(s.mutex);
    if (s.maps.erase(address)) return s.device.munmap(address, length);
  }
  static const auto real = next<int (*)(void*, size_t)>("munmap");
  return real(address, length);
}

// Our fds are ready when the model has a frame; the others are polled for
// real. Waits in 1 ms steps so a stalled device times out like a kernel one.
int poll(struct pollfd* fds, nfds_t count, int timeout_ms) {
  static const auto real = next<int (*)(struct pollfd*, nfds_t, int)>("poll");
  Shim& s = shim();
  bool ours = false;
  {
    std::lock_guard lock(s.mutex);
    for (nfds_t i = 0; i < count; ++i) ours = ours || s.model_fd(fds[i].fd) >= 0;
  }
  if (!ours) return real(fds, count, timeout_ms);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    int ready = 0;
    for (nfds_t i = 0; i < count; ++i) {
      int mfd;
      {
        std::lock_guard lock(s.mutex);
        mfd = s.model_fd(fds[i].fd);
        if (mfd >= 0) {
          pollfd model{mfd, fds[i].events, 0};
          s.device.poll(&model, 1, 0);
          fds[i].revents = static_cast<short>(model.revents & (fds[i].events | POLLERR | POLLHUP));
        }
      }
      if (mfd < 0) real(&fds[i], 1, 0);
      ready += fds[i].revents != 0;
    }
    if (ready > 0 || timeout_ms == 0) return ready;
    if (timeout_ms > 0 && std::chrono::steady_clock::now() >= deadline) return 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// The same for select(), which v4l2-ctl's streaming loop uses; our fds are
// never writable and have no exceptions (no events).
int select(int count, fd_set* read, fd_set* write, fd_set* except, struct timeval* timeout) {
  static const auto real = next<int (*)(int, fd_set*, fd_set*, fd_set*, struct timeval*)>("select");
  Shim& s = shim();
  std::vector<int> ours;
  {
    std::lock_guard lock(s.mutex);
    for (const auto& [fd, mfd] : s.fds) {
      if (fd < count && ((read && FD_ISSET(fd, read)) || (write && FD_ISSET(fd, write)) ||
                         (except && FD_ISSET(fd, except)))) {
        ours.push_back(fd);
      }
    }
  }
  if (ours.empty()) return real(count, read, write, except, timeout);
  const bool forever = timeout == nullptr;
  const auto deadline = std::chrono::steady_clock::now() +
                        (forever ? std::chrono::microseconds(0)
                                 : std::chrono::seconds(timeout->tv_sec) + std::chrono::microseconds(timeout->tv_usec));
  for (;;) {
    fd_set r = read ? *read : fd_set{}, w = write ? *write : fd_set{}, e = except ? *except : fd_set{};
    for (int fd : ours) {
      FD_CLR(fd, &r);
      FD_CLR(fd, &w);
      FD_CLR(fd, &e);
    }
    timeval zero{0, 0};
    int ready = real(count, &r, &w, &e, &zero);
    if (ready < 0) return -1;
    for (int fd : ours) {
      if (!read || !FD_ISSET(fd, read)) continue;
      std::lock_guard lock(s.mutex);
      const int mfd = s.model_fd(fd);
      pollfd model{mfd, POLLIN, 0};
      if (mfd >= 0 && s.device.poll(&model, 1, 0) > 0) FD_SET(fd, &r), ++ready;
    }
    const bool expired = !forever && std::chrono::steady_clock::now() >= deadline;
    if (ready > 0 || expired) {
      if (read) *read = r;
      if (write) *write = w;
      if (except) *except = e;
      return ready;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

int fstat(int fd, struct stat* st) {
  {
    Shim& s = shim();
    std::lock_guard lock(s.mutex);
    if (s.model_fd(fd) >= 0) return fill_stat(st), 0;
  }
  static const auto real = next<int (*)(int, struct stat*)>("fstat");
  return real(fd, st);
}
int fstat64(int fd, struct stat64* st) {
  static_assert(sizeof(struct stat) == sizeof(struct stat64), "64-bit layout");
  return fstat(fd, reinterpret_cast<struct stat*>(st));
}

}  // extern "C"
