#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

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

bool holds_private_key(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string head(64 * 1024, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head.find("PRIVATE KEY-----") != std::string::npos;
}

/// A private key in the runtime directory that is no identity's own, i.e. not
/// `<identity>.key.pem` beside its `<identity>.cert.pem`: above all the CA's,
/// with which any process reading the directory could sign any identity.
/// Empty if there is none, else the reason.
std::string foreign_private_key(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (!e.is_regular_file(ec)) continue;
    const std::string name = e.path().filename().string();
    const std::string key_suffix = ".key.pem";
    const bool identity_key = name.size() > key_suffix.size() && name.compare(name.size() - key_suffix.size(), key_suffix.size(), key_suffix) == 0 &&
                              name != "ca" + key_suffix &&
                              fs::is_regular_file(dir / (name.substr(0, name.size() - key_suffix.size()) + ".cert.pem"), ec);
    if (identity_key) continue;
    const std::string what = name == "ca" + key_suffix ? "the CA's private key" : "a private key of no identity here (no certificate of that name beside it)";
    if (name == "ca" + key_suffix || holds_private_key(e.path()))
      return e.path().string() + ": " + what + " in the runtime security directory: any process that reads the directory could sign itself "
             "any identity with a CA key. Move it out (tools/security/make-pki.sh keeps the CA key in OUTDIR-ca)";
  }
  return {};
}

/// Empty if the directory holds the CA and the governance document and no
/// foreign private key, else the reason.
std::string missing_files(const SecurityConfig& s) {
  if (!fs::is_directory(s.dir)) return "'" + s.dir + "' is not a directory" + kHint;
  if (auto why = foreign_private_key(s.dir); !why.empty()) return why;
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
  // A key that its group or others may read is every local user's identity.
  constexpr auto others = fs::perms::group_all | fs::perms::others_all;
  if (const auto mode = fs::status(f.private_key).permissions(); (mode & others) != fs::perms::none) {
    char octal[8];
    std::snprintf(octal, sizeof octal, "%04o", static_cast<unsigned>(mode & fs::perms::mask));
    throw ConfigError("security: identity '" + identity + "': " + f.private_key + ": private key open to others than its owner (mode " + octal +
                      "); make it readable by the bench's user only (chmod 600; make-pki.sh writes 0600)");
  }
  return f;
}

}  // namespace drivebench::config
