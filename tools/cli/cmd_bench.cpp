// drivebench bench: measures, in one run on this machine, the raw Fast DDS
// ping-pong round trip with the loop QoS (the reference), the five-process
// lockstep loop, real-time runs at 10 and 20 kHz (sample-to-command latency,
// late commands) and the in-process sim, and prints the ratios.
// --json writes the numbers; --compare OLD.json prints new/old per number.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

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
  std::string compare;
  std::string with;  ///< compare two files without measuring
  bool quick = false;
  /// DDS Security for every participant of the bench: "off" or a governance
  /// name (loop-open, loop-sign, encrypt-all) of the PKI in `security_dir`.
  std::string security = "off";
  std::string security_dir;  ///< empty: made for this run with tools/security/make-pki.sh
  bool ping_pong_only = false;  ///< only the raw round trip (tools/security/bench-security.sh interleaves modes with it)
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
  auto popts = dds::participant_options(s, "pong");
  popts.identity = "controller";  // the pong writes inverter commands
  dds::Participant p(popts);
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
    auto popts = dds::participant_options(s, "ping");
    popts.identity = "plant";  // the ping writes measurements
    dds::Participant p(popts);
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

struct RealtimeResult {
  double rate_hz = 0;
  std::uint64_t steps = 0, late = 0;
  double p50_us = 0, p99_us = 0, p999_us = 0, max_us = 0;
};

/// A real-time run of the bench scenario at `period` for `duration` s of wall
/// time: sample-to-command latency = publish time of inverter command k minus
/// that of measurement k (both CLOCK_MONOTONIC on this host), from the logger's file.
RealtimeResult realtime_run(const BenchOptions& o, const std::string& dir, double period, double duration) {
  std::ifstream in(o.scenario);
  if (!in) throw CommandFailure(2, "bench: cannot read " + o.scenario);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  char line[64];
  std::snprintf(line, sizeof line, "control_period: %.9g", period);
  text = std::regex_replace(text, std::regex(R"((^|\n)control_period:[^\n]*)"), std::string("$1") + line);
  std::snprintf(line, sizeof line, "duration: %.9g", duration);
  text = std::regex_replace(text, std::regex(R"((^|\n)duration:[^\n]*)"), std::string("$1") + line);
  // The copy lives in `dir`: relative paths point back to the scenario's folder.
  const std::string base = fs::absolute(o.scenario).parent_path().string();
  text = std::regex_replace(text, std::regex(R"(: \.\./)"), ": " + base + "/../");
  const std::string file = dir + "/rt.yaml", run = dir + "/rt.h5";
  std::ofstream(file) << text;
  std::string out;
  const int rc = shell("'" + self() + "' run --mode realtime --report-only --scenario '" + file + "' --out '" + run + "' --domain " +
                           std::to_string(o.domain + 2),
                       &out);
  if (rc != 0) throw CommandFailure(1, "bench: real-time run failed:\n" + out);
  RealtimeResult r;
  r.rate_hz = 1.0 / period;
  std::smatch m;
  if (std::regex_search(out, m, std::regex(R"(late commands: ([0-9]+))"))) r.late = std::stoull(m[1]);
  record::H5Reader h(run);
  const std::string d = h.tables().front().substr(0, h.tables().front().find('/')) + "/";
  const auto ms = h.read_u64(d + "measurements", "seq");
  const auto mt = h.read_i64(d + "measurements", "publish_time_ns");
  const auto cs = h.read_u64(d + "inverter_command", "seq");
  const auto ct = h.read_i64(d + "inverter_command", "publish_time_ns");
  std::vector<double> lat;
  std::size_t j = 0;
  for (std::size_t i = 0; i < cs.size(); ++i) {
    while (j < ms.size() && ms[j] < cs[i]) ++j;
    if (j < ms.size() && ms[j] == cs[i]) lat.push_back(static_cast<double>(ct[i] - mt[j]) * 1e-3);
  }
  r.steps = ms.size();
  r.p50_us = percentile(lat, 0.5);
  r.p99_us = percentile(lat, 0.99);
  r.p999_us = percentile(lat, 0.999);
  r.max_us = lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end());
  return r;
}

/// Every numeric leaf of a JSON document by its dotted path.
void flatten(const nlohmann::json& j, const std::string& prefix, std::map<std::string, double>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, out);
  } else if (j.is_number()) {
    out[prefix] = j.get<double>();
  }
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw CommandFailure(2, "bench: --compare: cannot read '" + path + "'");
  try {
    return nlohmann::json::parse(f);
  } catch (const nlohmann::json::exception& e) {
    throw CommandFailure(2, "bench: --compare: '" + path + "' is not JSON: " + e.what());
  }
}

void print_comparison(const nlohmann::json& old_j, const nlohmann::json& new_j, const std::string& old_path) {
  std::map<std::string, double> a, b;
  flatten(old_j, "", a);
  flatten(new_j, "", b);
  std::printf("\n  compared with %s (new / old; for latencies lower is better, for rates higher):\n", old_path.c_str());
  std::printf("  %-40s %14s %14s %8s\n", "number", "old", "new", "ratio");
  for (const auto& [k, v] : b) {
    const auto it = a.find(k);
    if (it == a.end()) {
      std::printf("  %-40s %14s %14.4g %8s\n", k.c_str(), "-", v, "new");
      continue;
    }
    std::printf("  %-40s %14.4g %14.4g %8.2f\n", k.c_str(), it->second, v, it->second != 0.0 ? v / it->second : 0.0);
  }
}

void run_bench(BenchOptions o) {
  // A bad comparison file is refused before minutes of measurement.
  const nlohmann::json old = o.compare.empty() ? nlohmann::json() : read_json(o.compare);
  if (!o.with.empty()) {
    if (o.compare.empty()) throw CommandFailure(2, "bench: --with needs --compare OLD.json");
    print_comparison(old, read_json(o.with), o.compare);
    return;
  }
  if (o.quick) o.samples = std::min(o.samples, 3000);
  const std::string dir = (fs::temp_directory_path() / ("drivebench-bench-" + std::to_string(getpid()))).string();
  fs::create_directories(dir);
  if (o.security != "off") {
    if (o.security_dir.empty()) {
      o.security_dir = dir + "/pki";
      std::string out;
      if (shell("'" + std::string(DRIVEBENCH_SOURCE_DIR) + "/tools/security/make-pki.sh' '" + o.security_dir + "'", &out) != 0)
        throw CommandFailure(1, "bench: --security: tools/security/make-pki.sh failed:\n" + out);
    }
    // Every participant of the bench (ping, pong, the run's children) reads these.
    setenv("DRIVEBENCH_SECURITY_DIR", fs::absolute(o.security_dir).c_str(), 1);
    setenv("DRIVEBENCH_SECURITY_GOVERNANCE", o.security.c_str(), 1);
    try {
      (void)config::security_from_environment({});
    } catch (const config::ConfigError& e) {
      throw CommandFailure(2, std::string("bench: --security: ") + e.what());
    }
  }
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::printf("drivebench bench on %s (%u cores), QoS profile '%s', DDS Security %s\n", host, std::thread::hardware_concurrency(),
              o.profile.c_str(), o.security == "off" ? "off" : ("on, governance " + o.security).c_str());
  const auto pp = ping_pong(o);
  std::printf("  raw Fast DDS ping-pong (%d samples): RTT p50 %.1f us, p99 %.1f us, max %.0f us, mean %.1f us\n", pp.samples, pp.p50_us,
              pp.p99_us, pp.max_us, pp.mean_us);
  // One lockstep step is one round trip plant -> controller -> plant.
  const double reference_rate = pp.mean_us > 0 ? 1e6 / pp.mean_us : 0.0;
  std::printf("  reference step rate (1 round trip per step, from the mean RTT): %.0f steps/s\n", reference_rate);
  if (o.ping_pong_only) {
    fs::remove_all(dir);
    return;
  }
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
  std::vector<RealtimeResult> rt;
  for (double period : {1e-4, 5e-5}) {
    const auto r = realtime_run(o, dir, period, o.quick ? 2.0 : 10.0);
    std::printf("  real time %.0f kHz (%llu steps): sample-to-command latency p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us; late commands %.2f %%\n",
                r.rate_hz / 1000.0, static_cast<unsigned long long>(r.steps), r.p50_us, r.p99_us, r.p999_us, r.max_us,
                r.steps > 0 ? 100.0 * static_cast<double>(r.late) / static_cast<double>(r.steps) : 0.0);
    rt.push_back(r);
  }
  nlohmann::json j;
  j["host"] = host;
  j["cores"] = std::thread::hardware_concurrency();
  j["profile"] = o.profile;
  j["quick"] = o.quick;
  j["security"] = o.security;
  j["ping_pong"] = {{"samples", pp.samples}, {"rtt_p50_us", pp.p50_us}, {"rtt_p99_us", pp.p99_us}, {"rtt_max_us", pp.max_us}, {"rtt_mean_us", pp.mean_us}};
  j["reference_steps_per_s"] = reference_rate;
  j["lockstep_steps_per_s"] = loop.steps_per_second;
  j["composed_steps_per_s"] = composed.steps_per_second;
  j["sim_steps_per_s_recording"] = sim_rec;
  j["sim_steps_per_s_no_recording"] = sim_norec;
  for (const auto& r : rt) {
    const std::string key = "realtime_" + std::to_string(static_cast<int>(r.rate_hz / 1000.0)) + "khz";
    j[key] = {{"steps", r.steps}, {"late_percent", r.steps > 0 ? 100.0 * static_cast<double>(r.late) / static_cast<double>(r.steps) : 0.0},
              {"latency_p50_us", r.p50_us}, {"latency_p99_us", r.p99_us}, {"latency_p999_us", r.p999_us}, {"latency_max_us", r.max_us}};
  }
  if (!o.json.empty()) {
    std::ofstream f(o.json);
    f << j.dump(2) << "\n";
    if (!f) throw CommandFailure(1, "bench: cannot write '" + o.json + "'");
    std::printf("  JSON: %s\n", o.json.c_str());
  }
  if (!o.compare.empty()) print_comparison(old, j, o.compare);
  fs::remove_all(dir);
}

const bool registered = register_command(
    {"bench", "measure raw Fast DDS RTT, the lockstep loop and the sim on this machine", [](CLI::App& app) {
       auto o = std::make_shared<BenchOptions>();
       app.add_option("--scenario", o->scenario, "scenario for the loop and sim parts");
       app.add_option("--samples", o->samples, "ping-pong round trips");
       app.add_option("--domain", o->domain, "DDS domain for the measurements");
       app.add_option("--json", o->json, "also write the numbers as JSON (keep one per commit under bench/)");
       app.add_option("--compare", o->compare, "print new/old ratios against an earlier --json file")->check(CLI::ExistingFile);
       app.add_option("--with", o->with, "with --compare: compare this earlier result instead of measuring now")->check(CLI::ExistingFile);
       app.add_flag("--quick", o->quick, "fewer ping-pong samples, 2 s real-time runs");
       app.add_option("--security", o->security, "DDS Security for every participant: off or a governance (docs/security.md)")
           ->check(CLI::IsMember({"off", "loop-open", "loop-sign", "encrypt-all"}));
       app.add_option("--profile", o->profile, "QoS of the ping-pong: lockstep (reliable, keep-all) or realtime (best effort, keep-last 1)")
           ->check(CLI::IsMember({"lockstep", "realtime"}));
       app.add_flag("--ping-pong-only", o->ping_pong_only, "measure only the raw ping-pong round trip");
       app.add_option("--security-dir", o->security_dir, "PKI made by tools/security/make-pki.sh (default: a fresh one for this run)");
       app.callback([o] { run_bench(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
