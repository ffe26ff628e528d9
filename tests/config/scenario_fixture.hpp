#pragma once
// Writes small scenario / CSV / vehicle files into a per-test temporary
// directory, so that each test states exactly the YAML it checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "drivebench/config/config.hpp"

namespace drivebench::cfgtest {

inline std::string source_path(const std::string& rel) { return std::string(DRIVEBENCH_SOURCE_DIR) + "/" + rel; }

class ScenarioFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("drivebench-config-" + std::string(info->test_suite_name()) + "-" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& text) const {
    const auto p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  /// A minimal valid scenario with `extra` appended (YAML top-level keys).
  /// `reference` may be replaced by passing with_reference = false.
  std::string scenario(const std::string& extra, bool with_reference = true) const {
    std::string y = "duration: 0.1\nmotor: " + source_path("config/motors/thesis-classic.yaml") + "\n";
    if (with_reference) y += "reference:\n  speed_rpm: {type: constant, value: 1000}\n";
    return write("scenario.yaml", y + extra);
  }
  config::ScenarioConfig load(const std::string& extra, bool with_reference = true) const {
    return config::load_scenario(scenario(extra, with_reference));
  }
  /// The ConfigError message of loading the scenario ("" if it loaded).
  std::string error_of(const std::string& extra, bool with_reference = true) const {
    try {
      config::load_scenario(scenario(extra, with_reference));
    } catch (const config::ConfigError& e) {
      return e.what();
    }
    return "";
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;
};

}  // namespace drivebench::cfgtest
