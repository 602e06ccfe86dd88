#include "pinhole/acquisition/daemon/state_store.hpp"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "pinhole/acquisition/daemon/scan_id.hpp"

namespace pinhole::acquisition::daemon {

namespace fs = std::filesystem;

namespace {
// Write beside, then rename: a crash leaves the old file or the new one, never half of one.
void write_atomically(const fs::path& path, const std::string& text) {
  fs::path temp = path;
  temp += ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(fmt::format("cannot write {}", temp.string()));
  }
  fs::rename(temp, path);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(fmt::format("cannot read {}", path.string()));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

StateStore::StateStore(fs::path root) : root_(std::move(root)) { fs::create_directories(root_ / "scans"); }

fs::path StateStore::scan_dir(const std::string& id) const {
  if (!is_valid_scan_id(id)) throw std::invalid_argument(fmt::format("'{}' is not a scan id", id));
  return root_ / "scans" / id;
}

namespace {
constexpr const char* kIncoming = ".incoming-";
}  // namespace

void StateStore::create_scan(const ScanStatus& status, const std::string& plan_text) const {
  const fs::path dir = scan_dir(status.id);
  const fs::path incoming = root_ / "scans" / (kIncoming + status.id);
  std::error_code ec;
  try {
    if (fs::exists(dir)) throw std::runtime_error(fmt::format("{} exists already", dir.string()));
    fs::remove_all(incoming);
    fs::create_directories(incoming);
    const std::string status_text = to_json(status).dump(2) + "\n";  // throws for text JSON cannot hold
    write_atomically(incoming / "plan.yaml", plan_text);
    write_atomically(incoming / "status.json", status_text);
    fs::rename(incoming, dir);
  } catch (...) {
    fs::remove_all(incoming, ec);
    throw;
  }
}

void StateStore::remove_scan(const std::string& id) const {
  std::error_code ec;
  fs::remove_all(scan_dir(id), ec);
}

int StateStore::remove_unfinished_submissions() const {
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root_ / "scans", ec)) {
    if (entry.path().filename().string().rfind(kIncoming, 0) != 0) continue;
    fs::remove_all(entry.path(), ec);
    ++removed;
  }
  return removed;
}

void StateStore::save_status(const ScanStatus& status) const {
  write_atomically(scan_dir(status.id) / "status.json", to_json(status).dump(2) + "\n");
}

std::vector<StoredScan> StateStore::load_all() const {
  std::vector<StoredScan> scans;
  for_each_scan([&](StoredScan&& stored) { scans.push_back(std::move(stored)); });
  return scans;
}

void StateStore::for_each_scan(const std::function<void(StoredScan&&)>& visit) const {
  std::vector<std::string> ids;
  for (const auto& entry : fs::directory_iterator(root_ / "scans")) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && is_valid_scan_id(name)) ids.push_back(name);
  }
  std::sort(ids.begin(), ids.end());
  for (const std::string& id : ids) {
    StoredScan stored;
    stored.status.id = id;
    const fs::path dir = root_ / "scans" / id;
    try {
      stored.plan_text = read_text(dir / "plan.yaml");
      stored.status = read_status(id);
    } catch (const std::exception& e) {
      stored.status.id = id;
      stored.problem = fmt::format("{}/status.json: {}", dir.string(), e.what());
    }
    visit(std::move(stored));
  }
}

bool StateStore::has_scan(const std::string& id) const {
  std::error_code ec;
  return fs::is_directory(scan_dir(id), ec);
}

ScanStatus StateStore::read_status(const std::string& id) const {
  ScanStatus status = status_from_json(nlohmann::json::parse(read_text(scan_dir(id) / "status.json")));
  if (status.id != id) throw std::invalid_argument(fmt::format("names id '{}'", status.id));
  return status;
}

}  // namespace pinhole::acquisition::daemon
