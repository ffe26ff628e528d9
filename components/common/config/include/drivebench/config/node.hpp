#pragma once
// Strict reading of YAML: every key is checked for type and range, unknown
// keys are refused, and every error names the file and the key path.
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace drivebench::config {

/// "FILE: KEY.PATH: reason" -- the one error type of configuration loading.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Largest file the configuration layer reads (scenario, motor, vehicle, deployment,
/// identification, CSV table): a drive's configuration is a few kB, and the scenario
/// text travels with the run, so anything near this size is a mistake.
inline constexpr std::size_t kMaxConfigFileBytes = 1024 * 1024;
/// Most items of one list (profile points, harmonics, CSV rows, ...): a drive cycle
/// of an hour at one point per 0.1 s stays well inside.
inline constexpr std::size_t kMaxListItems = 100000;

/// The whole text of a configuration file. Refused, with a ConfigError naming
/// the file, before anything is read: a path that is not a regular file (a
/// device such as /dev/zero, a FIFO, a directory) or a file larger than
/// kMaxConfigFileBytes.
std::string read_config_file(const std::string& path);

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_exclusive = false;
  bool max_exclusive = false;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range between(double a, double b) { return {a, b, false, false}; }
};

class Node {
 public:
  Node(YAML::Node node, std::string file, std::string path);
  /// Parses a whole file; missing file or YAML syntax errors are ConfigErrors.
  static Node load_file(const std::string& file);
  static Node load_string(const std::string& text, const std::string& source_name);

  bool has(const std::string& key) const;
  Node child(const std::string& key) const;                 ///< required mapping
  std::optional<Node> optional_child(const std::string& key) const;

  double number(const std::string& key, double fallback, Range range = {}) const;
  double required_number(const std::string& key, Range range = {}) const;
  int integer(const std::string& key, int fallback, int min, int max) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  std::string required_string(const std::string& key) const;
  /// One of `allowed`; the error lists them.
  std::string choice(const std::string& key, const std::string& fallback, const std::vector<std::string>& allowed) const;
  /// A list of [t, value] pairs (at most kMaxListItems).
  std::vector<std::pair<double, double>> pairs(const std::string& key) const;
  /// An optional list of [time, word] pairs, each word one of `allowed`, times strictly increasing.
  std::vector<std::pair<double, std::string>> timed_choices(const std::string& key, const std::vector<std::string>& allowed) const;
  std::vector<int> int_list(const std::string& key, const std::vector<int>& fallback, std::size_t max_items = kMaxListItems) const;
  /// A non-empty list of numbers, each within `range` (at most kMaxListItems).
  std::vector<double> number_list(const std::string& key, const std::vector<double>& fallback, Range range = {}) const;

  /// Refuses keys that were never asked for (typos must not pass silently).
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const;
  const std::string& file() const { return file_; }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const YAML::Node& yaml() const { return node_; }

 private:
  YAML::Node value(const std::string& key) const;  ///< marks the key as known
  double as_number(const YAML::Node& n, const std::string& key) const;
  void check_size(const std::string& key, const YAML::Node& list, std::size_t max_items) const;
  void check_range(const std::string& key, double v, const Range& r) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  // Shared between copies so that finish() on any copy sees every lookup.
  std::shared_ptr<std::set<std::string>> seen_ = std::make_shared<std::set<std::string>>();
};

}  // namespace drivebench::config
