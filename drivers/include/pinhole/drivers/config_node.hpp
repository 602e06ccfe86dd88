#pragma once
// Strict, position-aware access to YAML configuration.
//
// Every value read through ConfigNode knows its file, line, column and key path,
// so any complaint about it reads like
//   config/scans/bead.yaml:12:5: stack.step_um must be > 0 (got -0.2)
// Unknown keys, wrong types and missing keys are errors, never silently ignored.

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace pinhole::drivers {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string source, int line, int column, std::string key_path, std::string message);

  const std::string& source() const { return source_; }
  int line() const { return line_; }      // 1-based, 0 when unknown
  int column() const { return column_; }  // 1-based, 0 when unknown
  const std::string& key_path() const { return key_path_; }
  const std::string& message() const { return message_; }

 private:
  std::string source_;
  int line_;
  int column_;
  std::string key_path_;
  std::string message_;
};

// Larger files are refused unread: every config file pinhole ships is a few KiB.
inline constexpr std::uint64_t kMaxConfigFileBytes = 4 * 1024 * 1024;

class ConfigNode {
 public:
  // Throws ConfigError for unreadable files, anything but a regular file of at
  // most kMaxConfigFileBytes, and YAML syntax errors (with their position).
  static ConfigNode load_file(const std::filesystem::path& path);
  // `source` names the text in messages (a file name, or e.g. "request body").
  static ConfigNode parse(const std::string& text, const std::string& source);

  // A copy with the scalar at `dotted_path` (e.g. "simulation.specimen") set to
  // `value`, for command-line overrides. Paths inside still resolve against this
  // file's folder; the new value has no position of its own, so errors about it
  // point at its parent.
  ConfigNode with_value(const std::string& dotted_path, const std::string& value) const;

  const std::string& source() const { return source_; }
  const std::string& key_path() const { return path_; }
  int line() const;
  int column() const;
  const YAML::Node& yaml() const { return node_; }

  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  bool is_scalar() const { return node_.IsScalar(); }
  bool is_null() const { return !node_.IsDefined() || node_.IsNull(); }

  // Map access. child() fails with "KEY is required" when absent.
  bool has(const std::string& key) const;
  ConfigNode child(const std::string& key) const;
  std::optional<ConfigNode> optional_child(const std::string& key) const;
  // Fails at the first key not in `allowed` (or duplicated), listing the allowed ones.
  void allow_only(std::initializer_list<const char*> allowed) const;
  std::vector<std::string> keys() const;

  // Sequence access; elements have paths like "channels[1]".
  std::vector<ConfigNode> elements() const;

  // Scalar conversions; each fails with "must be a ..." naming what it got.
  double as_number() const;
  long long as_integer() const;
  bool as_bool() const;
  std::string as_string() const;
  std::vector<double> as_numbers() const;

  // Shorthands for required and optional map members.
  double number(const std::string& key) const { return child(key).as_number(); }
  double number_or(const std::string& key, double fallback) const;
  long long integer(const std::string& key) const { return child(key).as_integer(); }
  long long integer_or(const std::string& key, long long fallback) const;
  std::string string(const std::string& key) const { return child(key).as_string(); }
  std::string string_or(const std::string& key, const std::string& fallback) const;
  bool boolean_or(const std::string& key, bool fallback) const;

  // Range checks that fail with "must be > 0 (got -0.2)" style messages.
  double number_in(const std::string& key, double min, double max) const;
  long long integer_in(const std::string& key, long long min, long long max) const;
  double positive(const std::string& key) const;
  // One of `choices`; otherwise "must be one of a, b, c (got 'x')".
  std::string choice(const std::string& key, std::initializer_list<const char*> choices) const;
  std::string choice_or(const std::string& key, std::initializer_list<const char*> choices,
                        const std::string& fallback) const;

  // A path written in this file, resolved against the file's folder.
  std::filesystem::path resolve_path(const std::string& written) const;
  // The same document, with paths in it resolved against `dir`: for text that
  // came from no file (a plan POSTed to the daemon resolves against its plan dir).
  ConfigNode relative_to(const std::filesystem::path& dir) const;
  // Another document read as if it were this file: its paths resolve against
  // this file's folder, its errors name this file, and the nodes it took from
  // this document keep their line and column (a useq-schema sequence read as
  // a plan, acquisition/plan/useq_sequence.cpp).
  ConfigNode with_document(YAML::Node document) const;

  [[noreturn]] void fail(const std::string& message) const;

 private:
  ConfigNode(YAML::Node node, std::string source, std::string path, std::filesystem::path dir,
             YAML::Mark fallback_mark);
  std::string member_path(const std::string& key) const;
  [[noreturn]] void fail_at(const YAML::Mark& mark, const std::string& path,
                            const std::string& message) const;

  YAML::Node node_;
  std::string source_;
  std::string path_;
  std::filesystem::path dir_;
  YAML::Mark fallback_mark_;  // where a missing node would have been (its parent)
};

}  // namespace pinhole::drivers
