#include <cctype>
#include <cstdlib>
#include <filesystem>

#include "drivebench/config/config.hpp"

namespace drivebench::config {

namespace fs = std::filesystem;

namespace {

const char* kHint = " (tools/security/make-pki.sh DIR makes the CA, certificates and signed documents)";

bool plain_name(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) return false;
  return true;
}

std::string governance_file(const SecurityConfig& s) { return (fs::path(s.dir) / ("governance-" + s.governance + ".p7s")).string(); }

/// Empty if the directory holds the CA and the governance document, else the reason.
std::string missing_files(const SecurityConfig& s) {
  if (!fs::is_directory(s.dir)) return "'" + s.dir + "' is not a directory" + kHint;
  const std::string ca = (fs::path(s.dir) / "ca.cert.pem").string();
  if (!fs::is_regular_file(ca)) return ca + ": missing CA certificate" + kHint;
  if (!fs::is_regular_file(governance_file(s)))
    return governance_file(s) + ": missing governance document for governance '" + s.governance + "'" + kHint;
  return {};
}

}  // namespace

SecurityConfig parse_security(const Node& n, const std::string& base) {
  SecurityConfig s;
  s.enabled = n.boolean("enabled", true);
  if (n.has("dir")) s.dir = resolve_path(base, n.required_string("dir"));
  s.governance = n.string("governance", s.governance);
  if (!plain_name(s.governance)) n.fail("governance", "must be a plain name like loop-sign (file governance-<name>.p7s in dir)");
  n.finish();
  if (s.enabled) {
    if (s.dir.empty()) n.fail("dir", "required when security is enabled");
    if (const auto why = missing_files(s); !why.empty()) n.fail("dir", why);
  }
  return s;
}

SecurityConfig security_from_environment(SecurityConfig s) {
  if (const char* d = std::getenv("DRIVEBENCH_SECURITY_DIR"); d && *d) {
    if (std::string(d) == "off") {
      s.enabled = false;
    } else {
      s.enabled = true;
      s.dir = fs::absolute(d).lexically_normal().string();
    }
  }
  if (const char* g = std::getenv("DRIVEBENCH_SECURITY_GOVERNANCE"); g && *g) {
    if (!plain_name(g)) throw ConfigError(std::string("DRIVEBENCH_SECURITY_GOVERNANCE: '") + g + "' is not a plain name like loop-sign");
    s.governance = g;
  }
  if (const char* i = std::getenv("DRIVEBENCH_IDENTITY"); i && *i) {
    if (!plain_name(i)) throw ConfigError(std::string("DRIVEBENCH_IDENTITY: '") + i + "' is not a plain identity name like operator");
    s.identity = i;
  }
  if (s.enabled) {
    if (s.dir.empty()) throw ConfigError("security: enabled without a directory (set security.dir or DRIVEBENCH_SECURITY_DIR)");
    if (const auto why = missing_files(s); !why.empty()) throw ConfigError("security: " + why);
  }
  return s;
}

SecurityFiles security_files(const SecurityConfig& s, const std::string& identity) {
  if (!plain_name(identity)) throw ConfigError("security: '" + identity + "' is not a plain identity name");
  const fs::path d(s.dir);
  SecurityFiles f{(d / "ca.cert.pem").string(), governance_file(s), (d / (identity + ".cert.pem")).string(),
                  (d / (identity + ".key.pem")).string(), (d / (identity + ".permissions.p7s")).string()};
  for (const auto* p : {&f.ca, &f.governance, &f.certificate, &f.private_key, &f.permissions})
    if (!fs::is_regular_file(*p)) throw ConfigError("security: identity '" + identity + "': " + *p + ": missing" + kHint);
  return f;
}

}  // namespace drivebench::config
