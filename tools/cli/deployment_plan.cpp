#include "deployment_plan.hpp"

#include <fstream>
#include <sstream>

#include "command.hpp"
#include "drivebench/config/config.hpp"
#include "drivebench/dds/deployment_profiles.hpp"

namespace drivebench::cli {

namespace fs = std::filesystem;

config::Deployment load_manifest(const std::string& path) {
  try {
    return config::load_deployment(path);
  } catch (const config::ConfigError& e) {
    throw CommandFailure(2, std::string("configuration error: ") + e.what());
  }
}

std::string choose_host(const config::Deployment& d, const std::string& requested) {
  std::string names;
  for (const auto& h : d.hosts) names += (names.empty() ? "" : ", ") + h.name;
  if (requested.empty()) {
    if (d.hosts.size() == 1) return d.hosts.front().name;
    throw CommandFailure(2, d.file + ": the manifest has several hosts (" + names + "); say which with --host");
  }
  if (!d.host(requested)) throw CommandFailure(2, d.file + ": hosts: no host named '" + requested + "' (hosts: " + names + ")");
  return requested;
}

std::vector<std::string> process_env(const HostPlan& plan, const PlannedProcess& p) {
  std::vector<std::string> env = plan.env;
  env.insert(env.end(), p.env.begin(), p.env.end());
  return env;
}

HostPlan plan_host(const config::Deployment& d, const std::string& host, const fs::path& dir, const fs::path& bin) {
  const config::DeployedHost* h = d.host(host);
  HostPlan plan;
  plan.host = host;
  fs::create_directories(dir);
  plan.profiles_file = fs::absolute(dir / "profiles.xml").lexically_normal().string();
  {
    std::string xml;
    try {
      xml = dds::deployment_profiles_xml(d);
    } catch (const config::ConfigError& e) {
      throw CommandFailure(2, std::string("configuration error: ") + e.what());
    }
    std::ofstream out(plan.profiles_file);
    out << xml;
    if (!out) throw CommandFailure(1, "cannot write " + plan.profiles_file);
  }

  std::string peers;
  for (const auto& p : d.peers()) peers += (peers.empty() ? "" : ",") + p;
  plan.env = {"DRIVEBENCH_PEERS=" + peers, "DRIVEBENCH_DOMAIN=" + std::to_string(d.domain), "DRIVEBENCH_QOS_FILE=" + plan.profiles_file,
              std::string("DRIVEBENCH_QOS_PARTICIPANT=") + dds::kDeploymentParticipant};
  for (const auto& [k, v] : d.environment) plan.env.push_back(k + "=" + v);
  // DDS Security: the manifest's word (or the scenario's, validated by load_deployment) for
  // every process, so that neither the scenario nor the launching shell decides it differently.
  if (d.security.enabled) {
    plan.env.push_back("DRIVEBENCH_SECURITY_DIR=" + d.security.dir);
    plan.env.push_back("DRIVEBENCH_SECURITY_GOVERNANCE=" + d.security.governance);
  } else if (d.security_from_manifest) {
    plan.env.push_back("DRIVEBENCH_SECURITY_DIR=off");
  }

  if (d.discovery.kind == config::Discovery::Kind::Server && d.discovery.host == host)
    plan.processes.push_back({"discovery-server", dds::discovery_server_argv(d.discovery), config::RestartPolicy::OnFailure, 3, true, {}});
  for (const auto& c : h->components) {
    PlannedProcess p{c.name, {}, c.restart, c.max_restarts, false, {}};
    // Each component authenticates as its own identity (its certificate checked by load_deployment).
    if (d.security.enabled && c.identity != "none") p.env.push_back("DRIVEBENCH_IDENTITY=" + c.identity);
    if (c.standard()) {
      p.argv = {(bin / ("drivebench-" + c.name)).string(), "--config", d.scenario};
      std::ostringstream t;  // the manifest's ready_timeout: discovery across hosts or through a server takes seconds
      t << d.ready_timeout;
      p.argv.insert(p.argv.end(), {"--ready-timeout", t.str()});
      if (!d.mode.empty()) p.argv.insert(p.argv.end(), {"--mode", d.mode});
      if (c.name == "logger") {
        plan.run_file = d.out.empty() ? fs::absolute(dir / "run.h5").lexically_normal().string() : d.out;
        p.argv.insert(p.argv.end(), {"--out", plan.run_file});
      }
    } else {
      p.argv = c.command;
    }
    p.argv.insert(p.argv.end(), c.args.begin(), c.args.end());
    plan.processes.push_back(p);
  }
  return plan;
}

}  // namespace drivebench::cli
