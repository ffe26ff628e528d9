#pragma once
// What one host of a deployment manifest runs: the processes with their
// arguments, environment and restart policy. `drivebench launch` starts and
// supervises them; `drivebench deploy systemd` writes them as units.
#include <filesystem>
#include <string>
#include <vector>

#include "drivebench/config/deployment.hpp"

namespace drivebench::cli {

struct PlannedProcess {
  std::string name;                  ///< component name, or "discovery-server"
  std::vector<std::string> argv;     ///< argv[0] absolute
  config::RestartPolicy restart = config::RestartPolicy::Never;
  int max_restarts = 0;
  bool discovery_server = false;     ///< infrastructure: stopped when the components are done
  std::vector<std::string> env;      ///< "K=V" of this process only (after the host's): DRIVEBENCH_IDENTITY
};

struct HostPlan {
  std::string host;
  std::string profiles_file;         ///< generated profiles (DRIVEBENCH_QOS_FILE), absolute
  std::string run_file;              ///< the logger's --out (absolute; empty if no logger here)
  std::vector<std::string> env;      ///< "K=V" for every process of the host (DDS Security: DRIVEBENCH_SECURITY_DIR, _GOVERNANCE)
  std::vector<PlannedProcess> processes;  ///< start order: discovery server, components, plant last
};

/// Loads the manifest; a configuration error becomes CommandFailure(2, "configuration error: ...").
config::Deployment load_manifest(const std::string& path);
/// The host to run: `requested`, or the only one; CommandFailure(2) naming the choices otherwise.
std::string choose_host(const config::Deployment& d, const std::string& requested);
/// The plan of `host`; writes the generated profiles file into `dir` (created).
/// `bin` holds the drivebench-* binaries.
/// The environment of one process: the host's, then its own.
std::vector<std::string> process_env(const HostPlan& plan, const PlannedProcess& p);
HostPlan plan_host(const config::Deployment& d, const std::string& host, const std::filesystem::path& dir, const std::filesystem::path& bin);

}  // namespace drivebench::cli
