#pragma once
// Test helper: a pinholed child process on an ephemeral loopback port with the
// simulator, and small clients for it (JSON requests, waiting for a state,
// following events).

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <httplib.h>
#include <nlohmann/json.hpp>

#include "pinhole/acquisition/daemon/daemon_client.hpp"
#include "run_command.hpp"

namespace pinhole::test {

inline const std::string kSourceDir = PINHOLE_SOURCE_DIR;
inline const std::string kSimProfile = kSourceDir + "/config/hardware/sim.yaml";

// 20 slices of a 128 x 128 field around the bead: a scan of a fraction of a second.
inline std::string small_plan(const std::string& name, int slices = 20, int passes = 1, int roi = 128) {
  const int offset = (512 - roi) / 2;
  return "name: " + name + "\nhardware: ../hardware/sim.yaml\n" +
         "stack: {start_um: 0.0, step_um: " + std::to_string(16.0 / slices) + ", slices: " + std::to_string(slices) +
         ", passes: " + std::to_string(passes) + "}\n" +
         "detector: {roi: {x: " + std::to_string(offset) + ", y: " + std::to_string(offset) +
         ", width: " + std::to_string(roi) + ", height: " + std::to_string(roi) + "}}\n" +
         "channels:\n"
         "  - {name: red, dye: Texas Red, laser_power_pct: 100, gain: 500, offset: 8, pixel_dwell_us: 4.0,\n"
         "     measure: {iso: auto, min_object_um3: 10}}\n";
}

// The daemon under test; PINHOLE_TEST_PINHOLED names another build of it, to measure one against the other.
inline std::string pinholed_binary() {
  const char* other = std::getenv("PINHOLE_TEST_PINHOLED");
  return other && *other ? other : PINHOLED_BIN;
}

class DaemonProcess {
 public:
  explicit DaemonProcess(std::filesystem::path state_dir, std::vector<std::string> extra = {},
                         const std::string& profile = kSimProfile)
      : state_dir_(std::move(state_dir)) {
    std::filesystem::create_directories(state_dir_);
    port_file_ = state_dir_.string() + ".port";
    log_ = state_dir_.string() + ".out";
    std::filesystem::remove(port_file_);
    std::vector<std::string> args{pinholed_binary(), "--hardware", profile, "--state-dir", state_dir_.string(),
                                  "--port-file", port_file_};
    // An ephemeral loopback port unless `extra` says where to listen (the port file then says 0 for unix:PATH).
    if (std::find(extra.begin(), extra.end(), "--listen") == extra.end()) {
      args.insert(args.end(), {"--listen", "127.0.0.1:0"});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = spawn(args, log_);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!std::filesystem::exists(port_file_)) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("pinholed exited at start:\n" + read_text(log_));
      }
      if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("pinholed did not start:\n" + read_text(log_));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    port_ = std::stoi(read_text(port_file_));
  }
  ~DaemonProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  // argv[0] is the program; stdout and stderr go to `log`. Returns the child's pid.
  static pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);  // async-signal-safe, unlike fopen
      if (out >= 0) {
        ::dup2(out, 1);
        ::dup2(out, 2);
      }
      std::vector<char*> argv;
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    return pid;
  }

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  std::string log() const { return read_text(log_); }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(30);
    return c;
  }

  // Whether the process has ended by itself; reaps it then.
  bool exited() {
    if (pid_ <= 0) return true;
    if (::waitpid(pid_, nullptr, WNOHANG) != pid_) return false;
    pid_ = -1;
    return true;
  }

  // Sends `signal` and waits for the exit; returns the exit code (128 + signal if killed), -1 if it had ended.
  int stop(int signal = SIGTERM) {
    if (pid_ <= 0) return -1;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }

 private:
  std::filesystem::path state_dir_;
  std::string port_file_, log_;
  pid_t pid_ = -1;
  int port_ = 0;
};

inline nlohmann::json json_of(const httplib::Result& r) {
  if (!r) throw std::runtime_error("no answer: " + httplib::to_string(r.error()));
  return nlohmann::json::parse(r->body);
}

inline std::string submit(httplib::Client& c, const std::string& plan) {
  const auto r = c.Post("/api/v1/scans", plan, "application/yaml");
  if (!r || r->status != 201) throw std::runtime_error("submit refused: " + (r ? r->body : httplib::to_string(r.error())));
  return nlohmann::json::parse(r->body)["id"];
}

// Polls GET scans/{id} until `done(status)` holds; returns that status.
inline nlohmann::json wait_until(httplib::Client& c, const std::string& id,
                                 const std::function<bool(const nlohmann::json&)>& done,
                                 std::chrono::seconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const nlohmann::json s = json_of(c.Get("/api/v1/scans/" + id));
    if (done(s)) return s;
    if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("timed out; last status " + s.dump());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

inline nlohmann::json wait_for_state(httplib::Client& c, const std::string& id, const std::string& state) {
  return wait_until(c, id, [&](const nlohmann::json& s) { return s["state"] == state; });
}

struct ReceivedEvent {
  std::string type;
  nlohmann::json data;
};

// Follows scan `id`'s event stream to its end (or until `stop` says so).
inline std::vector<ReceivedEvent> follow(const std::string& url, const std::string& id,
                                         const std::function<bool(const ReceivedEvent&)>& stop = nullptr) {
  std::vector<ReceivedEvent> events;
  acquisition::daemon::DaemonClient client(url);
  const auto reply = client.follow_events("/api/v1/scans/" + id + "/events",
                                          [&](const std::string& type, const nlohmann::json& data) {
                                            events.push_back({type, data});
                                            return !(stop && stop(events.back()));
                                          });
  if (reply.status != 200) throw std::runtime_error("events: " + reply.message());
  return events;
}

}  // namespace pinhole::test
