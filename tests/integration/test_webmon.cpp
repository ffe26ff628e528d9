// The browser dashboard (live monitoring): drivebench-webmon refuses
// bad options by name, and a real headless Chromium (Debian's, driven by
// playwright-core from web/node_modules) sees the telemetry of a lockstep
// bench move, plotted exactly as published on <drive>/telemetry, and drives
// the plant with the page's speed reference (judged from the run file).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "drivebench/core/types.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "operator_reference.hpp"
#include "process.hpp"

using namespace drivebench;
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

TEST(Webmon, BrowserDrivesALockstepRun) {
  // Not skipped when the browser is missing: `tools/drivebench setup` installs it.
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "Debian chromium missing: run tools/drivebench setup";
  ASSERT_TRUE(fs::exists(source("web/node_modules/playwright-core/package.json")) && fs::exists(source("web/node_modules/uplot/dist")))
      << "web/node_modules missing: run tools/drivebench setup (npm ci in web/)";
  const std::string dir = temp_dir("webmon");
  const std::string domain = "125";
  // A lockstep run of the full bench (the scenario player takes the page's
  // reference), long enough never to end by itself however fast the loop
  // runs (2 minutes of simulated time): the page ends it with plant.end_run
  // once it is done.
  const double start_rpm = 600.0, target_rpm = 900.0, ramp_rpm_s = 3000.0;
  const std::string scenario = scenario_variant(
      dir, "webmon",
      {{"duration: 6.0", "duration: 120.0"},
       {"speed_rpm: {type: steps, points: [[0, 1200], [2, 1400], [4, 1000]]}", "speed_rpm: {type: constant, value: " + std::to_string(start_rpm) + "}"}});
  Background bench({bin("drivebench"), "run", "--scenario", scenario, "--components", "plant,estimator,controller,loadgen,logger,telemetry", "--out",
                    dir + "/run.h5", "--domain", domain, "--report-only"},
                   dir + "/bench.log");
  const std::string port = std::to_string(20000 + getpid() % 20000);
  const std::string url = "http://127.0.0.1:" + port + "/";
  Background webmon({bin("drivebench-webmon"), "--listen", "127.0.0.1:" + port, "--domain", domain, "--web-dir", source("web"), "--qos",
                     source("config/qos/drivebench.xml"), "--answer-timeout", "30"},
                    dir + "/webmon.log");
  ASSERT_TRUE(wait_for_text(webmon, "webmon: http://", 30)) << webmon.output();
  // Everything the bus carries on the telemetry topic meanwhile (until SIGINT below).
  Background echo({bin("drivebench"), "topic", "echo", "drive0/telemetry", "--domain", domain, "--timeout", "60", "--qos",
                   source("config/qos/drivebench.xml")},
                  dir + "/echo.log");

  const std::string shot = dir + "/webmon.png";
  const auto browser =
      run_process({"node", source("web/test/webmon_browser.js"), url, shot, std::to_string(target_rpm), std::to_string(ramp_rpm_s)});
  std::printf("webmon screenshot: %s\n", shot.c_str());
  EXPECT_EQ(browser.exit_code, 0) << browser.output << "\nwebmon:\n" << webmon.output() << "\nbench:\n" << read_file(dir + "/bench.log");
  for (const char* c : {"CHECK plots move: ok", "CHECK plot holds the telemetry: ok", "CHECK speed reference accepted: ok",
                        "CHECK plant follows the reference: ok", "CHECK parameter accepted: ok", "CHECK bad parameter refused with the reason: ok",
                        "CHECK fault reset answered: ok", "CHECK component health shown: ok", "CHECK run ended from the page: ok"})
    EXPECT_NE(browser.output.find(c), std::string::npos) << c << "\n" << browser.output;
  EXPECT_TRUE(fs::exists(shot) && fs::file_size(shot) > 10000) << shot;

  // The page ended the lockstep run; it closes as complete as a full one (no gap on any loop topic).
  EXPECT_EQ(bench.wait(120), 0) << read_file(dir + "/bench.log");
  kill(echo.pid, SIGINT);
  echo.wait(15);
  kill(webmon.pid, SIGINT);
  EXPECT_EQ(webmon.wait(15), 0) << webmon.output();

  // The page got exactly what the topic carries: the same windows hold the same doubles.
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

  // The plant followed the page, judged in simulated time from the run file:
  // the scenario player took the page's set-point over at a step k0 and ramped
  // it at the page's rate, the controller used it from k0 + 1, and the
  // measured (encoder) speed entered the 2 % band and was in it when the run ended.
  record::H5Reader f(dir + "/run.h5");
  const double dt = 1e-4, target = core::rpm_to_rad_s(target_rpm);
  const auto k0 = check_operator_takeover(f, target, core::rpm_to_rad_s(ramp_rpm_s) * dt);
  ASSERT_TRUE(k0.has_value());
  const auto ref = f.read_f64("drive0/reference", "speed");
  EXPECT_NEAR(ref[*k0 - 1], core::rpm_to_rad_s(start_rpm), 1e-9) << "before the page, the scenario's reference";
  const auto meas_seq = f.read_u64("drive0/measurements", "seq");
  const auto measured = f.read_f64("drive0/measurements", "encoder_speed");
  ASSERT_EQ(meas_seq.size(), measured.size());
  ASSERT_GT(measured.size(), *k0 + 1);
  const double band = 0.02 * target;
  std::optional<std::size_t> entered;
  for (std::size_t i = *k0; i < measured.size(); ++i) {
    if (std::fabs(measured[i] - target) < band) {
      if (!entered) entered = i;
    } else {
      entered.reset();
    }
  }
  ASSERT_TRUE(entered.has_value()) << "measured speed at the end " << core::rad_s_to_rpm(measured.back()) << " rpm, target " << target_rpm;
  std::printf("page reference taken over at step %zu (t = %.4f s), measured speed in the 2 %% band from t = %.4f s to the end (t = %.4f s)\n", *k0,
              static_cast<double>(*k0) * dt, static_cast<double>(meas_seq[*entered]) * dt, static_cast<double>(meas_seq.back()) * dt);
}
