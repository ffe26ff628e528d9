#pragma once
// The Fast DDS side of a deployment manifest: the participant profile that
// gives one host its transport and discovery, written into a copy of the
// manifest's profiles file (the processes load one file: DRIVEBENCH_QOS_FILE).
#include <string>
#include <vector>

#include "drivebench/config/deployment.hpp"

namespace drivebench::dds {

/// Name of the generated participant profile (DRIVEBENCH_QOS_PARTICIPANT).
inline constexpr const char* kDeploymentParticipant = "deployment.participant";

/// The base profiles file of `d` with the participant profile
/// kDeploymentParticipant added: shm / auto keep the transports of the base
/// file's `drivebench.participant` (shared memory within a host, UDP between
/// hosts; Fast DDS's built-in ones when it names none), udpv4 uses UDPv4 only;
/// a discovery server makes every participant its CLIENT (no multicast discovery).
/// Throws config::ConfigError when the base file cannot be read or has no </profiles>.
std::string deployment_profiles_xml(const config::Deployment& d);

/// argv of the discovery server (`fast-discovery-server -i ID -l ADDRESS -p PORT`),
/// the binary itself so that its PID is the server's.
std::vector<std::string> discovery_server_argv(const config::Discovery& s);

/// GUID prefix of `fast-discovery-server -i id`: 44.53.<id>.5f.45.50.52.4f.53.49.4d.41.
std::string discovery_server_prefix(int id);

}  // namespace drivebench::dds
