// pinholed: owns one instrument, runs submitted scans one at a time, and serves
// the HTTP API (docs/api.md). SIGTERM stops the running scan at its next slice
// boundary (or lets it finish, with --finish-on-term), then exits 0.
#include <malloc.h>
#include <pthread.h>
#include <signal.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "pinhole/acquisition/daemon/bearer_token.hpp"
#include "pinhole/acquisition/daemon/http_server.hpp"
#include "pinhole/acquisition/daemon/listen_address.hpp"
#include "pinhole/acquisition/daemon/scan_service.hpp"
#include "pinhole/acquisition/daemon/state_store.hpp"
#include "pinhole/acquisition/daemon/web_assets.hpp"
#include "pinhole/acquisition/engine/instrument.hpp"
#include "pinhole/acquisition/version.hpp"
#include "pinhole/drivers/config_node.hpp"
#include "pinhole/drivers/device_error.hpp"
#include "pinhole/processing/heap_policy.hpp"

namespace pd = pinhole::acquisition::daemon;
namespace fs = std::filesystem;

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

struct Options {
  std::string hardware;
  std::string listen = "127.0.0.1:7878";
  std::string state_dir;
  std::string token_file;
  std::string plan_dir;
  std::string port_file;
  std::string web_dir;
  std::size_t max_body_bytes = 1024 * 1024;
  pd::HttpOptions http;
  std::size_t history = 1000;
  bool finish_on_term = false;
  std::string log_level = "info";
};

std::string default_state_dir() {
  if (const char* systemd = std::getenv("STATE_DIRECTORY"))
    return systemd;  // StateDirectory= in the unit
  if (const char* xdg = std::getenv("XDG_STATE_HOME")) return std::string(xdg) + "/pinholed";
  if (const char* home = std::getenv("HOME")) return std::string(home) + "/.local/state/pinholed";
  return "pinholed-state";
}

void set_up_logging(const fs::path& log_file, const std::string& level) {
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file.string());
  auto logger =
      std::make_shared<spdlog::logger>("pinholed", spdlog::sinks_init_list{console, file});
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);  // a crash must not swallow the last lines
  spdlog::set_default_logger(logger);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"pinholed: the pinhole instrument daemon (HTTP API, scan queue, live events)"};
  app.set_version_flag("--version", std::string("pinholed ") + pinhole::acquisition::kVersion);
  Options o;
  app.add_option("--hardware", o.hardware,
                 "hardware profile of the instrument (config/hardware/*.yaml)")
      ->required();
  app.add_option("--listen", o.listen, "HOST:PORT (port 0: any free port) or unix:PATH")
      ->capture_default_str();
  app.add_option("--state-dir", o.state_dir,
                 "queued plans, scan outputs, log (default $STATE_DIRECTORY, "
                 "$XDG_STATE_HOME/pinholed or ~/.local/state/pinholed)");
  app.add_option("--token-file", o.token_file,
                 "require Authorization: Bearer <first line of this file>");
  app.add_option("--plan-dir", o.plan_dir,
                 "where relative paths in submitted plans resolve (default: the "
                 "scans folder beside the hardware profile's folder)");
  app.add_option("--port-file", o.port_file, "write the bound TCP port here once listening");
  app.add_option("--max-body-bytes", o.max_body_bytes,
                 "largest request body accepted, in any transfer encoding")
      ->capture_default_str();
  app.add_option("--max-connections", o.http.max_connections,
                 "connections open at once, all clients together")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-connections-per-client", o.http.max_connections_per_client,
                 "connections open at once from one address")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--header-timeout-s", o.http.header_timeout_s,
                 "a new connection's request headers must all arrive within this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--idle-timeout-s", o.http.idle_timeout_s,
                 "a kept-alive connection with no next request is closed after this")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--history", o.history,
                 "ended scans kept in memory and listed by GET /scans; older ones are "
                 "answered by id from the state dir")
      ->capture_default_str();
  app.add_flag("--finish-on-term", o.finish_on_term,
               "on SIGTERM let the running scan finish instead of stopping it "
               "at the next slice");
  app.add_option("--web-dir", o.web_dir,
                 "the live view's files (default: installed, else the build tree's)");
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  pd::ListenAddress address;
  std::optional<std::string> token;
  std::optional<fs::path> web_dir;
  try {
    address = pd::parse_listen_address(o.listen);
    web_dir = pd::find_web_dir(o.web_dir, argv[0]);
    if (!o.token_file.empty()) token = pd::load_token_file(o.token_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinholed: %s\n", e.what());
    return kExitBadInput;
  }
  // Refused before the instrument opens or any socket is bound.
  if (!address.is_local_only() && !token) {
    std::fprintf(
        stderr,
        "pinholed: refusing to listen on %s without --token-file: it is reachable from other "
        "machines\n",
        address.to_string().c_str());
    return kExitBadInput;
  }

  // Two malloc arenas, not glibc's default of up to eight per core: each arena
  // keeps its own high-water mark, and the soak's resident memory crept up with
  // them (docs/reliability.md, Soak).
  // The hot allocations are a frame per slice, so two arenas do not contend.
  // MALLOC_ARENA_MAX in the environment still wins.
  if (!std::getenv("MALLOC_ARENA_MAX")) mallopt(M_ARENA_MAX, 2);
  // Each scan reuses the freed slice buffers of the last rather than fault in
  // fresh pages; at most 64 MB per arena stays in the process for it.
  pinhole::processing::keep_freed_heap_for_reuse();

  // SIGTERM and SIGINT are taken by one thread with sigwait, so no handler runs inside a scan.
  // A file-size limit must fail the write (reported as a full disk), not kill the daemon.
  signal(SIGXFSZ, SIG_IGN);
  // Every connection is a descriptor: as many as the hard limit allows, and no
  // more connections than fit below it beside the scans' files.
  rlimit files{};
  if (::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur < files.rlim_max) {
    files.rlim_cur = files.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &files);
  }
  if (::getrlimit(RLIMIT_NOFILE, &files) == 0 && files.rlim_cur != RLIM_INFINITY &&
      files.rlim_cur > 128) {
    o.http.max_connections = std::min<std::size_t>(o.http.max_connections, files.rlim_cur - 64);
  }
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGUSR1);  // wakes the signal thread when serve() ends on its own
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  try {
    const pd::StateStore store(o.state_dir.empty() ? default_state_dir() : o.state_dir);
    set_up_logging(store.log_file(), o.log_level);
    spdlog::info("pinholed {} starting: hardware {}, state dir {}", pinhole::acquisition::kVersion,
                 o.hardware, store.root().string());

    pinhole::acquisition::Instrument instrument;
    try {
      instrument = pinhole::acquisition::open_instrument(o.hardware,
                                                         pinhole::acquisition::default_registry());
    } catch (const pinhole::drivers::ConfigError& e) {
      spdlog::error("{}", e.what());
      return kExitBadInput;
    }
    pd::ServiceOptions service_options;
    service_options.intake = pd::PlanIntakePolicy::beside_profile(o.hardware);
    service_options.history_limit = o.history;
    if (!o.plan_dir.empty()) service_options.intake.plan_dir = fs::absolute(o.plan_dir);
    if (instrument.context->knowledge().reopening_restores_the_specimen()) {
      // Every scan from a fresh specimen (no bleaching carried over), so repeats agree.
      service_options.reopen_instrument = [profile = o.hardware] {
        return pinhole::acquisition::open_instrument(profile,
                                                     pinhole::acquisition::default_registry());
      };
    }
    pd::ScanService service(instrument, store, service_options);

    pd::HttpOptions http_options = o.http;
    http_options.token = token;
    http_options.max_body_bytes = o.max_body_bytes;
    if (web_dir) http_options.web_dir = *web_dir;
    pd::HttpServer http(service, http_options);
    http.bind(address);
    const std::string where =
        address.is_unix ? address.to_string() : fmt::format("{}:{}", address.host, http.port());
    if (!o.port_file.empty()) {
      const std::string temp = o.port_file + ".tmp";
      std::ofstream(temp) << http.port() << "\n";
      fs::rename(temp, o.port_file);  // readers never see a half-written port
    }
    service.start();
    spdlog::info("listening on {} ({} instrument '{}')", where,
                 token ? "token required," : "no token,", instrument.name);
    if (web_dir)
      spdlog::info("live view at / from {}", web_dir->string());
    else
      spdlog::warn("no live view: no web dir found (build the web_assets target, or --web-dir)");

    std::atomic<bool> terminated{false};
    std::thread signal_thread([&] {
      int received = 0;
      sigwait(&signals, &received);
      if (received == SIGUSR1) return;
      terminated = true;
      spdlog::info(
          "{}: stopping ({})", received == SIGTERM ? "SIGTERM" : "SIGINT",
          o.finish_on_term ? "the running scan finishes first" : "at the next slice boundary");
      service.stop(o.finish_on_term);
      http.stop();
    });
    http.serve();
    if (!terminated) pthread_kill(signal_thread.native_handle(), SIGUSR1);
    signal_thread.join();
    service.stop(false);
    spdlog::info("pinholed stopped");
    return terminated ? kExitOk : kExitFailed;
  } catch (const pinhole::drivers::DeviceError& e) {
    spdlog::error("{}", e.what());
    return kExitFailed;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "pinholed: %s\n", e.what());
    return kExitFailed;
  }
}
