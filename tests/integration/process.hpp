#pragma once
// Runs a command for a test and captures its exit code and output.
#include <string>
#include <vector>

namespace drivebench::testing {

struct ProcessResult {
  int exit_code = -1;   ///< -1 if killed by a signal
  std::string output;   ///< stdout and stderr together
};

ProcessResult run_process(const std::vector<std::string>& argv, const std::vector<std::string>& env = {});
std::string bin(const std::string& name);     ///< path of a built binary
std::string source(const std::string& rel);   ///< path in the source tree
std::string temp_dir(const std::string& name);  ///< fresh directory under the test's temp root
void write_file(const std::string& path, const std::string& text);
std::string read_file(const std::string& path);

}  // namespace drivebench::testing
