#include "bench_graph.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "command.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "drivebench/dds/reader_wakeup.hpp"

namespace drivebench::cli {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

namespace {

/// A node waits this long for its next input before it gives up (the graph stalled).
constexpr auto kStall = 30s;

/// One node of the graph: step k publishes sample k on every output once each
/// input holds step k - lag (an input with k < lag is not waited for). Passes
/// run on whichever Fast DDS receive thread delivered a sample, under one lock.
class GraphNode {
 public:
  GraphNode(dds::Participant& p, std::uint64_t steps) : participant_(p), steps_(steps) {}
  ~GraphNode() {
    for (auto* c : callbacks_) c->detach();
  }
  GraphNode(const GraphNode&) = delete;
  GraphNode& operator=(const GraphNode&) = delete;

  template <class Msg>
  void input(dds::Reader<Msg>& r, std::uint64_t lag) {
    Input in;
    in.lag = lag;
    in.drain = [&r, m = Msg{}](std::uint64_t& count) mutable {
      std::int64_t top = -1;
      while (r.take(m)) {
        top = std::max(top, static_cast<std::int64_t>(m.header().seq()));
        ++count;
      }
      return top;
    };
    in.raw = r.raw();
    inputs_.push_back(std::move(in));
  }
  template <class Msg>
  void output(dds::Writer<Msg>& w) {
    outputs_.push_back([&w, m = Msg{}](std::uint64_t k) mutable {
      m.header(dds::make_header(k, k, 0.0));
      w.write(m);
    });
  }
  /// Attaches the callbacks and makes a first pass (the plant's step 0).
  void start() {
    for (auto& in : inputs_) callbacks_.push_back(&participant_.on_data_available(in.raw, [this] { pass(); }));
    pass();
  }
  /// True once every step ran; false after kStall without progress. It looks
  /// every 100 ms: a wake-up per step would cost as much as a delivery here.
  bool wait() {
    std::unique_lock lock(mu_);
    std::uint64_t seen = next_;
    auto progress = Clock::now();
    while (next_ < steps_) {
      cv_.wait_for(lock, 100ms);
      if (next_ != seen) {
        seen = next_;
        progress = Clock::now();
      } else if (Clock::now() - progress > kStall) {
        return false;
      }
    }
    return true;
  }
  std::uint64_t samples_taken() {
    std::lock_guard lock(mu_);
    return taken_;
  }
  std::uint64_t published() {
    std::lock_guard lock(mu_);
    return next_;
  }
  /// When step 0 and the last step ran.
  Clock::time_point first_step, last_step;

 private:
  struct Input {
    std::function<std::int64_t(std::uint64_t&)> drain;  ///< takes everything; newest seq (-1: none)
    std::int64_t have = -1;
    std::uint64_t lag = 0;
    eprosima::fastdds::dds::DataReader* raw = nullptr;
  };
  bool ready(std::uint64_t k) const {
    for (const auto& in : inputs_)
      if (k >= in.lag && in.have < static_cast<std::int64_t>(k - in.lag)) return false;
    return true;
  }
  void pass() {
    std::lock_guard lock(mu_);
    for (auto& in : inputs_) in.have = std::max(in.have, in.drain(taken_));
    while (next_ < steps_ && ready(next_)) {
      for (auto& out : outputs_) out(next_);
      const auto now = Clock::now();
      if (next_ == 0) first_step = now;
      last_step = now;
      ++next_;
    }
    if (next_ == steps_) cv_.notify_all();
  }

  dds::Participant& participant_;
  const std::uint64_t steps_;
  std::vector<Input> inputs_;
  std::vector<std::function<void(std::uint64_t)>> outputs_;
  std::vector<dds::DataCallback*> callbacks_;  ///< owned by the participant
  std::mutex mu_;
  std::condition_variable cv_;
  std::uint64_t next_ = 0, taken_ = 0;
};

template <class Msg>
std::string topic(const config::ScenarioConfig& s) {
  return dds::topic_name<Msg>(s.drive);
}

/// The endpoints of one role and the step order of the lockstep loop
/// (docs/performance.md, "Per-hop latency"): the plant's measurement k needs
/// command k-1 and load command k-2; the estimator's estimate k measurement k
/// and reference k-1; the controller's command k measurement k, estimate k-1
/// and reference k-1; the load generator's load command and reference k
/// measurement k; the logger takes all six topics. `matched` holds each
/// endpoint's match count and the count it has when the graph is complete.
struct Role {
  dds::Participant participant;
  // Every topic's reader and writer; a role creates the ones it uses.
  dds::Reader<msg::Measurements> meas_r;
  dds::Reader<msg::PlantTruth> truth_r;
  dds::Reader<msg::Estimate> est_r;
  dds::Reader<msg::InverterCommand> cmd_r;
  dds::Reader<msg::LoadCommand> load_r;
  dds::Reader<msg::Reference> ref_r;
  dds::Writer<msg::Measurements> meas_w;
  dds::Writer<msg::PlantTruth> truth_w;
  dds::Writer<msg::Estimate> est_w;
  dds::Writer<msg::InverterCommand> cmd_w;
  dds::Writer<msg::LoadCommand> load_w;
  dds::Writer<msg::Reference> ref_w;
  GraphNode node;
  std::vector<std::pair<std::function<int()>, int>> matched;
  std::vector<std::function<void()>> flush;

  static dds::ParticipantOptions options(const config::ScenarioConfig& s, const std::string& name) {
    auto o = dds::participant_options(s, "graph-" + name);
    o.identity = name;  // DDS Security: the permissions of the component whose topics it uses
    return o;
  }

  Role(const config::ScenarioConfig& s, const std::string& name, std::uint64_t steps) : participant(options(s, name)), node(participant, steps) {
    auto& p = participant;
    const auto L = dds::TopicClass::Loop;
    auto reader = [&]<class Msg>(dds::Reader<Msg>& r, dds::TopicClass c, std::uint64_t lag) {
      r = p.reader<Msg>(topic<Msg>(s), c);
      node.input(r, lag);
      matched.push_back({[&r] { return r.matched(); }, 1});
    };
    auto writer = [&]<class Msg>(dds::Writer<Msg>& w, int readers) {
      w = p.writer<Msg>(topic<Msg>(s), L);
      node.output(w);
      matched.push_back({[&w] { return w.matched(); }, readers});
      flush.push_back([&w] { w.wait_for_acknowledgments(2000ms); });
    };
    if (name == "plant") {
      reader(cmd_r, L, 1);
      reader(load_r, L, 2);
      writer(meas_w, 4);  // estimator, controller, loadgen, logger
      writer(truth_w, 1);
    } else if (name == "estimator") {
      reader(meas_r, L, 0);
      reader(ref_r, L, 1);
      writer(est_w, 2);  // controller, logger
    } else if (name == "controller") {
      reader(meas_r, L, 0);
      reader(est_r, L, 1);
      reader(ref_r, L, 1);
      writer(cmd_w, 2);  // plant, logger
    } else if (name == "loadgen") {
      reader(meas_r, L, 0);
      writer(load_w, 2);  // plant, logger
      writer(ref_w, 3);   // estimator, controller, logger
    } else if (name == "logger") {
      const auto R = dds::TopicClass::Record;
      reader(meas_r, R, 0);
      reader(truth_r, R, 0);
      reader(est_r, R, 0);
      reader(cmd_r, R, 0);
      reader(load_r, R, 0);
      reader(ref_r, R, 0);
    } else {
      throw CommandFailure(2, "bench: --graph-node: unknown role '" + name + "'");
    }
  }
};

std::string read_text(const std::string& file) {
  std::ifstream f(file);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

const std::vector<std::string>& graph_roles() {
  static const std::vector<std::string> roles{"plant", "estimator", "controller", "loadgen", "logger"};
  return roles;
}

double process_cpu_seconds() {
  double ns = 0;
  std::error_code ec;
  for (const auto& t : fs::directory_iterator("/proc/self/task", ec)) {
    std::ifstream f(t.path() / "schedstat");
    double on_cpu = 0;
    if (f >> on_cpu) ns += on_cpu;
  }
  return ns * 1e-9;
}

int graph_node_main(const config::ScenarioConfig& s, const std::string& role, std::uint64_t steps, const std::string& ready_file) {
  Role r(s, role, steps);
  if (!dds::wait_matched(r.matched, std::chrono::duration_cast<std::chrono::milliseconds>(kStall))) {
    std::fprintf(stderr, "graph node %s: endpoints not matched within %lld s\n", role.c_str(), static_cast<long long>(kStall.count()));
    return 1;
  }
  std::ofstream(ready_file) << "ready\n";
  const double cpu0 = process_cpu_seconds();
  r.node.start();
  const bool done = r.node.wait();
  for (auto& f : r.flush) f();
  std::printf("graph node %s: cpu_s=%.6f samples=%llu steps=%llu\n", role.c_str(), process_cpu_seconds() - cpu0,
              static_cast<unsigned long long>(r.node.samples_taken()), static_cast<unsigned long long>(r.node.published()));
  if (!done) std::fprintf(stderr, "graph node %s: stalled at step %llu\n", role.c_str(), static_cast<unsigned long long>(r.node.published()));
  return done ? 0 : 1;
}

GraphResult lockstep_graph(const GraphSpec& spec) {
  std::vector<Child> children;
  std::vector<std::string> ready_files;
  for (const auto& role : graph_roles()) {
    if (role == "plant") continue;
    const std::string ready = spec.dir + "/graph-" + role + ".ready", log = spec.dir + "/graph-" + role + ".log";
    fs::remove(ready);
    auto argv = spec.node_argv;
    argv.insert(argv.end(), {"--graph-node", role, "--graph-steps", std::to_string(spec.steps), "--graph-ready", ready});
    children.push_back({role, spawn(argv, log, {}), 0, false, log});
    ready_files.push_back(ready);
  }
  auto fail = [&](const std::string& why) {
    stop_all(children);
    std::string logs;
    for (const auto& c : children) logs += "\n  " + c.name + " (" + describe(c) + "):\n" + tail(c.log, 10);
    return CommandFailure(1, "bench: graph: " + why + logs);
  };
  GraphResult res;
  {
    Role plant(spec.scenario, "plant", spec.steps);
    const auto deadline = Clock::now() + kStall;
    auto all_ready = [&] {
      return std::all_of(ready_files.begin(), ready_files.end(), [](const std::string& f) { return fs::exists(f); });
    };
    if (!dds::wait_matched(plant.matched, std::chrono::duration_cast<std::chrono::milliseconds>(kStall))) throw fail("the plant node's endpoints did not match");
    while (!all_ready()) {
      reap(children, false);
      for (const auto& c : children)
        if (c.exited) throw fail(c.name + " node ended before the graph started");
      if (Clock::now() > deadline) throw fail("the nodes were not ready within 30 s");
      std::this_thread::sleep_for(10ms);
    }
    const double cpu0 = process_cpu_seconds();
    plant.node.start();
    if (!plant.node.wait()) throw fail("stalled at step " + std::to_string(plant.node.published()));
    res.steps = plant.node.published();
    const double span = std::chrono::duration<double>(plant.node.last_step - plant.node.first_step).count();
    if (res.steps > 1 && span > 0) res.steps_per_second = static_cast<double>(res.steps - 1) / span;
    // Keep the participant until the children ended: the last commands still reach it.
    const auto end = Clock::now() + kStall;
    for (;;) {
      reap(children, false);
      if (std::all_of(children.begin(), children.end(), [](const Child& c) { return c.exited; })) break;
      if (Clock::now() > end) throw fail("the nodes did not end");
      std::this_thread::sleep_for(5ms);
    }
    for (auto& f : plant.flush) f();
    res.cpu_seconds = process_cpu_seconds() - cpu0;
  }
  const std::regex line(R"(graph node (\w+): cpu_s=([0-9.]+) samples=([0-9]+))");
  for (const auto& c : children) {
    if (failed(c)) throw fail(c.name + " node failed");
    const std::string text = read_text(c.log);
    std::smatch m;
    if (!std::regex_search(text, m, line)) throw fail("no result line from the " + c.name + " node");
    res.cpu_seconds += std::stod(m[2]);
    if (c.name == "logger") res.logger_samples = std::stoull(m[3]);
  }
  return res;
}

}  // namespace drivebench::cli
