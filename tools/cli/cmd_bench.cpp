// drivebench bench: measures, in one run on this machine, the raw Fast DDS
// ping-pong round trip with the loop QoS (the reference), the five-process
// lockstep loop and the in-process sim, and prints the ratios.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <thread>

#include "command.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/record/h5_reader.hpp"

namespace drivebench::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct BenchOptions {
  std::string scenario = "config/scenarios/vf-speed-steps.yaml";
  int samples = 20000;
  int domain = 77;
  std::string profile = "lockstep";
  std::string json;
  bool quick = false;
};

struct PingPong {
  double p50_us = 0, p99_us = 0, max_us = 0, mean_us = 0;
  int samples = 0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

config::ScenarioConfig bench_scenario(const BenchOptions& o) {
  auto s = config::load_scenario(o.scenario);
  config::set_mode(s, o.profile == "lockstep" ? config::TimingMode::Lockstep : config::TimingMode::Realtime);
  s.domain = o.domain;
  s.drive = "bench";
  return s;
}

// The pong side: echoes every Measurements sample as an InverterCommand of the same seq.
int pong_main(const config::ScenarioConfig& s, int samples) {
  dds::Participant p(dds::participant_options(s, "pong"));
  auto in = p.reader<msg::Measurements>(dds::topic_name<msg::Measurements>(s.drive), dds::TopicClass::Loop);
  auto out = p.writer<msg::InverterCommand>(dds::topic_name<msg::InverterCommand>(s.drive), dds::TopicClass::Loop);
  msg::Measurements m;
  msg::InverterCommand c;
  int n = 0;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (n < samples && std::chrono::steady_clock::now() < deadline) {
    if (!in.wait(100ms)) continue;
    while (in.take(m)) {
      c.header(m.header());
      out.write(c);
      ++n;
    }
  }
  out.wait_for_acknowledgments(2s);
  return n == samples ? 0 : 1;
}

PingPong ping_pong(const BenchOptions& o) {
  const auto s = bench_scenario(o);
  std::fflush(stdout);
  const pid_t child = fork();
  if (child == 0) _exit(pong_main(s, o.samples));
  PingPong r;
  {
    dds::Participant p(dds::participant_options(s, "ping"));
    auto out = p.writer<msg::Measurements>(dds::topic_name<msg::Measurements>(s.drive), dds::TopicClass::Loop);
    auto in = p.reader<msg::InverterCommand>(dds::topic_name<msg::InverterCommand>(s.drive), dds::TopicClass::Loop);
    if (!dds::wait_matched({{[&] { return out.matched(); }, 1}, {[&] { return in.matched(); }, 1}}, 20s)) {
      kill(child, SIGKILL);
      waitpid(child, nullptr, 0);
      throw CommandFailure(1, "bench: ping-pong peers did not match");
    }
    std::this_thread::sleep_for(200ms);  // let discovery settle on both sides
    std::vector<double> rtt;
    rtt.reserve(static_cast<std::size_t>(o.samples));
    msg::Measurements m;
    msg::InverterCommand c;
    for (int k = 0; k < o.samples; ++k) {
      m.header(dds::make_header(static_cast<std::uint64_t>(k), 0, 0.0));
      const auto t0 = std::chrono::steady_clock::now();
      out.write(m);
      if (!in.take_seq(static_cast<std::uint64_t>(k), c, 5s)) break;
      rtt.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    r.samples = static_cast<int>(rtt.size());
    r.p50_us = percentile(rtt, 0.50);
    r.p99_us = percentile(rtt, 0.99);
    r.max_us = rtt.empty() ? 0 : *std::max_element(rtt.begin(), rtt.end());
    for (double x : rtt) r.mean_us += x / static_cast<double>(rtt.size());
  }
  int st = 0;
  waitpid(child, &st, 0);
  return r;
}

struct LoopResult {
  double steps_per_second = 0;
  std::uint64_t steps = 0;
};

std::string self() { return fs::read_symlink("/proc/self/exe").string(); }

int shell(const std::string& cmd, std::string* out) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out->append(buf, n);
  const int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

LoopResult lockstep_loop(const BenchOptions& o, const std::string& dir, const std::string& extra) {
  std::string out;
  const std::string file = dir + "/loop.h5";
  const int rc = shell("'" + self() + "' run --report-only --scenario '" + o.scenario + "' --out '" + file + "' --domain " +
                           std::to_string(o.domain + 1) + " " + extra,
                       &out);
  if (rc != 0) throw CommandFailure(1, "bench: lockstep run failed:\n" + out);
  record::H5Reader r(file);
  const auto stamps = r.read_i64(r.tables().front().substr(0, r.tables().front().find('/')) + "/measurements", "publish_time_ns");
  LoopResult l;
  l.steps = stamps.size();
  if (stamps.size() > 1) l.steps_per_second = static_cast<double>(stamps.size() - 1) / (static_cast<double>(stamps.back() - stamps.front()) * 1e-9);
  return l;
}

double sim_speed(const BenchOptions& o, const std::string& dir, bool record) {
  std::string out;
  const int rc = shell("'" + self() + "' sim --scenario '" + o.scenario + "' --out '" + dir + "/sim.h5'" + (record ? "" : " --no-record"), &out);
  if (rc != 0 && rc != 6) throw CommandFailure(1, "bench: sim failed:\n" + out);
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(R"(\(([0-9.]+) steps/s)"))) throw CommandFailure(1, "bench: cannot read sim speed:\n" + out);
  return std::stod(m[1]);
}

void run_bench(BenchOptions o) {
  if (o.quick) o.samples = std::min(o.samples, 3000);
  const std::string dir = (fs::temp_directory_path() / ("drivebench-bench-" + std::to_string(getpid()))).string();
  fs::create_directories(dir);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::printf("drivebench bench on %s (%u cores), QoS profile '%s'\n", host, std::thread::hardware_concurrency(), o.profile.c_str());
  const auto pp = ping_pong(o);
  std::printf("  raw Fast DDS ping-pong (%d samples): RTT p50 %.1f us, p99 %.1f us, max %.0f us, mean %.1f us\n", pp.samples, pp.p50_us,
              pp.p99_us, pp.max_us, pp.mean_us);
  // One lockstep step is one round trip plant -> controller -> plant.
  const double reference_rate = pp.mean_us > 0 ? 1e6 / pp.mean_us : 0.0;
  std::printf("  reference step rate (1 round trip per step, from the mean RTT): %.0f steps/s\n", reference_rate);
  const auto loop = lockstep_loop(o, dir, "");
  std::printf("  five-process lockstep loop (%llu steps): %.0f steps/s = %.2fx real time at 10 kHz, %.0f %% of the reference\n",
              static_cast<unsigned long long>(loop.steps), loop.steps_per_second, loop.steps_per_second / 10000.0,
              reference_rate > 0 ? 100.0 * loop.steps_per_second / reference_rate : 0.0);
  const auto composed = lockstep_loop(o, dir, "--compose plant,estimator,controller,loadgen");
  std::printf("  composed loop (plant+estimator+controller+loadgen in one process, logger apart): %.0f steps/s = %.2fx real time\n",
              composed.steps_per_second, composed.steps_per_second / 10000.0);
  const double sim_rec = sim_speed(o, dir, true);
  const double sim_norec = sim_speed(o, dir, false);
  std::printf("  in-process sim: %.0f steps/s with full-rate recording, %.0f steps/s without (%.1fx / %.1fx real time)\n", sim_rec, sim_norec,
              sim_rec / 10000.0, sim_norec / 10000.0);
  if (!o.json.empty()) {
    std::ofstream j(o.json);
    j << "{\n  \"host\": \"" << host << "\",\n  \"cores\": " << std::thread::hardware_concurrency() << ",\n  \"profile\": \"" << o.profile
      << "\",\n  \"ping_pong\": {\"samples\": " << pp.samples << ", \"rtt_p50_us\": " << pp.p50_us << ", \"rtt_p99_us\": " << pp.p99_us
      << ", \"rtt_max_us\": " << pp.max_us << ", \"rtt_mean_us\": " << pp.mean_us << "},\n  \"reference_steps_per_s\": " << reference_rate
      << ",\n  \"lockstep_steps_per_s\": " << loop.steps_per_second << ",\n  \"composed_steps_per_s\": " << composed.steps_per_second << ",\n  \"sim_steps_per_s_recording\": " << sim_rec
      << ",\n  \"sim_steps_per_s_no_recording\": " << sim_norec << "\n}\n";
    std::printf("  JSON: %s\n", o.json.c_str());
  }
  fs::remove_all(dir);
}

const bool registered = register_command(
    {"bench", "measure raw Fast DDS RTT, the lockstep loop and the sim on this machine", [](CLI::App& app) {
       auto o = std::make_shared<BenchOptions>();
       app.add_option("--scenario", o->scenario, "scenario for the loop and sim parts");
       app.add_option("--samples", o->samples, "ping-pong round trips");
       app.add_option("--domain", o->domain, "DDS domain for the measurements");
       app.add_option("--json", o->json, "also write the numbers as JSON");
       app.add_flag("--quick", o->quick, "fewer ping-pong samples");
       app.callback([o] { run_bench(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
