// The browser dashboard (issue 7, live monitoring): drivebench-webmon refuses
// bad options by name, and a real headless Chromium (Debian's, driven by
// playwright-core from web/node_modules) sees the telemetry of a real-time
// bench move, plotted exactly as published on <drive>/telemetry, and moves the
// plant with the page's speed reference.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include "process.hpp"

using namespace drivebench::testing;
namespace fs = std::filesystem;

namespace {

/// window index -> speed_true_mean from `topic echo drive0/telemetry` output.
std::map<std::uint64_t, double> echoed_windows(const std::string& text) {
  std::map<std::uint64_t, double> out;
  std::istringstream in(text);
  std::optional<std::uint64_t> window;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("window: ", 0) == 0) window = std::stoull(l.substr(8));
    if (l.rfind("speed_true_mean: ", 0) == 0 && window) out[*window] = std::strtod(l.c_str() + 17, nullptr);
  }
  return out;
}

/// window index -> speed_true_mean the page received ("WINDOW i v" lines of the browser script).
std::map<std::uint64_t, double> page_windows(const std::string& text) {
  std::map<std::uint64_t, double> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("WINDOW ", 0) != 0) continue;
    std::istringstream f(l.substr(7));
    std::uint64_t w = 0;
    std::string v;
    f >> w >> v;
    out[w] = std::strtod(v.c_str(), nullptr);
  }
  return out;
}

bool wait_for_text(const Background& p, const std::string& text, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (p.output().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

}  // namespace

TEST(Webmon, RefusesABadPortOrAMissingWebDirNamingTheOption) {
  const auto port = run_process({bin("drivebench-webmon"), "--listen", "127.0.0.1:99999", "--web-dir", source("web")});
  EXPECT_EQ(port.exit_code, 2) << port.output;
  EXPECT_NE(port.output.find("--listen: '127.0.0.1:99999'"), std::string::npos) << port.output;

  const auto text = run_process({bin("drivebench-webmon"), "--listen", "localhost:http", "--web-dir", source("web")});
  EXPECT_EQ(text.exit_code, 2) << text.output;
  EXPECT_NE(text.output.find("--listen"), std::string::npos) << text.output;

  const auto missing = run_process({bin("drivebench-webmon"), "--web-dir", "/nonexistent/web"});
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("--web-dir: '/nonexistent/web' has no index.html"), std::string::npos) << missing.output;

  const std::string dir = temp_dir("webmon-bare");
  write_file(dir + "/index.html", "<html></html>");
  const auto bare = run_process({bin("drivebench-webmon"), "--web-dir", dir});
  EXPECT_EQ(bare.exit_code, 2) << bare.output;
  EXPECT_NE(bare.output.find("has no node_modules/uplot"), std::string::npos) << bare.output;
}

TEST(Webmon, TelemetryOptionsAreRangeChecked) {
  const std::string dir = temp_dir("telemetry-opts");
  const std::string scenario = short_scenario(dir, "1.0");
  const auto r = run_process({bin("drivebench-telemetry"), "--config", scenario, "--rate-hz", "0"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("configuration error: --rate-hz: must be in (0, 1000]"), std::string::npos) << r.output;
  const auto s = run_process({bin("drivebench-telemetry"), "--config", scenario, "--rate-hz", "50", "--sample-hz", "10"});
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_NE(s.output.find("--sample-hz"), std::string::npos) << s.output;
}

TEST(Webmon, BrowserSeesTheTelemetryAndMovesThePlant) {
  // Not skipped when the browser is missing: `tools/drivebench setup` installs it.
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "Debian chromium missing: run tools/drivebench setup";
  ASSERT_TRUE(fs::exists(source("web/node_modules/playwright-core/package.json")) && fs::exists(source("web/node_modules/uplot/dist")))
      << "web/node_modules missing: run tools/drivebench setup (npm ci in web/)";
  const std::string dir = temp_dir("webmon");
  const std::string domain = "66";
  // Real time (the page's reference must reach the controller; lockstep
  // readers never match an operator's best-effort writer) without the
  // scenario player, so the page owns the reference. The browser shares the
  // two cores with the 10 kHz loop: a late command must not trip the plant.
  const std::string scenario = scenario_variant(dir, "webmon", {{"duration: 6.0", "duration: 35.0"},
                                                                 {"protection: {max_current: 12, max_speed_rpm: 3000}",
                                                                  "protection: {max_current: 12, max_speed_rpm: 3000, command_timeout_steps: 20000}"}});
  Background bench({bin("drivebench"), "run", "--scenario", scenario, "--mode", "realtime", "--components",
                    "plant,estimator,controller,logger,telemetry", "--out", dir + "/run.h5", "--domain", domain, "--report-only"},
                   dir + "/bench.log");
  const std::string port = std::to_string(20000 + getpid() % 20000);
  const std::string url = "http://127.0.0.1:" + port + "/";
  Background webmon({bin("drivebench-webmon"), "--listen", "127.0.0.1:" + port, "--domain", domain, "--web-dir", source("web"), "--qos",
                     source("config/qos/drivebench.xml")},
                    dir + "/webmon.log");
  ASSERT_TRUE(wait_for_text(webmon, "webmon: http://", 30)) << webmon.output();
  // Everything the bus carries on the telemetry topic meanwhile (the retained windows first).
  Background echo({bin("drivebench"), "topic", "echo", "drive0/telemetry", "--domain", domain, "--count", "400", "--timeout", "40", "--qos",
                   source("config/qos/drivebench.xml")},
                  dir + "/echo.log");

  const std::string shot = dir + "/webmon.png";
  const auto browser = run_process({"node", source("web/test/webmon_browser.js"), url, shot, "900"});
  std::printf("webmon screenshot: %s\n", shot.c_str());
  EXPECT_EQ(browser.exit_code, 0) << browser.output << "\nwebmon:\n" << webmon.output() << "\nbench:\n" << read_file(dir + "/bench.log");
  for (const char* c : {"CHECK plots move: ok", "CHECK plot holds the telemetry: ok", "CHECK speed reference accepted: ok",
                        "CHECK plant follows the reference: ok", "CHECK parameter accepted: ok", "CHECK bad parameter refused with the reason: ok",
                        "CHECK fault reset answered: ok", "CHECK component health shown: ok"})
    EXPECT_NE(browser.output.find(c), std::string::npos) << c << "\n" << browser.output;
  EXPECT_TRUE(fs::exists(shot) && fs::file_size(shot) > 10000) << shot;

  // The page got exactly what the topic carries: the same windows hold the same doubles.
  echo.wait(45);
  const auto bus = echoed_windows(echo.output());
  const auto page = page_windows(browser.output);
  std::size_t common = 0;
  for (const auto& [w, v] : page) {
    auto it = bus.find(w);
    if (it == bus.end()) continue;
    ++common;
    EXPECT_EQ(v, it->second) << "window " << w;
  }
  EXPECT_GE(common, 20u) << "page windows " << page.size() << ", echoed " << bus.size() << "\n" << echo.output().substr(0, 2000);

  kill(webmon.pid, SIGINT);
  EXPECT_EQ(webmon.wait(15), 0) << webmon.output();
  EXPECT_EQ(bench.wait(120), 0) << read_file(dir + "/bench.log");
}
