#include "drivebench/config/deployment.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "drivebench/config/config.hpp"

namespace drivebench::config {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string>& standard_components() {
  static const std::vector<std::string> names{"plant", "estimator", "controller", "loadgen", "logger", "telemetry"};
  return names;
}

bool is_standard(const std::string& name) {
  const auto& s = standard_components();
  return std::find(s.begin(), s.end(), name) != s.end();
}

bool valid_ipv4(const std::string& a) {
  int parts = 0;
  std::size_t i = 0;
  while (i <= a.size()) {
    const std::size_t j = a.find('.', i);
    const std::string p = a.substr(i, j == std::string::npos ? std::string::npos : j - i);
    if (p.empty() || p.size() > 3 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) > 255) return false;
    ++parts;
    if (j == std::string::npos) break;
    i = j + 1;
  }
  return parts == 4;
}

std::vector<std::string> string_list(const Node& n, const std::string& key) {
  std::vector<std::string> out;
  const YAML::Node v = n.yaml()[key];
  if (!v.IsSequence()) n.fail(key, "must be a list of strings");
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsScalar()) n.fail(key + "[" + std::to_string(i) + "]", "must be a string");
    out.push_back(v[i].Scalar());
  }
  return out;
}

DeployedComponent parse_component(const Node& parent, const std::string& name, const YAML::Node& value) {
  DeployedComponent c;
  c.name = name;
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-_") != std::string::npos)
    parent.fail(name, "component names are lower-case letters, digits, '-' and '_'");
  if (value && !value.IsNull()) {
    if (!value.IsMap()) parent.fail(name, "must be a mapping (restart, max_restarts, command, args, identity) or empty");
    const Node n = parent.child(name);
    if (n.has("command")) {
      c.command = string_list(n, "command");
      if (c.command.empty()) n.fail("command", "must not be empty");
      if (!fs::path(c.command[0]).is_absolute()) n.fail("command", "the program must be an absolute path (it is started directly, not through a shell)");
    }
    if (n.has("args")) c.args = string_list(n, "args");
    if (n.has("identity")) {
      if (!n.has("command")) n.fail("identity", "only a component with a `command` names its identity (a drivebench component authenticates as '" + name + "')");
      c.identity = n.required_string("identity");
      if (c.identity.empty() || c.identity.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-_.") != std::string::npos)
        n.fail("identity", "must be a plain identity name like plant (certificate <security.dir>/<identity>.cert.pem), or none");
    }
    const auto r = n.choice("restart", "never", {"never", "on-failure", "always"});
    c.restart = r == "never" ? RestartPolicy::Never : r == "on-failure" ? RestartPolicy::OnFailure : RestartPolicy::Always;
    c.max_restarts = n.integer("max_restarts", c.max_restarts, 0, 1000);
    n.finish();
  }
  if (c.identity.empty()) c.identity = name;
  if (!is_standard(name) && c.command.empty()) {
    std::string known;
    for (const auto& s : standard_components()) known += (known.empty() ? "" : ", ") + s;
    parent.fail(name, "not a drivebench component (" + known + "); another process needs a `command`");
  }
  return c;
}

}  // namespace

const char* to_string(RestartPolicy p) {
  switch (p) {
    case RestartPolicy::Never: return "never";
    case RestartPolicy::OnFailure: return "on-failure";
    case RestartPolicy::Always: return "always";
  }
  return "?";
}

const DeployedHost* Deployment::host(const std::string& n) const {
  for (const auto& h : hosts)
    if (h.name == n) return &h;
  return nullptr;
}

std::vector<std::string> Deployment::peers() const {
  // The telemetry component is a monitor: the plant never waits for it.
  std::vector<std::string> names;
  for (const auto& h : hosts)
    for (const auto& c : h.components)
      if (c.standard() && c.name != "plant" && c.name != "telemetry") names.push_back(c.name);
  return names;
}

Deployment load_deployment(const std::string& path) {
  Deployment d;
  d.file = fs::absolute(path).lexically_normal().string();
  const Node root = Node::load_file(path);
  const std::string base = directory_of(d.file);
  d.name = root.string("name", fs::path(path).stem().string());
  if (d.name.empty() || d.name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.") != std::string::npos)
    root.fail("name", "must be letters, digits, '-', '_' or '.' (it names files and systemd units)");
  d.scenario = resolve_path(base, root.required_string("scenario"));
  d.domain = root.integer("domain", d.domain, 0, 232);
  d.mode = root.choice("mode", "", {"", "lockstep", "realtime"});
  // An hour covers any host that boots slowly; beyond it a component would wait for ever in practice.
  d.ready_timeout = root.number("ready_timeout", d.ready_timeout, {0.0, 3600.0, true, false});
  // `security: false`, or the PKI of tools/security/make-pki.sh: {dir (relative to the manifest), governance}.
  if (root.has("security")) {
    d.security_from_manifest = true;
    const YAML::Node sec = root.yaml()["security"];
    if (sec.IsMap()) {
      d.security = parse_security(root.child("security"), base);
    } else if (bool on = true; sec.IsScalar() && YAML::convert<bool>::decode(sec, on) && !on) {
      // off: the deployment's word wins over the scenario's (DRIVEBENCH_SECURITY_DIR=off)
    } else {
      root.fail("security", "must be false or a mapping {dir: DIR, governance: loop-open | loop-sign | encrypt-all} "
                            "(DIR made by tools/security/make-pki.sh; got '" + (sec.IsScalar() ? sec.Scalar() : std::string("a list")) + "')");
    }
  }

  const Node hosts = root.child("hosts");
  if (hosts.yaml().size() == 0) root.fail("hosts", "must name at least one host");
  std::map<std::string, std::string> placed;  // component -> host
  for (const auto& kv : hosts.yaml()) {
    DeployedHost h;
    h.name = kv.first.as<std::string>();
    if (h.name.empty() || h.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789-_") != std::string::npos)
      hosts.fail(h.name, "host names are lower-case letters, digits, '-' and '_'");
    const Node hn = hosts.child(h.name);
    h.address = hn.string("address", "");
    if (!h.address.empty() && !valid_ipv4(h.address)) hn.fail("address", "must be an IPv4 address like 192.168.1.10 (got '" + h.address + "')");
    if (!hn.has("components")) hn.fail("components", "missing (the list or mapping of the components this host runs)");
    const YAML::Node comps = hn.yaml()["components"];
    // `components: [a, b]` (defaults) or `components: {a: {restart: on-failure}, b: }`.
    YAML::Node as_map(YAML::NodeType::Map);
    if (comps.IsSequence()) {
      std::set<std::string> listed;
      for (std::size_t i = 0; i < comps.size(); ++i) {
        if (!comps[i].IsScalar()) hn.fail("components[" + std::to_string(i) + "]", "must be a component name");
        if (!listed.insert(comps[i].Scalar()).second) hn.fail("components[" + std::to_string(i) + "]", "'" + comps[i].Scalar() + "' is listed twice");
        as_map[comps[i].Scalar()] = YAML::Node();
      }
    } else if (comps.IsMap()) {
      as_map = comps;
    } else {
      hn.fail("components", "must be a list of component names or a mapping name -> {restart, max_restarts, command, args}");
    }
    if (as_map.size() == 0) hn.fail("components", "must name at least one component");
    const Node cn(as_map, hn.file(), hn.key_path("components"));
    for (const auto& c : as_map) {
      const std::string name = c.first.as<std::string>();
      if (auto it = placed.find(name); it != placed.end())
        cn.fail(name, "already placed on host '" + it->second + "' (a component runs on one host)");
      placed[name] = h.name;
      h.components.push_back(parse_component(cn, name, c.second));
    }
    hn.finish();
    // The plant starts last: it waits for every peer to be ready anyway.
    std::stable_partition(h.components.begin(), h.components.end(), [](const DeployedComponent& c) { return c.name != "plant"; });
    d.hosts.push_back(h);
  }
  hosts.finish();

  // Secured: no shared memory. Fast DDS 2.9 makes its segments readable by
  // every local user (mode 0644 whatever the umask), outside DDS Security.
  const bool secured = d.security_from_manifest && d.security.enabled;
  d.transport = root.choice("transport", d.hosts.size() > 1 || secured ? "udpv4" : "shm", {"shm", "udpv4", "auto"});
  if (d.transport == "shm" && secured)
    root.fail("transport", "shm is refused with security: Fast DDS 2.9 creates its shared-memory segments in /dev/shm readable by every "
                           "local user (mode 0644, whatever the umask), so the loop samples would be open to them; use udpv4 (the default with security)");
  if (d.transport == "shm" && d.hosts.size() > 1)
    root.fail("transport", "shm does not cross hosts (the manifest has " + std::to_string(d.hosts.size()) + "); use udpv4 or auto");
  if (auto dn = root.optional_child("discovery")) {
    const auto kind = dn->choice("kind", "simple", {"simple", "server"});
    if (kind == "server") {
      d.discovery.kind = Discovery::Kind::Server;
      d.discovery.host = dn->required_string("host");
      const DeployedHost* sh = d.host(d.discovery.host);
      if (!sh) dn->fail("host", "'" + d.discovery.host + "' is not one of the manifest's hosts");
      d.discovery.address = dn->string("address", !sh->address.empty() ? sh->address : d.hosts.size() == 1 ? "127.0.0.1" : "");
      if (d.discovery.address.empty()) dn->fail("address", "missing (and host '" + sh->name + "' has no address)");
      if (!valid_ipv4(d.discovery.address)) dn->fail("address", "must be an IPv4 address (got '" + d.discovery.address + "')");
      d.discovery.port = dn->integer("port", d.discovery.port, 1, 65535);
      d.discovery.id = dn->integer("id", d.discovery.id, 0, 255);
      d.discovery.binary = dn->string("binary", d.discovery.binary);
      if (!fs::path(d.discovery.binary).is_absolute()) dn->fail("binary", "must be an absolute path (it is started directly, not through a shell)");
    }
    dn->finish();
  }
  if (d.transport != "shm" && d.discovery.kind == Discovery::Kind::Simple && d.hosts.size() > 1)
    for (const auto& h : d.hosts)
      if (h.address.empty()) hosts.fail(h.name + ".address", "missing: every host of a several-host deployment needs its address");
  d.qos_file = resolve_path(base, root.string("qos", d.transport == "udpv4" ? "../config/qos/drivebench-udp.xml" : "../config/qos/drivebench.xml"));
  if (!fs::exists(d.qos_file)) root.fail("qos", d.qos_file + ": no such profiles file");
  if (root.has("out")) d.out = resolve_path(base, root.required_string("out"));
  if (auto env = root.optional_child("environment")) {
    for (const auto& kv : env->yaml()) {
      const std::string k = kv.first.as<std::string>();
      if (k.empty() || k.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") != std::string::npos)
        env->fail(k, "environment variable names are upper-case letters, digits and '_'");
      if (k == "DRIVEBENCH_PEERS" || k == "DRIVEBENCH_DOMAIN" || k == "DRIVEBENCH_QOS_FILE" || k == "DRIVEBENCH_QOS_PARTICIPANT" ||
          k == "DRIVEBENCH_SECURITY_DIR" || k == "DRIVEBENCH_SECURITY_GOVERNANCE" || k == "DRIVEBENCH_IDENTITY")
        env->fail(k, "set by launch from the manifest (use the manifest's keys instead: domain, qos, security, a component's identity)");
      d.environment[k] = env->string(k, "");
    }
    env->finish();
  }
  root.finish();
  ScenarioConfig scenario;
  try {
    scenario = load_scenario(d.scenario);
  } catch (const ConfigError& e) {
    throw ConfigError(std::string(e.what()) + " (scenario named by " + d.file + ": scenario)");
  }
  if (!d.security_from_manifest) d.security = scenario.security;
  if (d.security.enabled) {
    const std::string where = d.security_from_manifest ? d.file + ": security" : d.scenario + ": security (no `security:` in " + d.file + ")";
    // Tried: a server with an identity authenticates, but its clients never match each other's
    // endpoints with Fast DDS 2.9.1 (docs/security.md, "Security with a discovery server").
    if (d.discovery.kind == Discovery::Kind::Server)
      throw ConfigError(where + ": DDS Security with `discovery: {kind: server}` is not supported "
                        "(Fast DDS 2.9.1 matches no secured endpoints through a discovery server; docs/security.md); "
                        "use simple discovery or security: false");
    // Every component's certificate, key and permissions, before anything starts.
    for (const auto& h : d.hosts)
      for (const auto& c : h.components) {
        if (c.identity == "none") continue;
        try {
          (void)security_files(d.security, c.identity);
        } catch (const ConfigError& e) {
          std::string why = e.what();
          if (why.rfind("security: ", 0) == 0) why = why.substr(10);
          throw ConfigError(d.file + ": hosts." + h.name + ".components." + c.name + ": " + why + " (DDS Security is on: " + where + ")");
        }
      }
  }
  return d;
}

}  // namespace drivebench::config
