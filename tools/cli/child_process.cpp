#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "command.hpp"

extern char** environ;

namespace drivebench::cli {

namespace fs = std::filesystem;

fs::path bin_dir() { return fs::read_symlink("/proc/self/exe").parent_path(); }

std::string tail(const std::string& file, std::size_t lines) {
  std::ifstream in(file);
  std::vector<std::string> all;
  for (std::string l; std::getline(in, l);) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += "    | " + all[i] + "\n";
  return out;
}

std::string describe(const Child& c) {
  if (!c.exited) return "still running";
  if (WIFEXITED(c.status)) return "exit code " + std::to_string(WEXITSTATUS(c.status));
  if (WIFSIGNALED(c.status)) return std::string("killed by signal ") + strsignal(WTERMSIG(c.status));
  return "unknown status";
}

std::string end_cause(const Child& c) {
  if (c.exited && WIFSIGNALED(c.status)) {
    const char* abbrev = sigabbrev_np(WTERMSIG(c.status));
    return abbrev ? std::string("SIG") + abbrev : "signal " + std::to_string(WTERMSIG(c.status));
  }
  return describe(c);
}

bool failed(const Child& c) { return !c.exited || !WIFEXITED(c.status) || WEXITSTATUS(c.status) != 0; }

pid_t spawn(const std::vector<std::string>& argv, const std::string& log, const std::vector<std::string>& extra_env) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env_store(extra_env);
  // The child stops (SIGTERM) when this process dies, even by SIGKILL
  // (dds::install_stop_handlers), rather than run on as an orphan.
  env_store.push_back("DRIVEBENCH_PARENT_PID=" + std::to_string(getpid()));
  for (char** e = environ; *e; ++e) {
    const std::string kv(*e);
    bool overridden = false;
    for (const auto& x : env_store) overridden = overridden || kv.substr(0, kv.find('=')) == x.substr(0, x.find('='));
    if (!overridden) env_store.push_back(kv);
  }
  std::vector<char*> envp;
  for (auto& kv : env_store) envp.push_back(kv.data());
  envp.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, nullptr, args.data(), envp.data());
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw CommandFailure(1, "cannot start " + argv[0] + ": " + std::strerror(rc));
  return pid;
}

void reap(std::vector<Child>& children, bool block_one) {
  for (auto& c : children) {
    if (c.exited) continue;
    int st = 0;
    const pid_t r = waitpid(c.pid, &st, block_one ? 0 : WNOHANG);
    if (r == c.pid) {
      c.exited = true;
      c.status = st;
    }
    block_one = false;
  }
}

void stop_all(std::vector<Child>& children, const std::string& first) {
  std::vector<Child> one;
  for (auto& c : children)
    if (c.name == first) one.push_back(c);
  stop_all(one);
  for (auto& c : children)
    for (const auto& o : one)
      if (c.name == o.name) c = o;
  stop_all(children);
}

void stop_all(std::vector<Child>& children) {
  for (int sig : {SIGTERM, SIGKILL}) {
    bool any = false;
    for (auto& c : children)
      if (!c.exited) {
        kill(c.pid, sig);
        any = true;
      }
    if (!any) break;
    for (int i = 0; i < 250; ++i) {
      reap(children, false);
      bool all = true;
      for (auto& c : children) all = all && c.exited;
      if (all) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
}

}  // namespace drivebench::cli
