// What the run file keeps when its writer is killed or its disk fills, and what the bench says:
//  - a SIGKILLed logger's or sim's file opens as it is and `drivebench recover` makes a copy that
//    every HDF5 tool opens, with every row the writer had flushed;
//  - with the output on a full filesystem the logger publishes the failure at the first failed
//    write (event 50 and a FAULT status naming the file and the errno text), the loop runs on,
//    and the file keeps the rows written before; `drivebench sim` exits 1 with the same message;
//  - the logger ends when the plant is lost, closing its file;
//  - each status carries a digest of the scenario, the file holds the text once.
// Lockstep runs, components started by hand on their own domains (170-174).
#include <gtest/gtest.h>

#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#include <thread>

#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/participant_ids.hpp"
#include "drivebench/record/h5_reader.hpp"
#include "process.hpp"

using namespace drivebench;
using namespace drivebench::testing;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kLoopTables{"drive0/measurements", "drive0/plant_truth", "drive0/estimate",
                                           "drive0/inverter_command", "drive0/load_command", "drive0/reference"};

/// The components of a lockstep bench, each in its own process, the logger's file at `out`.
struct HandStartedBench {
  std::map<std::string, std::unique_ptr<Background>> procs;
  HandStartedBench(const std::string& dir, const std::string& scenario, const std::string& domain, const std::string& out,
                   const std::map<std::string, std::string>& scenario_of = {}) {
    const std::vector<std::string> env{"DRIVEBENCH_PEERS=estimator,controller,loadgen,logger", "DRIVEBENCH_DOMAIN=" + domain};
    for (const std::string n : {"logger", "estimator", "controller", "loadgen", "plant"}) {
      const auto it = scenario_of.find(n);
      std::vector<std::string> argv{bin("drivebench-" + n), "--config", it == scenario_of.end() ? scenario : it->second};
      if (n == "logger") argv.insert(argv.end(), {"--out", out});
      procs[n] = std::make_unique<Background>(argv, dir + "/" + n + ".log", env);
    }
  }
  Background& operator[](const std::string& n) { return *procs.at(n); }
  std::string logs() const {
    std::string out;
    for (const auto& [n, p] : procs) out += "--- " + n + "\n" + p->output() + "\n";
    return out;
  }
};

/// Rows of every table of a run file, as H5Reader sees them.
std::map<std::string, std::uint64_t> rows_of(const std::string& file) {
  std::map<std::string, std::uint64_t> rows;
  record::H5Reader r(file);
  for (const auto& t : r.tables()) rows[t] = r.rows(t);
  return rows;
}

/// True once H5Reader opens `file` and each loop table has more than `rows` rows.
bool file_has_more_rows(const std::string& file, std::uint64_t rows, double limit_s = 120) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (std::chrono::steady_clock::now() < end) {
    try {
      const record::H5Reader r(file);
      if (std::all_of(kLoopTables.begin(), kLoopTables.end(), [&](const std::string& t) { return r.rows(t) > rows; })) return true;
    } catch (const std::exception&) {
      // not created yet, or its first objects not yet written
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

/// `drivebench recover FILE` (the documented and the printed recovery), then checks the copy:
/// h5dump opens it (h5dump refuses a file whose writer did not close it), every table keeps
/// the rows H5Reader saw in the original, and the original is unchanged.
void expect_recovered_copy_keeps_every_row(const std::string& file) {
  const auto before = rows_of(file);
  const auto size = fs::file_size(file);
  EXPECT_NE(run_process({"h5dump", "-H", file}).exit_code, 0) << "the killed writer's file should refuse h5dump";
  const auto rec = run_process({bin("drivebench"), "recover", file});
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const std::string copy = (fs::path(file).parent_path() / (fs::path(file).stem().string() + ".recovered.h5")).string();
  EXPECT_NE(rec.output.find(copy), std::string::npos) << rec.output;
  const auto dump = run_process({"h5dump", "-H", copy});
  EXPECT_EQ(dump.exit_code, 0) << dump.output.substr(0, 2000);
  EXPECT_EQ(rows_of(copy), before);
  EXPECT_EQ(fs::file_size(file), size);
  EXPECT_EQ(rows_of(file), before);
  record::H5Reader r(copy);
  const auto seq = r.read_u64("drive0/measurements", "seq");
  for (std::uint64_t k = 0; k < seq.size(); ++k) ASSERT_EQ(seq[k], k) << "rows missing before row " << k;
}

/// A tmpfs of `size` at `dir` that only this test process and its children see (a mount
/// namespace of its own, gone with the process). "" when mounted, else why not.
std::string mount_small_tmpfs(const std::string& dir, const std::string& size) {
  if (geteuid() != 0) return "mounting a tmpfs needs root (euid " + std::to_string(geteuid()) + ")";
  static bool own_namespace = false;
  if (!own_namespace) {
    // Before any DDS participant: unshare(CLONE_NEWNS) needs a single-threaded process.
    if (unshare(CLONE_NEWNS) != 0) return std::string("unshare(CLONE_NEWNS): ") + std::strerror(errno);
    if (mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) return std::string("mount --make-rprivate /: ") + std::strerror(errno);
    own_namespace = true;
  }
  fs::create_directories(dir);
  const std::string options = "size=" + size;
  if (mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) != 0) return "mount tmpfs " + dir + ": " + std::strerror(errno);
  return "";
}

/// Every row `a` counts equals the row of `b` (a lockstep run and the sim, or two sims, compute
/// the same doubles): the rows kept are the rows written. After a failed write the extents may
/// count rows whose chunks never reached the disk (zeros); H5Reader counts only the flushed ones.
void expect_kept_rows_equal(const std::string& a_file, const std::string& b_file) {
  record::H5Reader a(a_file), b(b_file);
  for (const auto& t : kLoopTables) {
    SCOPED_TRACE(t);
    const std::uint64_t n = a.rows(t);
    EXPECT_GT(n, 0u) << "no row kept";
    std::printf("%s: %llu rows kept\n", t.c_str(), static_cast<unsigned long long>(n));
    ASSERT_LE(n, b.rows(t));
    for (const auto& f : a.fields(t)) {
      if (f.name == "publish_time_ns" || f.type == record::FieldType::String) continue;
      const auto x = a.read_f64(t, f.name, 0, n), y = b.read_f64(t, f.name, 0, n);
      const auto diff = std::mismatch(x.begin(), x.end(), y.begin(), y.end());
      EXPECT_TRUE(diff.first == x.end()) << f.name << ": row " << (diff.first - x.begin()) << " of " << n << " differs";
    }
  }
}

std::string sha256_of(const std::string& file) {
  const auto r = run_process({"sha256sum", file});
  return "sha256:" + r.output.substr(0, 64);
}

}  // namespace

// Domain 170. SIGKILL the logger mid-run: the file opens as it is (SWMR), and the recovery the
// docs and the reader's note give keeps every row (`h5clear -s` without --increment cut such a file from 2.2 MB
// to 48 KB and left it unreadable).
TEST(RecordingSafety, KilledLoggersFileIsRecoveredWithEveryRow) {
  const std::string dir = temp_dir("rec-killed-logger");
  const std::string domain = "170";
  const std::string scen = short_scenario(dir, "20.0");  // a bound: the logger is killed long before
  const StepWatch watch(dir, domain);
  HandStartedBench b(dir, scen, domain, dir + "/run.h5");
  ASSERT_TRUE(watch.wait_for_step(20000)) << b.logs();
  // Several flushes (every second) into the file, so that it grew far past its first size.
  ASSERT_TRUE(file_has_more_rows(dir + "/run.h5", 8000)) << b.logs();
  ::kill(b["logger"].pid, SIGKILL);
  EXPECT_EQ(b["logger"].wait(20), -1);
  const auto rows = rows_of(dir + "/run.h5");
  EXPECT_GT(rows.at("drive0/measurements"), 8000u);
  expect_recovered_copy_keeps_every_row(dir + "/run.h5");
}

// A SIGKILLed `drivebench sim` leaves a file that opens like a killed logger's (it was refused as
// "not a drivebench file": a non-SWMR file's metadata reaches the disk only at close).
TEST(RecordingSafety, KilledSimsFileOpensAndIsRecoveredWithEveryRow) {
  const std::string dir = temp_dir("rec-killed-sim");
  const std::string scen = short_scenario(dir, "600.0");  // a bound: killed after its first flushes
  const std::string file = dir + "/sim.h5";
  Background sim({bin("drivebench"), "sim", "--scenario", scen, "--out", file}, dir + "/sim.log");
  ASSERT_TRUE(file_has_more_rows(file, 20000)) << sim.output();
  ::kill(sim.pid, SIGKILL);
  ASSERT_EQ(sim.wait(20), -1) << "the sim ended before it was killed:\n" << sim.output();
  record::H5Reader r(file);
  EXPECT_EQ(r.file_attribute("producer"), "drivebench sim");
  EXPECT_GT(r.rows("drive0/measurements"), 20000u);
  for (const auto& t : kLoopTables) EXPECT_GT(r.rows(t), 0u) << t;
  expect_recovered_copy_keeps_every_row(file);
}

// `drivebench sim` with its output on a full filesystem: exit 1, the errno text and the file in
// the message, no signal (it was a segfault, exit 139, in HDF5's shutdown); the rows written
// before are in the file, the same as a sim on a roomy disk wrote.
TEST(RecordingSafety, SimOnAFullFilesystemExitsOneNamingTheCause) {
  const std::string dir = temp_dir("rec-full-sim");
  const std::string full = dir + "/full";
  // 60 MB: the sim writes about 17 MB per second of wall time here and flushes every second,
  // so the disk fills after several flushes (the rows they wrote must stay).
  if (const std::string why = mount_small_tmpfs(full, "60m"); !why.empty()) GTEST_SKIP() << why;
  const std::string scen = short_scenario(dir, "60.0");
  const auto ref = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", dir + "/ref.h5"});
  ASSERT_NE(ref.output.find("-> " + dir + "/ref.h5"), std::string::npos) << ref.output;
  ASSERT_GT(fs::file_size(dir + "/ref.h5"), 80u << 20) << "the reference run must not fit on the small filesystem";

  const std::string file = full + "/run.h5";
  const auto r = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", file});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
  EXPECT_LT(r.output.size(), 4000u) << "one message, not pages of HDF5 diagnostics:\n" << r.output;
  expect_kept_rows_equal(file, dir + "/ref.h5");
  umount(full.c_str());
}

// Domain 171. The logger's output on a full filesystem: at the first failed write it publishes
// event 50 and a FAULT status naming the file and the errno text; the loop is not disturbed (every
// other component finishes, no trip); the logger exits 7 (kExitRecording); the file keeps the rows written before,
// equal to the sim's.
TEST(RecordingSafety, LoggerOnAFullFilesystemPublishesTheFirstFailedWrite) {
  const std::string dir = temp_dir("rec-full-logger");
  const std::string domain = "171";
  const std::string full = dir + "/full";
  if (const std::string why = mount_small_tmpfs(full, "3m"); !why.empty()) GTEST_SKIP() << why;
  const std::string scen = short_scenario(dir, "3.0");
  const auto ref = run_process({bin("drivebench"), "sim", "--scenario", scen, "--out", dir + "/ref.h5"});
  ASSERT_GT(fs::file_size(dir + "/ref.h5"), 4u << 20) << "the reference run must not fit on the small filesystem\n" << ref.output;

  config::ScenarioConfig s = config::load_scenario(scen);
  s.domain = std::stoi(domain);
  drivebench::dds::ParticipantOptions po = drivebench::dds::participant_options(s, "recording-probe");
  po.participant_id = drivebench::dds::kToolParticipantId;
  drivebench::dds::Participant probe(po);
  drivebench::dds::PeerWatch peers(probe, s);
  auto events = std::make_unique<Background>(
      std::vector<std::string>{bin("drivebench"), "topic", "echo", "events", "--domain", domain, "--timeout", "600"}, dir + "/events.out");

  const std::string file = full + "/run.h5";
  HandStartedBench b(dir, scen, domain, file);
  // The logger's FAULT status, while it still runs (the plant's run goes on).
  std::string fault_detail;
  for (auto end = std::chrono::steady_clock::now() + std::chrono::seconds(180); fault_detail.empty() && std::chrono::steady_clock::now() < end;) {
    const auto& latest = peers.poll();
    if (auto it = latest.find("logger"); it != latest.end() && it->second.state() == msg::ComponentState::FAULT) fault_detail = it->second.detail();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_NE(fault_detail.find("No space left on device"), std::string::npos) << fault_detail << "\n" << b.logs();
  EXPECT_NE(fault_detail.find(file), std::string::npos) << fault_detail;

  ASSERT_EQ(b["plant"].wait(300), 0) << b.logs();
  for (const std::string n : {"estimator", "controller", "loadgen"}) EXPECT_EQ(b[n].wait(60), 0) << n << "\n" << b.logs();
  EXPECT_NE(b["plant"].output().find("faults=0x0"), std::string::npos) << b["plant"].output();
  EXPECT_EQ(b["logger"].wait(60), drivebench::dds::kExitRecording) << b["logger"].output();
  EXPECT_NE(b["logger"].output().find("No space left on device"), std::string::npos) << b["logger"].output();
  kill(events->pid, SIGINT);
  events->wait(20);
  // One event, at the first failed write.
  const std::string ev = events->output();
  std::regex block(R"(node: logger\nseverity: ERROR\ncode: 50\nseq: \d+\ntext: ([^\n]*)\n)");
  const auto n_events = std::distance(std::sregex_iterator(ev.begin(), ev.end(), block), std::sregex_iterator());
  EXPECT_EQ(n_events, 1) << ev;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(ev, m, block)) << ev;
  EXPECT_NE(m[1].str().find("No space left on device"), std::string::npos) << m[1];

  expect_kept_rows_equal(file, dir + "/ref.h5");
  umount(full.c_str());
}

// Domain 174. `drivebench run` with its output, and so the component logs, on a full filesystem:
// the logs are empty, so `run` itself says that the recording failed and why.
TEST(RecordingSafety, RunSaysTheRecordingFailedOnAFullFilesystem) {
  const std::string dir = temp_dir("rec-full-run");
  const std::string full = dir + "/full";
  if (const std::string why = mount_small_tmpfs(full, "3m"); !why.empty()) GTEST_SKIP() << why;
  const std::string scen = short_scenario(dir, "3.0");
  const std::string file = full + "/run.h5";
  const auto r = run_process({bin("drivebench"), "run", "--scenario", scen, "--out", file, "--domain", "174"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("component logger failed (exit code " + std::to_string(drivebench::dds::kExitRecording) + ")"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the logger's recording failed: " + file + " keeps the rows of its last flush; the filesystem of " + full + " is full"),
            std::string::npos)
      << r.output;
  EXPECT_GT(record::H5Reader(file).rows("drive0/measurements"), 0u);
  umount(full.c_str());
}

// Domain 172. With the components started by hand, a SIGKILLed plant ends the logger too (it
// waited for ever): FATAL 26 as the other followers report it, exit 5, its file closed (h5dump
// opens it without any recovery) with the rows it got.
TEST(RecordingSafety, LoggerEndsWhenThePlantIsLost) {
  const std::string dir = temp_dir("rec-plant-lost");
  const std::string domain = "172";
  const std::string scen = short_scenario(dir, "20.0");  // a bound: the plant is killed long before
  auto events = std::make_unique<Background>(
      std::vector<std::string>{bin("drivebench"), "topic", "echo", "events", "--domain", domain, "--timeout", "600"}, dir + "/events.out");
  const StepWatch watch(dir, domain);
  HandStartedBench b(dir, scen, domain, dir + "/run.h5");
  ASSERT_TRUE(watch.wait_for_step(2000)) << b.logs();
  ::kill(b["plant"].pid, SIGKILL);
  EXPECT_EQ(b["plant"].wait(20), -1);
  EXPECT_EQ(b["logger"].wait(120), 5) << b.logs();
  const std::string log = b["logger"].output();
  EXPECT_NE(log.find("plant lost: no measurement for"), std::string::npos) << log;
  kill(events->pid, SIGINT);
  events->wait(20);
  EXPECT_NE(events->output().find("node: logger\nseverity: FATAL\ncode: 26\n"), std::string::npos) << events->output();
  const auto dump = run_process({"h5dump", "-H", dir + "/run.h5"});
  EXPECT_EQ(dump.exit_code, 0) << dump.output.substr(0, 2000);
  record::H5Reader r(dir + "/run.h5");
  EXPECT_TRUE(r.recovery_note().empty()) << r.recovery_note();
  EXPECT_GT(r.rows("drive0/measurements"), 0u);
}

// Domain 173. A scenario with 800 KB of comments: each component's status carries its digest,
// not the text, and the file holds the text once (it held it six times: 50 MB of comments made
// a 315 MB file), with every component's digest; a component that ran another text is flagged.
TEST(RecordingSafety, StatusCarriesADigestAndTheFileHoldsTheScenarioOnce) {
  const std::string dir = temp_dir("rec-digest");
  const std::string domain = "173";
  std::string comments;
  while (comments.size() < 800 * 1024) comments += "# a long note on the experiment, kept with the scenario\n";
  const std::string scen = scenario_variant(dir, "commented", {{"duration: 6.0", "duration: 0.2\n" + comments}});
  const std::string other = scenario_variant(dir, "other", {{"duration: 6.0", "duration: 0.2\n" + comments + "# one line more\n"}});
  HandStartedBench b(dir, scen, domain, dir + "/run.h5", {{"controller", other}});
  ASSERT_EQ(b["plant"].wait(300), 0) << b.logs();
  ASSERT_EQ(b["logger"].wait(60), 0) << b.logs();

  record::H5Reader r(dir + "/run.h5");
  const auto attrs = r.file_attributes();
  const std::string text = read_file(scen);
  EXPECT_EQ(attrs.at("config"), text);
  std::size_t total = 0;
  for (const auto& [name, value] : attrs) total += value.size();
  EXPECT_LT(total, text.size() + 16 * 1024) << "the scenario text is stored more than once";
  EXPECT_EQ(attrs.at("config_digest"), sha256_of(scen));
  for (const std::string n : {"plant", "estimator", "loadgen", "logger"}) EXPECT_EQ(attrs.at("component_config_digest_" + n), sha256_of(scen)) << n;
  EXPECT_EQ(attrs.at("component_config_digest_controller"), sha256_of(other));
  EXPECT_EQ(attrs.at("component_config_differs"), "controller");
  EXPECT_NE(b["logger"].output().find("components that ran another scenario text than the recorded one"), std::string::npos) << b["logger"].output();
}
