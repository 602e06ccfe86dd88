#include "pinhole/drivers/config_node.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>

#include <fmt/format.h>

#include "pinhole/drivers/utf8_text.hpp"

namespace pinhole::drivers {

namespace {

// What a value is, quoting a scalar only when `quote` (and then cut short):
// a file that is not config at all must not have its contents in a message.
std::string describe(const YAML::Node& node, bool quote = true) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a mapping";
  if (node.IsSequence()) return "a list";
  if (!quote) return "a text value";
  return fmt::format("'{}'", printable_text(node.Scalar(), 60));
}

// What a mistyped key looks like, as opposed to a line of some other file.
bool looks_like_key_name(const std::string& key) {
  if (key.empty() || key.size() > 64) return false;
  for (const char c : key) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.' || c == ' ';
    if (!ok) return false;
  }
  return true;
}

std::string file_kind(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// A config file's bytes: only a regular file (a FIFO would block, /dev/zero
// never end) of at most kMaxConfigFileBytes. Opened without blocking, then
// checked through the descriptor, so what is checked is what is read.
std::string read_config_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  const int fd = ::open(name.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    throw ConfigError(name, 0, 0, "",
                      errno == ENOENT ? "no such file" : fmt::format("cannot open file ({})", std::strerror(errno)));
  }
  struct FdCloser {
    int fd;
    ~FdCloser() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw ConfigError(name, 0, 0, "", fmt::format("cannot read file ({})", std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) {
    throw ConfigError(name, 0, 0, "", fmt::format("is {}; config files must be regular files", file_kind(st.st_mode)));
  }
  if (static_cast<std::uint64_t>(st.st_size) > kMaxConfigFileBytes) {
    throw ConfigError(name, 0, 0, "", fmt::format("is {} bytes; config files are at most {} bytes", st.st_size,
                                                  kMaxConfigFileBytes));
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  // One byte more than the size said: a file that grew meanwhile is refused, not cut.
  text.resize(text.size() + 1);
  for (;;) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw ConfigError(name, 0, 0, "", fmt::format("cannot read file ({})", std::strerror(errno)));
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
    if (got == text.size()) throw ConfigError(name, 0, 0, "", "grew while it was read");
  }
  text.resize(got);
  return text;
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
  ConfigNode node = parse(read_config_file(path), path.string());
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
  if (!root.IsMap()) node.fail(fmt::format("top level must be a mapping (got {})", describe(root, false)));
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
    if (const auto fault = find_text_fault(key)) {
      fail_at(key_node.Mark(), path_, fmt::format("has a key that is not UTF-8 text ({})", fault->what));
    }
    if (!allowed_set.count(key) && !looks_like_key_name(key)) {
      // Not quoted: a file that is no config at all (named by mistake) must not have its lines in a message.
      fail_at(key_node.Mark(), path_, fmt::format("has a key that is not a known key name (expected one of: {})",
                                                  join(allowed)));
    }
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
    fail(fmt::format("must be a number (got '{}')", printable_text(text, 60)));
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
    fail(fmt::format("must be an integer (got '{}')", printable_text(text, 60)));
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
  // Text goes on into JSON reports and OME-XML, which can hold only this.
  if (const auto fault = find_text_fault(node_.Scalar())) {
    fail(fmt::format("must be UTF-8 text without control characters ({} at byte {})", fault->what, fault->offset));
  }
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

ConfigNode ConfigNode::with_document(YAML::Node document) const {
  return ConfigNode(std::move(document), source_, "", dir_, node_.Mark());
}

}  // namespace pinhole::drivers
