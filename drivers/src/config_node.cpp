#include "pinhole/drivers/config_node.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

namespace pinhole::drivers {

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  return fmt::format("'{}'", node.Scalar());
}

// Plain (unquoted) scalars have tag "?"; quoted ones "!". A quoted "5" is text, not a number.
bool is_quoted(const YAML::Node& node) { return node.Tag() == "!"; }

std::string join(std::initializer_list<const char*> items) {
  std::string out;
  for (const char* item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

}  // namespace

namespace {
// "file:line:column: key message"; without a position (a file that cannot be
// read, a key with no place of its own) no ":0:0".
std::string config_error_text(const std::string& source, int line, int column, const std::string& key_path,
                              const std::string& message) {
  const std::string where = line > 0 ? fmt::format("{}:{}:{}", source, line, column) : source;
  return key_path.empty() ? fmt::format("{}: {}", where, message) : fmt::format("{}: {} {}", where, key_path, message);
}
}  // namespace

ConfigError::ConfigError(std::string source, int line, int column, std::string key_path,
                         std::string message)
    : std::runtime_error(config_error_text(source, line, column, key_path, message)),
      source_(std::move(source)),
      line_(line),
      column_(column),
      key_path_(std::move(key_path)),
      message_(std::move(message)) {}

ConfigNode::ConfigNode(YAML::Node node, std::string source, std::string path,
                       std::filesystem::path dir, YAML::Mark fallback_mark)
    : node_(std::move(node)),
      source_(std::move(source)),
      path_(std::move(path)),
      dir_(std::move(dir)),
      fallback_mark_(fallback_mark) {}

ConfigNode ConfigNode::load_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    throw ConfigError(path.string(), 0, 0, "",
                      std::filesystem::exists(path, ec) ? "cannot open the file (is it readable?)" : "no such file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  ConfigNode node = parse(text.str(), path.string());
  node.dir_ = path.parent_path();
  return node;
}

ConfigNode ConfigNode::parse(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source, e.mark.line + 1, e.mark.column + 1, "",
                      fmt::format("invalid YAML: {}", e.msg));
  }
  YAML::Mark start;
  start.line = 0;
  start.column = 0;
  ConfigNode node(root, source, "", std::filesystem::path("."), start);
  if (!root.IsMap()) node.fail(fmt::format("top level must be a mapping (got {})", describe(root)));
  return node;
}

ConfigNode ConfigNode::with_value(const std::string& dotted_path, const std::string& value) const {
  ConfigNode copy(YAML::Clone(node_), source_, path_, dir_, fallback_mark_);
  YAML::Node at = copy.node_;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t dot = dotted_path.find('.', begin);
    const std::string key = dotted_path.substr(begin, dot == std::string::npos ? std::string::npos : dot - begin);
    if (dot == std::string::npos) {
      at[key] = value;
      return copy;
    }
    at.reset(at[key]);  // YAML::Node assignment would overwrite the value, reset() rebinds
    begin = dot + 1;
  }
}

int ConfigNode::line() const {
  const YAML::Mark m = node_.IsDefined() && !node_.Mark().is_null() ? node_.Mark() : fallback_mark_;
  return m.line + 1;
}

int ConfigNode::column() const {
  const YAML::Mark m = node_.IsDefined() && !node_.Mark().is_null() ? node_.Mark() : fallback_mark_;
  return m.column + 1;
}

void ConfigNode::fail_at(const YAML::Mark& mark, const std::string& path,
                         const std::string& message) const {
  const YAML::Mark m = mark.is_null() ? fallback_mark_ : mark;
  throw ConfigError(source_, m.line + 1, m.column + 1, path, message);
}

void ConfigNode::fail(const std::string& message) const {
  fail_at(node_.IsDefined() ? node_.Mark() : fallback_mark_, path_, message);
}

std::string ConfigNode::member_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool ConfigNode::has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

std::optional<ConfigNode> ConfigNode::optional_child(const std::string& key) const {
  if (!node_.IsMap()) fail(fmt::format("must be a mapping (got {})", describe(node_)));
  const YAML::Node value = node_[key];
  if (!value.IsDefined()) return std::nullopt;
  const YAML::Mark here = node_.Mark().is_null() ? fallback_mark_ : node_.Mark();
  return ConfigNode(value, source_, member_path(key), dir_, here);
}

ConfigNode ConfigNode::child(const std::string& key) const {
  auto value = optional_child(key);
  if (!value) fail_at(node_.Mark(), member_path(key), "is required");
  return *value;
}

void ConfigNode::allow_only(std::initializer_list<const char*> allowed) const {
  if (!node_.IsMap()) fail(fmt::format("must be a mapping (got {})", describe(node_)));
  std::set<std::string> allowed_set(allowed.begin(), allowed.end());
  std::set<std::string> seen;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const YAML::Node key_node = it->first;  // a copy: it-> yields a temporary
    if (!key_node.IsScalar()) fail_at(key_node.Mark(), path_, "has a key that is not a name");
    const std::string key = key_node.Scalar();
    if (!allowed_set.count(key)) {
      fail_at(key_node.Mark(), member_path(key),
              fmt::format("is not a known key (expected one of: {})", join(allowed)));
    }
    if (!seen.insert(key).second) fail_at(key_node.Mark(), member_path(key), "is given twice");
  }
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  if (!node_.IsMap()) return out;
  for (auto it = node_.begin(); it != node_.end(); ++it) out.push_back(it->first.Scalar());
  return out;
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!node_.IsSequence()) fail(fmt::format("must be a list (got {})", describe(node_)));
  std::vector<ConfigNode> out;
  const YAML::Mark here = node_.Mark();
  for (std::size_t i = 0; i < node_.size(); ++i) {
    out.push_back(ConfigNode(node_[i], source_, fmt::format("{}[{}]", path_, i), dir_, here));
  }
  return out;
}

double ConfigNode::as_number() const {
  if (!node_.IsScalar() || is_quoted(node_)) {
    fail(fmt::format("must be a number (got {})", describe(node_)));
  }
  const std::string& text = node_.Scalar();
  // YAML spells infinities and NaN as .inf and .nan; strtod does not know them.
  for (const char* special : {".nan", ".NaN", ".NAN", ".inf", ".Inf", ".INF", "+.inf", "-.inf",
                              "+.Inf", "-.Inf", "+.INF", "-.INF"}) {
    if (text == special) fail(fmt::format("must be a finite number (got '{}')", text));
  }
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    fail(fmt::format("must be a number (got '{}')", text));
  }
  if (!std::isfinite(value)) fail(fmt::format("must be a finite number (got '{}')", text));
  return value;
}

long long ConfigNode::as_integer() const {
  if (!node_.IsScalar() || is_quoted(node_)) {
    fail(fmt::format("must be an integer (got {})", describe(node_)));
  }
  const std::string& text = node_.Scalar();
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    fail(fmt::format("must be an integer (got '{}')", text));
  }
  return value;
}

bool ConfigNode::as_bool() const {
  if (node_.IsScalar() && !is_quoted(node_)) {
    if (node_.Scalar() == "true") return true;
    if (node_.Scalar() == "false") return false;
  }
  fail(fmt::format("must be true or false (got {})", describe(node_)));
}

std::string ConfigNode::as_string() const {
  if (!node_.IsScalar()) fail(fmt::format("must be a text value (got {})", describe(node_)));
  return node_.Scalar();
}

std::vector<double> ConfigNode::as_numbers() const {
  std::vector<double> out;
  for (const ConfigNode& e : elements()) out.push_back(e.as_number());
  return out;
}

double ConfigNode::number_or(const std::string& key, double fallback) const {
  auto c = optional_child(key);
  return c ? c->as_number() : fallback;
}

long long ConfigNode::integer_or(const std::string& key, long long fallback) const {
  auto c = optional_child(key);
  return c ? c->as_integer() : fallback;
}

std::string ConfigNode::string_or(const std::string& key, const std::string& fallback) const {
  auto c = optional_child(key);
  return c ? c->as_string() : fallback;
}

bool ConfigNode::boolean_or(const std::string& key, bool fallback) const {
  auto c = optional_child(key);
  return c ? c->as_bool() : fallback;
}

double ConfigNode::number_in(const std::string& key, double min, double max) const {
  const ConfigNode c = child(key);
  const double v = c.as_number();
  if (v < min || v > max) {
    c.fail(fmt::format("must be between {} and {} (got {})", min, max, c.node_.Scalar()));
  }
  return v;
}

long long ConfigNode::integer_in(const std::string& key, long long min, long long max) const {
  const ConfigNode c = child(key);
  const long long v = c.as_integer();
  if (v < min || v > max) c.fail(fmt::format("must be between {} and {} (got {})", min, max, v));
  return v;
}

double ConfigNode::positive(const std::string& key) const {
  const ConfigNode c = child(key);
  const double v = c.as_number();
  if (!(v > 0)) c.fail(fmt::format("must be > 0 (got {})", c.node_.Scalar()));
  return v;
}

std::string ConfigNode::choice(const std::string& key,
                               std::initializer_list<const char*> choices) const {
  const ConfigNode c = child(key);
  const std::string v = c.as_string();
  for (const char* option : choices) {
    if (v == option) return v;
  }
  c.fail(fmt::format("must be one of {} (got '{}')", join(choices), v));
}

std::string ConfigNode::choice_or(const std::string& key,
                                  std::initializer_list<const char*> choices,
                                  const std::string& fallback) const {
  return has(key) ? choice(key, choices) : fallback;
}

std::filesystem::path ConfigNode::resolve_path(const std::string& written) const {
  const std::filesystem::path p(written);
  return p.is_absolute() ? p : (dir_ / p).lexically_normal();
}

ConfigNode ConfigNode::relative_to(const std::filesystem::path& dir) const {
  ConfigNode copy = *this;
  copy.dir_ = dir;
  return copy;
}

}  // namespace pinhole::drivers
