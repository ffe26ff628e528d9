#include <CLI/CLI.hpp>

#include <cstdio>

#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/topic_registry.hpp"
#include "webmon.hpp"

int main(int argc, char** argv) {
  namespace dds = drivebench::dds;
  namespace webmon = drivebench::webmon;
  webmon::WebmonOptions o;
  o.domain = dds::default_domain();
  CLI::App app{"drivebench-webmon: browser dashboard of a drive (telemetry plots, component health, events, operator controls)",
               "drivebench-webmon"};
  app.add_option("--listen", o.listen, "HOST:PORT of the HTTP/WebSocket server (default 127.0.0.1:8080)");
  app.add_option("--web-dir", o.web_dir, "directory of the page (default: web/ found from the current directory or the executable)");
  app.add_option("--domain", o.domain, "DDS domain (default $DRIVEBENCH_DOMAIN or 0)");
  app.add_option("--drive", o.drive, "drive instance (default drive0)");
  app.add_option("--qos", o.qos, "QoS profile file (default config/qos/drivebench.xml)");
  app.add_option("--answer-timeout", o.answer_timeout, "s to wait for a component's answer to a parameter request (default 5)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    webmon::validate(o);
  } catch (const webmon::OptionError& e) {
    std::fprintf(stderr, "drivebench-webmon: %s\n", e.what());
    return dds::kExitConfig;
  }
  dds::install_stop_handlers();
  try {
    return webmon::run_webmon(o);
  } catch (const dds::DdsError& e) {
    std::fprintf(stderr, "drivebench-webmon: DDS error: %s\n", e.what());
    return dds::kExitDds;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "drivebench-webmon: error: %s\n", e.what());
    return dds::kExitFailure;
  }
}
