#include "drivebench/config/node.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>

namespace drivebench::config {

namespace {

std::string file_kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a plain file";
}

// Only what stat() says is checked before the file is opened: opening a FIFO
// would block until a writer comes, reading a device could never end.
void check_file(const std::string& path, const struct stat& st) {
  if (!S_ISREG(st.st_mode)) throw ConfigError(path + ": not a regular file (" + file_kind(st.st_mode) + "); give a configuration file");
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxConfigFileBytes)
    throw ConfigError(path + ": file too large: " + std::to_string(st.st_size) + " bytes, configuration files are limited to " +
                      std::to_string(kMaxConfigFileBytes) + " bytes (1 MiB)");
}

}  // namespace

std::string read_config_file(const std::string& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) throw ConfigError(path + ": cannot open file (" + std::strerror(errno) + ")");
  check_file(path, st);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) throw ConfigError(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::string text;
  try {
    // The path may have been replaced since stat(): judge what was opened.
    if (::fstat(fd, &st) != 0) throw ConfigError(path + ": cannot read file (" + std::strerror(errno) + ")");
    check_file(path, st);
    // One byte more than the limit tells a file that grew since fstat().
    text.resize(kMaxConfigFileBytes + 1);
    std::size_t got = 0;
    while (got < text.size()) {
      const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) throw ConfigError(path + ": cannot read file (" + std::strerror(errno) + ")");
      if (n == 0) break;
      got += static_cast<std::size_t>(n);
    }
    if (got > kMaxConfigFileBytes)
      throw ConfigError(path + ": file too large: more than " + std::to_string(kMaxConfigFileBytes) +
                        " bytes, configuration files are limited to " + std::to_string(kMaxConfigFileBytes) + " bytes (1 MiB)");
    text.resize(got);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return text;
}

Node::Node(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

Node Node::load_file(const std::string& file) { return load_string(read_config_file(file), file); }

Node Node::load_string(const std::string& text, const std::string& source_name) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw ConfigError(source_name + ": top level must be a mapping of keys");
    return Node(root, source_name, "");
  } catch (const YAML::Exception& e) {
    throw ConfigError(source_name + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

void Node::fail(const std::string& key, const std::string& reason) const {
  throw ConfigError(file_ + ": " + (key.empty() ? (path_.empty() ? std::string("(top level)") : path_) : key_path(key)) + ": " + reason);
}

bool Node::has(const std::string& key) const {
  seen_->insert(key);
  return node_.IsMap() && node_[key] && !node_[key].IsNull();
}

YAML::Node Node::value(const std::string& key) const {
  seen_->insert(key);
  if (!node_.IsMap()) fail("", "must be a mapping");
  return node_[key];
}

Node Node::child(const std::string& key) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) fail(key, "missing required section");
  if (!n.IsMap()) fail(key, "must be a mapping of keys");
  return Node(n, file_, key_path(key));
}

std::optional<Node> Node::optional_child(const std::string& key) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return std::nullopt;
  if (!n.IsMap()) fail(key, "must be a mapping of keys");
  return Node(n, file_, key_path(key));
}

double Node::as_number(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar()) fail(key, "must be a number");
  double v = 0.0;
  if (!YAML::convert<double>::decode(n, v)) fail(key, "must be a number (got '" + n.Scalar() + "')");
  // yaml-cpp accepts ".nan"/".inf": no configuration value may be non-finite.
  if (!std::isfinite(v)) fail(key, "must be a finite number (got '" + n.Scalar() + "')");
  return v;
}

void Node::check_size(const std::string& key, const YAML::Node& list, std::size_t max_items) const {
  if (list.size() > max_items)
    fail(key, "too many items: " + std::to_string(list.size()) + ", at most " + std::to_string(max_items));
}

void Node::check_range(const std::string& key, double v, const Range& r) const {
  const bool low = r.min_exclusive ? !(v > r.min) : !(v >= r.min);
  const bool high = r.max_exclusive ? !(v < r.max) : !(v <= r.max);
  if (low || high) {
    std::ostringstream os;
    os << "out of range: " << v << " is not in " << (r.min_exclusive ? "(" : "[") << r.min << ", " << r.max
       << (r.max_exclusive ? ")" : "]");
    fail(key, os.str());
  }
}

double Node::number(const std::string& key, double fallback, Range range) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return fallback;
  const double v = as_number(n, key);
  check_range(key, v, range);
  return v;
}

double Node::required_number(const std::string& key, Range range) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) fail(key, "missing required number");
  const double v = as_number(n, key);
  check_range(key, v, range);
  return v;
}

int Node::integer(const std::string& key, int fallback, int min, int max) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return fallback;
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) fail(key, "must be an integer (got '" + (n.IsScalar() ? n.Scalar() : std::string("a non-scalar")) + "')");
  if (v < min || v > max) fail(key, "out of range: " + std::to_string(v) + " is not in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return static_cast<int>(v);
}

bool Node::boolean(const std::string& key, bool fallback) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return fallback;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key, "must be true or false");
  return v;
}

std::string Node::string(const std::string& key, const std::string& fallback) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return fallback;
  if (!n.IsScalar()) fail(key, "must be a string");
  return n.Scalar();
}

std::string Node::required_string(const std::string& key) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) fail(key, "missing required string");
  if (!n.IsScalar()) fail(key, "must be a string");
  return n.Scalar();
}

std::string Node::choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed) const {
  const std::string v = string(key, fallback);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + v + "' is not one of: " + list);
}

std::vector<std::pair<double, double>> Node::pairs(const std::string& key) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) fail(key, "missing required list of [time, value] pairs");
  if (!n.IsSequence() || n.size() == 0) fail(key, "must be a non-empty list of [time, value] pairs");
  check_size(key, n, kMaxListItems);
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsSequence() || n[i].size() != 2) fail(item, "must be a [time, value] pair");
    out.emplace_back(as_number(n[i][0], item), as_number(n[i][1], item));
    if (i > 0 && !(out[i].first > out[i - 1].first)) fail(item, "times must be strictly increasing");
  }
  return out;
}

std::vector<std::pair<double, std::string>> Node::timed_choices(const std::string& key, const std::vector<std::string>& allowed) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return {};
  if (!n.IsSequence()) fail(key, "must be a list of [time, word] pairs");
  check_size(key, n, kMaxListItems);
  std::string words;
  for (const auto& a : allowed) words += (words.empty() ? "" : ", ") + a;
  std::vector<std::pair<double, std::string>> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsSequence() || n[i].size() != 2 || !n[i][1].IsScalar()) fail(item, "must be a [time, word] pair (words: " + words + ")");
    const double t = as_number(n[i][0], item);
    if (t < 0.0) fail(item, "time must be >= 0");
    const std::string w = n[i][1].Scalar();
    bool known = false;
    for (const auto& a : allowed) known = known || a == w;
    if (!known) fail(item, "'" + w + "' is not one of " + words);
    if (!out.empty() && !(t > out.back().first)) fail(item, "times must be strictly increasing");
    out.emplace_back(t, w);
  }
  return out;
}

std::vector<int> Node::int_list(const std::string& key, const std::vector<int>& fallback, std::size_t max_items) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return fallback;
  if (!n.IsSequence()) fail(key, "must be a list of integers");
  check_size(key, n, max_items);
  std::vector<int> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    int v = 0;
    if (!n[i].IsScalar() || !YAML::convert<int>::decode(n[i], v)) fail(key + "[" + std::to_string(i) + "]", "must be an integer");
    out.push_back(v);
  }
  return out;
}

std::vector<double> Node::number_list(const std::string& key, const std::vector<double>& fallback, Range range) const {
  YAML::Node n = value(key);
  if (!n || n.IsNull()) return fallback;
  if (!n.IsSequence() || n.size() == 0) fail(key, "must be a non-empty list of numbers");
  check_size(key, n, kMaxListItems);
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = key + "[" + std::to_string(i) + "]";
    const double v = as_number(n[i], item);
    check_range(item, v, range);
    out.push_back(v);
  }
  return out;
}

void Node::finish() const {
  if (!node_.IsMap()) return;
  for (const auto& kv : node_) {
    const std::string k = kv.first.as<std::string>();
    if (!seen_->count(k)) {
      std::string known;
      for (const auto& s : *seen_) known += (known.empty() ? "" : ", ") + s;
      fail(k, "unknown key (known keys here: " + known + ")");
    }
  }
}

}  // namespace drivebench::config
