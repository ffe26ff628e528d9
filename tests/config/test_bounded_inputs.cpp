// Bounded inputs: every file the configuration layer reads is a regular file
// of at most config::kMaxConfigFileBytes, refused before it is read; run
// lengths, list and table sizes are bounded, each error naming the file or
// key and the limit.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "drivebench/config/deployment.hpp"
#include "scenario_fixture.hpp"

using namespace drivebench;
using cfgtest::source_path;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
#define EXPECT_CONTAINS(s, part) EXPECT_TRUE(contains(s, part)) << "'" << (part) << "' not in: " << (s)

const std::string kLimit = std::to_string(config::kMaxConfigFileBytes);

template <class F>
std::string error_from(F&& load) {
  try {
    load();
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

class BoundedInputs : public cfgtest::ScenarioFiles {
 protected:
  /// `text` padded with a trailing comment to exactly `size` bytes.
  std::string padded(const std::string& name, const std::string& text, std::size_t size) const {
    std::string t = text + "#";
    t.append(size - t.size() - 1, 'x');
    t += "\n";
    return write(name, t);
  }
  std::string minimal() const {
    return "duration: 0.1\nmotor: " + source_path("config/motors/thesis-classic.yaml") +
           "\nreference:\n  speed_rpm: {type: constant, value: 1000}\n";
  }
};

TEST_F(BoundedInputs, AScenarioOfExactlyTheLimitLoadsOneByteMoreIsRefusedNamingFileAndLimit) {
  const auto at = padded("at-limit.yaml", minimal(), config::kMaxConfigFileBytes);
  ASSERT_EQ(std::filesystem::file_size(at), config::kMaxConfigFileBytes);
  EXPECT_NO_THROW(config::load_scenario(at));

  const auto over = padded("over-limit.yaml", minimal(), config::kMaxConfigFileBytes + 1);
  const auto e = error_from([&] { config::load_scenario(over); });
  EXPECT_CONTAINS(e, over + ": file too large");
  EXPECT_CONTAINS(e, std::to_string(config::kMaxConfigFileBytes + 1) + " bytes");
  EXPECT_CONTAINS(e, "limited to " + kLimit + " bytes");
}

TEST_F(BoundedInputs, FiftyMegabytesOfJunkKeysAreRefusedByTheSizeAloneAtOnce) {
  const auto p = file("junk.yaml");
  {
    std::ofstream out(p);
    const std::string line = "junk_key_0123456789: 1\n";
    for (std::size_t n = 0; n < 50u * 1024 * 1024; n += line.size()) out << line;
  }
  const auto e = error_from([&] { config::load_scenario(p); });
  EXPECT_CONTAINS(e, p + ": file too large");
  EXPECT_FALSE(contains(e, "unknown key")) << "refused by the cap before parsing: " << e;
}

TEST_F(BoundedInputs, DevZeroADirectoryAndAFifoAreRefusedNamingThePath) {
  auto e = error_from([] { config::load_scenario("/dev/zero"); });
  EXPECT_CONTAINS(e, "/dev/zero: not a regular file (a character device)");

  e = error_from([&] { config::load_scenario(dir_.string()); });
  EXPECT_CONTAINS(e, dir_.string() + ": not a regular file (a directory)");

  // Opening a FIFO for reading would block until a writer comes: no writer
  // ever comes here, so returning at all shows it was refused unopened.
  const auto fifo = file("scenario.fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  e = error_from([&] { config::load_scenario(fifo); });
  EXPECT_CONTAINS(e, fifo + ": not a regular file (a FIFO)");

  e = error_from([&] { config::load_scenario(file("missing.yaml")); });
  EXPECT_CONTAINS(e, file("missing.yaml") + ": cannot open file (No such file or directory)");
}

TEST_F(BoundedInputs, IncludedFilesAreBoundedToo) {
  // Motor file: too large, then a device.
  const auto motor = padded("big-motor.yaml", "motor: {Rs: 1}\n", config::kMaxConfigFileBytes + 1);
  auto e = error_from([&] {
    config::load_scenario(write("s1.yaml", "duration: 0.1\nmotor: " + motor + "\nreference:\n  speed_rpm: {type: constant, value: 1}\n"));
  });
  EXPECT_CONTAINS(e, motor + ": file too large");
  EXPECT_CONTAINS(e, "motor file named by");
  e = error_from([&] {
    config::load_scenario(write("s2.yaml", "duration: 0.1\nmotor: /dev/zero\nreference:\n  speed_rpm: {type: constant, value: 1}\n"));
  });
  EXPECT_CONTAINS(e, "/dev/zero: not a regular file");
  EXPECT_CONTAINS(e, "s2.yaml: motor");

  // CSV table: too large, then a FIFO; the error names the scenario key and the CSV file.
  const auto csv = padded("big.csv", "time_s,torque\n0,1\n", config::kMaxConfigFileBytes + 1);
  e = error_from([&] { load("load:\n  torque: {type: table, csv: " + csv + ", value_column: torque}\n"); });
  EXPECT_CONTAINS(e, "scenario.yaml: load.torque.csv: CSV file " + csv + ": file too large");
  const auto fifo = file("table.fifo");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  e = error_from([&] { load("load:\n  torque: {type: table, csv: " + fifo + ", value_column: torque}\n"); });
  EXPECT_CONTAINS(e, "load.torque.csv: CSV file " + fifo + ": not a regular file (a FIFO)");

  // Vehicle file named by the load section.
  e = error_from([&] { load("load:\n  vehicle: {file: /dev/zero}\nplant:\n  load: {model: ideal}\n"); });
  EXPECT_CONTAINS(e, "/dev/zero: not a regular file");
  EXPECT_CONTAINS(e, "vehicle file named by");

  // Deployment manifest.
  e = error_from([] { config::load_deployment("/dev/zero"); });
  EXPECT_CONTAINS(e, "/dev/zero: not a regular file");
}

TEST_F(BoundedInputs, RunLengthIsBoundedNamingTheKeyAndTheRange) {
  // (not error_of: the fixture's scenario has a duration already)
  auto e = error_from([&] {
    config::load_scenario(write("long.yaml", "duration: 1e12\nmotor: " + source_path("config/motors/thesis-classic.yaml") +
                                                 "\nreference:\n  speed_rpm: {type: constant, value: 1000}\n"));
  });
  EXPECT_CONTAINS(e, "long.yaml: duration: out of range: 1e+12 is not in (0, 14400]");

  // Four hours at the shortest period is 1.44e10 steps: bounded by the step count.
  e = error_from([&] {
    config::load_scenario(write("fine.yaml", "duration: 14400\ncontrol_period: 1e-6\nmotor: " + source_path("config/motors/thesis-classic.yaml") +
                                                 "\nreference:\n  speed_rpm: {type: constant, value: 1000}\n"));
  });
  EXPECT_CONTAINS(e, "fine.yaml: duration: too many control steps: 14400000000");
  EXPECT_CONTAINS(e, "at most 1000000000");

  // The longest the bounds allow still loads: four hours at 10 kHz.
  config::ScenarioConfig s;
  EXPECT_NO_THROW(s = config::load_scenario(write("four-hours.yaml", "duration: 14400\nmotor: " + source_path("config/motors/thesis-classic.yaml") +
                                                                       "\nreference:\n  speed_rpm: {type: constant, value: 1000}\n")));
  EXPECT_EQ(s.steps(), 144000000u);

  e = error_of("realtime: {start_delay: 1e9}\n");
  EXPECT_CONTAINS(e, "realtime.start_delay: out of range: 1e+09 is not in [0, 600]");
  e = error_of("plant:\n  substeps: 100000\n");
  EXPECT_CONTAINS(e, "plant.substeps: out of range: 100000 is not in [1, 1000]");
  e = error_from([&] {
    config::load_deployment(write("m.yaml", "name: m\nscenario: " + scenario("") + "\nready_timeout: 1e9\nhosts:\n  a:\n    components: [plant]\n"));
  });
  EXPECT_CONTAINS(e, "m.yaml: ready_timeout: out of range: 1e+09 is not in (0, 3600]");
}

TEST_F(BoundedInputs, ListAndTableSizesAreBoundedNamingTheKey) {
  // Written tight so that the list, not the file size, is what is refused.
  std::string points = "[[0,1]";
  for (std::size_t i = 1; i <= config::kMaxListItems; ++i) points += ",[" + std::to_string(i) + ",1]";
  points += "]";
  ASSERT_LT(points.size(), config::kMaxConfigFileBytes - 1000);
  auto e = error_from([&] {
    config::load_scenario(write("many.yaml", "duration: 0.1\nmotor: " + source_path("config/motors/thesis-classic.yaml") +
                                                 "\nreference:\n  speed_rpm: {type: steps, points: " + points + "}\n"));
  });
  EXPECT_CONTAINS(e, "many.yaml: reference.speed_rpm.points: too many items: " + std::to_string(config::kMaxListItems + 1) + ", at most " +
                         std::to_string(config::kMaxListItems));

  e = error_of("estimator:\n  type: mesogi_fll\n  harmonics: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18]\n");
  EXPECT_CONTAINS(e, "estimator.harmonics: too many items: 17, at most 16");

  std::string rows = "time_s,torque\n";
  for (std::size_t i = 0; i <= config::kMaxListItems; ++i) rows += std::to_string(i) + ",1\n";
  ASSERT_LE(rows.size(), config::kMaxConfigFileBytes);
  const auto csv = write("rows.csv", rows);
  e = error_of("load:\n  torque: {type: table, csv: " + csv + ", value_column: torque}\n");
  EXPECT_CONTAINS(e, "load.torque.csv: " + csv + ": too many rows: " + std::to_string(config::kMaxListItems + 1));
}
