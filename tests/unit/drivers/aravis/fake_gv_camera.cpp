#include "fake_gv_camera.hpp"

#include <arv.h>
#include <net/if.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

namespace pinhole::test {

namespace {

// Constant-initialized only: the constructor below runs before the dynamic
// initialization of this file's globals (in clang's order, not in g++'s).
bool g_netns = false;
const char* g_failed_step = "not attempted";
int g_failed_errno = 0;

void failed(const char* step) {
  g_failed_step = step;
  g_failed_errno = errno;
}

// `unshare -n` + `ip link set lo up`, done with the same two system calls so the
// whole test process (and the camera it starts) lives in the new namespace.
// Runs before main(), while the process has one thread.
__attribute__((constructor)) void enter_private_netns() {
  if (unshare(CLONE_NEWNET) != 0) return failed("unshare(CLONE_NEWNET)");
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return failed("socket");
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, IFNAMSIZ, "lo");
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) != 0 || (ifr.ifr_flags |= IFF_UP, ioctl(fd, SIOCSIFFLAGS, &ifr) != 0)) {
    failed("bringing lo up");
    close(fd);
    return;
  }
  close(fd);
  g_netns = true;
}

}  // namespace

bool in_private_netns() { return g_netns; }
std::string netns_problem() {
  if (g_netns) return "";
  if (g_failed_errno == 0) return g_failed_step;
  return std::string(g_failed_step) + ": " + std::strerror(g_failed_errno);
}

FakeGvCamera::FakeGvCamera(std::string serial, int lost_per_thousand) : serial_(std::move(serial)) {
  if (!g_netns) throw std::runtime_error("FakeGvCamera needs a private network namespace: " + netns_problem());
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    const std::string ratio = std::to_string(lost_per_thousand);
    if (lost_per_thousand > 0) {
      execlp("arv-fake-gv-camera-0.8", "arv-fake-gv-camera-0.8", "-i", kAddress, "-s", serial_.c_str(), "-r",
             ratio.c_str(), static_cast<char*>(nullptr));
    } else {
      execlp("arv-fake-gv-camera-0.8", "arv-fake-gv-camera-0.8", "-i", kAddress, "-s", serial_.c_str(),
             static_cast<char*>(nullptr));
    }
    std::perror("exec arv-fake-gv-camera-0.8");
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("arv-fake-gv-camera-0.8 exited before it answered");
    }
    GError* e = nullptr;
    if (ArvCamera* cam = arv_camera_new(kAddress, &e)) {
      g_object_unref(cam);
      return;
    }
    g_clear_error(&e);
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
      throw std::runtime_error("arv-fake-gv-camera-0.8 did not answer within 10 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

FakeGvCamera::~FakeGvCamera() {
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 200 && waitpid(pid_, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }
}

}  // namespace pinhole::test
