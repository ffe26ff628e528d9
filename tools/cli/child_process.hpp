#pragma once
// Component processes started by the CLI (`drivebench run`, `identify --launch-plant`).
#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace drivebench::cli {

struct Child {
  std::string name;
  pid_t pid = -1;
  int status = 0;
  bool exited = false;
  std::string log;
};

/// Directory of the running drivebench binary (the component binaries sit next to it).
std::filesystem::path bin_dir();
/// Starts argv[0] with stdout and stderr into `log`; `extra_env` ("K=V") overrides the environment.
/// Throws CommandFailure when the process cannot be started.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log, const std::vector<std::string>& extra_env);
/// Collects exit statuses; with block_one, waits for the first unfinished child.
void reap(std::vector<Child>& children, bool block_one);
/// Sends SIGTERM, then SIGKILL, to children still running (5 s each).
void stop_all(std::vector<Child>& children);
/// The same for the child named `first` alone, before the others: `drivebench run`
/// stops the plant first, so that no other component's end trips it.
void stop_all(std::vector<Child>& children, const std::string& first);
std::string describe(const Child& c);
/// How a child ended, in a report's words: "SIGKILL", "exit code 5".
std::string end_cause(const Child& c);
bool failed(const Child& c);
/// The last `lines` lines of a file, indented for a report.
std::string tail(const std::string& file, std::size_t lines);

}  // namespace drivebench::cli
