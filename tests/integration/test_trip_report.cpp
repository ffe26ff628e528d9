// Reports that cannot miss a trip: the run summary starts with the trip read
// from the run file (fault, node, step, simulated time) and `drivebench run`
// exits kExitFault (5) for it, --report-only or not; a nominal run exits 0
// with no trip line. `drivebench sim` (no events) finds the trip in the
// recorded fault bits. Bad inputs are refused before any process starts.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <regex>
#include <sstream>

#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;

namespace {

constexpr int kExitFault = 5;  // drivebench/dds/node_runtime.hpp

/// The first line of the summary block: the line after the blank line that opens it.
std::string first_summary_line(const std::string& output) {
  std::istringstream in(output);
  bool blank = false;
  for (std::string l; std::getline(in, l);) {
    if (blank && !l.empty()) return l;
    blank = l.empty();
  }
  return "";
}

/// Step and fault bits of the first recorded measurement that carries fault bits.
std::pair<std::uint64_t, std::uint64_t> first_faulted_measurement(const std::string& file) {
  record::H5Reader r(file);
  const auto seq = r.read_u64("drive0/measurements", "seq");
  const auto faults = r.read_u64("drive0/measurements", "faults");
  for (std::size_t k = 0; k < faults.size(); ++k)
    if (faults[k] != 0) return {seq[k], faults[k]};
  return {0, 0};
}

}  // namespace

// Domain 150. Over-current limit 3 A: the V/f start draws about 3.4 A peak
// (test_plant_trip.cpp), so the loop must trip during the first acceleration.
TEST(TripReport, ALockstepTripIsTheFirstSummaryLineAndTheExitCode) {
  const std::string dir = temp_dir("trip-report-lockstep");
  const std::string scenario =
      scenario_variant(dir, "trip-overcurrent", {{"duration: 6.0", "duration: 0.3"}, {"max_current: 12", "max_current: 3"}});
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--out", dir + "/run.h5", "--domain", "150", "--report-only"});
  EXPECT_EQ(run.exit_code, kExitFault) << run.output;

  const auto [seq, faults] = first_faulted_measurement(dir + "/run.h5");
  ASSERT_EQ(faults, 1u) << "the over-current bit in the file";
  // The trip event names the step before the first measurement that shows it.
  const std::string line = first_summary_line(run.output);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(line, m, std::regex(R"(^run: TRIP: plant at step (\d+) \(t = ([0-9.]+) s\): over-current \(fault bits 0x1\) -- plant trip)")))
      << line << "\n" << run.output;
  EXPECT_EQ(std::stoull(m[1]) + 1, seq);
  EXPECT_NEAR(std::stod(m[2]), static_cast<double>(seq - 1) * 1e-4, 1e-4);
  EXPECT_NE(line.find("plant faults latched at the end: over-current (0x1)"), std::string::npos) << line;
  EXPECT_NE(run.output.find("run tripped: plant at step " + m[1].str() + " (over-current (fault bits 0x1))"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("- tripped: plant at step " + m[1].str()), std::string::npos) << "listed with the failures too\n" << run.output;
}

// Domain 151. The same trip in five-process real time: whichever fault the
// loop hits first (the over-current, or a command timeout on a loaded
// machine), the summary names the fault bits the file recorded.
TEST(TripReport, ARealtimeTripIsTheFirstSummaryLineAndTheExitCode) {
  const std::string dir = temp_dir("trip-report-realtime");
  const std::string scenario =
      scenario_variant(dir, "trip-rt", {{"duration: 6.0", "duration: 1.0"}, {"max_current: 12", "max_current: 3"}});
  const auto run = run_process(
      {bin("drivebench"), "run", "--scenario", scenario, "--mode", "realtime", "--out", dir + "/run.h5", "--domain", "151", "--report-only"});
  EXPECT_EQ(run.exit_code, kExitFault) << run.output;
  const auto [seq, faults] = first_faulted_measurement(dir + "/run.h5");
  ASSERT_NE(faults, 0u) << "the plant must trip on 3 A";
  char bits[32];
  std::snprintf(bits, sizeof bits, "(fault bits 0x%llx) -- plant trip", static_cast<unsigned long long>(faults));
  const std::string line = first_summary_line(run.output);
  EXPECT_EQ(line.rfind("run: TRIP: plant at step ", 0), 0u) << line << "\n" << run.output;
  EXPECT_NE(line.find(bits), std::string::npos) << line;
}

// Domain 150 again (one test at a time holds the loop lock): the nominal run.
TEST(TripReport, ANominalRunHasNoTripLineAndExitsZero) {
  const std::string dir = temp_dir("trip-report-nominal");
  const std::string scenario = short_scenario(dir, "0.3");
  const auto run = run_process({bin("drivebench"), "run", "--scenario", scenario, "--out", dir + "/run.h5", "--domain", "150", "--report-only"});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(first_summary_line(run.output).rfind("run: vf-speed-steps (lockstep)", 0), 0u) << run.output;
  EXPECT_EQ(run.output.find("TRIP"), std::string::npos) << run.output;
  EXPECT_EQ(first_faulted_measurement(dir + "/run.h5").second, 0u);
}

TEST(TripReport, SimFindsTheTripInTheRecordedFaultBits) {
  const std::string dir = temp_dir("trip-report-sim");
  const std::string scenario =
      scenario_variant(dir, "trip-sim", {{"duration: 6.0", "duration: 0.3"}, {"max_current: 12", "max_current: 3"}});
  const auto sim = run_process({bin("drivebench"), "sim", "--scenario", scenario, "--out", dir + "/sim.h5"});
  EXPECT_NE(sim.exit_code, 0) << sim.output;
  const auto [seq, faults] = first_faulted_measurement(dir + "/sim.h5");
  ASSERT_EQ(faults, 1u);
  const std::string line = first_summary_line(sim.output);
  EXPECT_EQ(line, "sim: TRIP: plant at step " + std::to_string(seq - 1) + " (t = " + [&] {
              char t[32];
              std::snprintf(t, sizeof t, "%.4f", static_cast<double>(seq - 1) * 1e-4);
              return std::string(t);
            }() + " s): over-current (fault bits 0x1); plant faults latched at the end: over-current (0x1)")
      << sim.output;
}

// Bad inputs end `run` and `sim` with exit 2 before anything starts, naming the file or key.
TEST(BadInputs, DevZeroAFifoAndAnEndlessDurationAreRefusedAtOnce) {
  const std::string dir = temp_dir("bad-inputs");
  const std::vector<std::vector<std::string>> commands{
      {bin("drivebench"), "run", "--scenario", "/dev/zero", "--out", dir + "/x.h5", "--domain", "150"},
      {bin("drivebench"), "sim", "--scenario", "/dev/zero", "--out", dir + "/x.h5"}};
  for (const auto& argv : commands) {
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_code, 2) << argv[1] << ": " << r.output;
    EXPECT_NE(r.output.find("configuration error: /dev/zero: not a regular file (a character device)"), std::string::npos) << r.output;
  }
  const std::string fifo = dir + "/scenario.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto r = run_process({bin("drivebench"), "sim", "--scenario", fifo, "--out", dir + "/x.h5"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(fifo + ": not a regular file (a FIFO)"), std::string::npos) << r.output;

  const std::string endless = scenario_variant(dir, "endless", {{"duration: 6.0", "duration: 1e12"}});
  r = run_process({bin("drivebench"), "sim", "--scenario", endless, "--out", dir + "/x.h5"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(endless + ": duration: out of range: 1e+12 is not in (0, 14400]"), std::string::npos) << r.output;
}
