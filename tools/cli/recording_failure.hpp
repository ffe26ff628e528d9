#pragma once
// What `drivebench run` says when the logger could not write the run file (exit code
// dds::kExitRecording). The logger's own log may be empty then: it lies on the same full
// filesystem, so the free space is measured here.
#include <sys/statvfs.h>

#include <filesystem>
#include <string>

namespace drivebench::cli {

inline std::string recording_failure(const std::string& out) {
  std::string why = "the logger's recording failed: " + out + " keeps the rows of its last flush";
  const std::string dir = std::filesystem::absolute(out).parent_path().string();
  struct statvfs fs {};
  if (::statvfs(dir.c_str(), &fs) == 0) {
    const unsigned long long free_bytes = static_cast<unsigned long long>(fs.f_bavail) * fs.f_frsize;
    why += free_bytes < (1u << 20) ? "; the filesystem of " + dir + " is full (" + std::to_string(free_bytes) + " bytes free)"
                                   : "; the cause is in the logger's FAULT status and event 30 (a failed write)";
  }
  return why;
}

}  // namespace drivebench::cli
