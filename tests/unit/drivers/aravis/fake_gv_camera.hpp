#pragma once
// Test support: a private network namespace for this test process, and
// `arv-fake-gv-camera-0.8` started inside it on 127.0.0.1.
//
// Each ctest case runs as its own process (gtest_discover_tests), so each gets
// its own namespace and its own port 3956: fake cameras of parallel tests
// cannot answer each other's clients.

#include <sys/types.h>

#include <string>

namespace pinhole::test {

// Whether the process is in its own network namespace with loopback up; set up
// before main() by the binary that links fake_gv_camera.cpp.
bool in_private_netns();
// Why not, when it is not (for the test output).
std::string netns_problem();

class FakeGvCamera {
 public:
  // Starts the camera and waits (up to 10 s) until Aravis can open it.
  // `lost_per_thousand` > 0 makes it drop that share of stream packets.
  explicit FakeGvCamera(std::string serial = "GVTEST01", int lost_per_thousand = 0);
  ~FakeGvCamera();
  FakeGvCamera(const FakeGvCamera&) = delete;
  FakeGvCamera& operator=(const FakeGvCamera&) = delete;

  const std::string& serial() const { return serial_; }
  static constexpr const char* kAddress = "127.0.0.1";

 private:
  std::string serial_;
  pid_t pid_ = -1;
};

}  // namespace pinhole::test
