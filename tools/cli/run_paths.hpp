#pragma once
// Where run artefacts go: runs/<UTC timestamp>/run.h5 unless --out says otherwise.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <string>

namespace drivebench::cli {

inline std::string default_run_file() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  std::string dir = std::string("runs/") + buf;
  // Two runs in the same second get distinct folders.
  for (int i = 1; std::filesystem::exists(dir); ++i) dir = std::string("runs/") + buf + "-" + std::to_string(i);
  return dir + "/run.h5";
}

inline void make_parent_dir(const std::string& file) {
  const auto parent = std::filesystem::path(file).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

}  // namespace drivebench::cli
