#pragma once
// Deployment manifests (deploy/*.yaml): which components run on which host,
// the DDS domain, the transport, the discovery and the restart policy of each
// process. Read by `drivebench launch` and `drivebench deploy systemd`.
#include <map>
#include <string>
#include <vector>

#include "drivebench/config/config.hpp"

namespace drivebench::config {

enum class RestartPolicy { Never, OnFailure, Always };

struct DeployedComponent {
  std::string name;                    ///< plant, estimator, ... or any name with a `command`
  std::vector<std::string> command;    ///< empty: build/bin/drivebench-<name> with the scenario's arguments
  std::vector<std::string> args;       ///< extra arguments after the standard ones
  RestartPolicy restart = RestartPolicy::Never;
  int max_restarts = 3;                ///< on-failure / always: restarts before giving up
  /// DDS Security identity (a `command` component's `identity:`; a standard one's is its name);
  /// "none": not a DDS participant (no certificate needed).
  std::string identity;
  bool standard() const { return command.empty(); }
};

struct DeployedHost {
  std::string name;
  std::string address;                 ///< IPv4 address (optional on a one-host deployment)
  std::vector<DeployedComponent> components;  ///< in start order (the plant is started last)
};

struct Discovery {
  enum class Kind { Simple, Server } kind = Kind::Simple;
  std::string host;                    ///< server: the host it runs on (launched there)
  std::string address;                 ///< server: IPv4 address it listens on
  int port = 11811;
  int id = 0;                          ///< fast-discovery-server -i ID (0..255), fixes its GUID prefix
  std::string binary = "/usr/bin/fast-discovery-server";
};

struct Deployment {
  std::string file;                    ///< absolute path of the manifest
  std::string name;
  std::string scenario;                ///< absolute path of the scenario file
  int domain = 0;
  std::string mode;                    ///< "" (the scenario's), lockstep or realtime
  /// shm: one host, shared memory (+ data-sharing) between its processes;
  /// udpv4: UDP only, data-sharing off (hosts, or network namespaces of one machine);
  /// auto: Fast DDS's built-in transports, shared memory within a host and UDP between hosts.
  std::string transport = "shm";
  Discovery discovery;
  /// DDS Security of every process: the manifest's `security:` (false, or {dir, governance})
  /// when given, else the scenario's. With it on, each component authenticates as its identity.
  SecurityConfig security;
  bool security_from_manifest = false; ///< the manifest said on or off (its word wins over the scenario's)
  std::string qos_file;                ///< base profiles (absolute); default by transport
  std::string out;                     ///< logger's run file (absolute); empty: in the launch directory
  double ready_timeout = 30.0;         ///< s, --ready-timeout of every component
  std::map<std::string, std::string> environment;  ///< extra variables for every process
  std::vector<DeployedHost> hosts;     ///< in manifest order

  const DeployedHost* host(const std::string& name) const;
  /// Every non-plant standard component of the whole deployment that the plant waits for (DRIVEBENCH_PEERS).
  std::vector<std::string> peers() const;
};

/// Reads and validates a manifest; every problem is a ConfigError naming the
/// file and the key ("deploy/x.yaml: hosts.a.components.foo: ...").
/// The scenario is loaded too, so its errors surface before anything starts.
Deployment load_deployment(const std::string& path);

const char* to_string(RestartPolicy p);

}  // namespace drivebench::config
