#pragma once
// The daemon's state dir: one folder per scan, named by its id.
//
//   STATE/scans/ID/plan.yaml     the submitted plan text, as received
//   STATE/scans/ID/status.json   ScanStatus, replaced atomically (write + rename)
//   STATE/scans/ID/NAME.ome.tif  NAME.report.json  (or NAME.ome.tif.partial)
//   STATE/pinholed.log
//
// A scan's folder is made whole under a name no scan can have
// (scans/.incoming-ID) and renamed into place, so a crash while a plan is
// taken in leaves no scan behind; the next start clears such leftovers.
//
// Folder names are ids checked by is_valid_scan_id; nothing else from a
// request is ever joined to a path here.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pinhole/acquisition/daemon/scan_status.hpp"

namespace pinhole::acquisition::daemon {

struct StoredScan {
  ScanStatus status;
  std::string plan_text;
  std::string problem;  // why status.json could not be read ("" when fine)
};

class StateStore {
 public:
  // Creates STATE and STATE/scans when missing.
  explicit StateStore(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path log_file() const { return root_ / "pinholed.log"; }
  // Throws std::invalid_argument for an id that is_valid_scan_id refuses.
  std::filesystem::path scan_dir(const std::string& id) const;

  // The folder with plan.yaml and status.json, or (on any failure, which is
  // rethrown) nothing.
  void create_scan(const ScanStatus& status, const std::string& plan_text) const;
  // Takes back a scan that was never acknowledged (a series refused or cut by a crash).
  void remove_scan(const std::string& id) const;
  // Folders of submissions a crash interrupted; returns how many were removed.
  int remove_unfinished_submissions() const;
  void save_status(const ScanStatus& status) const;

  // Every scan folder with a valid name, in id (= submission) order. A folder
  // whose status.json is missing or damaged comes back with `problem` set.
  std::vector<StoredScan> load_all() const;
  // The same, one scan at a time, so a long history is never in memory at once.
  void for_each_scan(const std::function<void(StoredScan&&)>& visit) const;

  // Whether the scan's folder exists (`id` checked as by scan_dir).
  bool has_scan(const std::string& id) const;
  // The scan's status.json; throws std::runtime_error (or a json error) when it
  // is missing or damaged.
  ScanStatus read_status(const std::string& id) const;

 private:
  std::filesystem::path root_;
};

}  // namespace pinhole::acquisition::daemon
