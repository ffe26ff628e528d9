#pragma once
// drivebench-webmon: the browser dashboard of a drive (ControlDesk-like).
#include <stdexcept>
#include <string>

namespace drivebench::webmon {

struct WebmonOptions {
  std::string listen = "127.0.0.1:8080";  ///< HOST:PORT of the HTTP server
  std::string web_dir;                    ///< static page (web/ with node_modules/uplot); default: found from cwd / executable
  int domain = 0;
  std::string drive = "drive0";
  std::string qos;                        ///< QoS profile file (default config/qos/drivebench.xml)
  double answer_timeout = 5.0;            ///< s to wait for a component's answer to a parameter request
};

/// Thrown for a bad option: the message starts with the option's name.
struct OptionError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Checks --listen and --web-dir (resolving the default web dir); throws OptionError.
void validate(WebmonOptions& o);

/// Serves the page until SIGINT/SIGTERM; returns a dds::ExitCode.
int run_webmon(const WebmonOptions& o);

/// JSON text of a double: shortest round-trip form, null for NaN/inf.
std::string json_number(double v);
/// JSON string literal of `s` (quotes included).
std::string json_string(const std::string& s);

}  // namespace drivebench::webmon
