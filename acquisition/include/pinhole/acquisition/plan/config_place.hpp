#pragma once
// Where a plan's value was written (file, line, column, key path), kept with the
// parsed plan so that a check made later, against the instrument the plan runs
// on, names the place the way the parser does.

#include <string>

#include "pinhole/drivers/config_node.hpp"

namespace pinhole::acquisition {

struct ConfigPlace {
  std::string source;
  int line = 0;
  int column = 0;
  std::string key_path;

  static ConfigPlace of(const drivers::ConfigNode& node) {
    return {node.source(), node.line(), node.column(), node.key_path()};
  }
  // Throws drivers::ConfigError: "source:line:column: key_path message".
  [[noreturn]] void fail(const std::string& message) const {
    throw drivers::ConfigError(source, line, column, key_path, message);
  }
  // The same sentence, for a warning that does not stop the plan.
  std::string describe(const std::string& message) const {
    return drivers::ConfigError(source, line, column, key_path, message).what();
  }
};

}  // namespace pinhole::acquisition
