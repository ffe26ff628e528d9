// drivebench launch MANIFEST [--host NAME]: starts this host's part of a
// deployment (deploy/*.yaml) -- the discovery server if the manifest puts it
// here, then the components, the plant last -- and supervises them: each
// component's restart policy (never | on-failure | always, at most
// max_restarts times), every exit reported with its code, everything stopped
// on SIGINT/SIGTERM. Ends when every component of the host is done.

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "child_process.hpp"
#include "command.hpp"
#include "deployment_plan.hpp"
#include "drivebench/config/config.hpp"
#include "drivebench/dds/node_runtime.hpp"
#include "run_paths.hpp"
#include "run_summary.hpp"

namespace drivebench::cli {
namespace {

namespace fs = std::filesystem;

struct LaunchOptions {
  std::string manifest;
  std::string host;
  std::string out;  ///< directory for logs, the generated profiles and (by default) run.h5
};

struct Supervised {
  PlannedProcess spec;
  Child child;
  int restarts = 0;
  bool done = false;  ///< exited and not to be restarted
};

void start(Supervised& s, const fs::path& dir, const HostPlan& plan) {
  const std::string log = (dir / (s.spec.name + (s.restarts == 0 ? std::string() : "." + std::to_string(s.restarts)) + ".log")).string();
  s.child = Child{s.spec.name, -1, 0, false, log};
  s.child.pid = spawn(s.spec.argv, log, process_env(plan, s.spec));
  std::printf("launch: started %s (pid %d, log %s)\n", s.spec.name.c_str(), static_cast<int>(s.child.pid), log.c_str());
  std::fflush(stdout);
}

bool should_restart(const Supervised& s) {
  if (s.restarts >= s.spec.max_restarts) return false;
  return s.spec.restart == config::RestartPolicy::Always || (s.spec.restart == config::RestartPolicy::OnFailure && failed(s.child));
}

void launch(const LaunchOptions& o) {
  const config::Deployment d = load_manifest(o.manifest);
  const std::string host = choose_host(d, o.host);
  fs::path dir = o.out;
  if (dir.empty()) dir = fs::path(default_run_file()).parent_path().string() + "-" + d.name + "-" + host;
  dir = fs::absolute(dir);
  const HostPlan plan = plan_host(d, host, dir, bin_dir());
  for (const auto& p : plan.processes)
    if (!fs::exists(p.argv[0])) throw CommandFailure(1, "launch: " + p.name + ": program not found: " + p.argv[0]);

  dds::install_stop_handlers();
  std::printf("launch: %s, host %s (%zu processes), domain %d, transport %s, discovery %s, DDS Security %s; logs in %s\n", d.name.c_str(),
              host.c_str(), plan.processes.size(), d.domain, d.transport.c_str(),
              d.discovery.kind == config::Discovery::Kind::Server ? (d.discovery.address + ":" + std::to_string(d.discovery.port)).c_str() : "simple",
              d.security.enabled ? ("on (governance " + d.security.governance + ", " + d.security.dir + ")").c_str() : "off", dir.c_str());
  std::vector<Supervised> procs;
  for (const auto& p : plan.processes) procs.push_back(Supervised{p, {}, 0, false});
  for (auto& s : procs) start(s, dir, plan);

  auto components_done = [&] {
    for (const auto& s : procs)
      if (!s.spec.discovery_server && !s.done) return false;
    return true;
  };
  bool stopped = false;
  while (!components_done()) {
    if (dds::stop_requested()) {
      stopped = true;
      std::printf("launch: stop requested, stopping every process of host %s\n", host.c_str());
      break;
    }
    for (auto& s : procs) {
      if (s.done || s.child.exited) continue;
      std::vector<Child> one{s.child};
      reap(one, false);
      if (!one[0].exited) continue;
      s.child = one[0];
      std::printf("launch: %s exited (%s)\n", s.spec.name.c_str(), describe(s.child).c_str());
      if (should_restart(s)) {
        ++s.restarts;
        std::printf("launch: restarting %s (%s, restart %d of %d)\n", s.spec.name.c_str(), config::to_string(s.spec.restart), s.restarts,
                    s.spec.max_restarts);
        start(s, dir, plan);
      } else {
        s.done = true;
        if (failed(s.child) && s.spec.restart != config::RestartPolicy::Never)
          std::printf("launch: %s failed and is not restarted (%d of %d restarts used)\n", s.spec.name.c_str(), s.restarts, s.spec.max_restarts);
        if (failed(s.child)) std::fprintf(stderr, "launch: last lines of %s:\n%s", s.child.log.c_str(), tail(s.child.log, 8).c_str());
      }
      std::fflush(stdout);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Stop what still runs (the discovery server; everything after a stop request).
  std::vector<Child> running;
  for (auto& s : procs)
    if (!s.child.exited) running.push_back(s.child);
  stop_all(running);
  for (auto& s : procs)
    for (const auto& r : running)
      if (r.pid == s.child.pid) s.child = r;

  std::printf("launch: host %s:\n", host.c_str());
  std::vector<std::string> bad;
  for (const auto& s : procs) {
    std::printf("  %-18s %-28s restarts %d (%s)\n", s.spec.name.c_str(), describe(s.child).c_str(), s.restarts, config::to_string(s.spec.restart));
    // The discovery server is stopped by launch itself; a component stopped on request exits 0.
    if (!s.spec.discovery_server && failed(s.child)) bad.push_back(s.spec.name);
  }
  std::fflush(stdout);
  if (!bad.empty()) {
    std::string list;
    for (const auto& b : bad) list += (list.empty() ? "" : ", ") + b;
    throw CommandFailure(1, "launch: " + std::to_string(bad.size()) + " component(s) failed: " + list);
  }
  if (!stopped && !plan.run_file.empty() && fs::exists(plan.run_file)) {
    try {
      config::ScenarioConfig s = config::load_scenario(d.scenario);
      if (!d.mode.empty()) config::set_mode(s, d.mode == "realtime" ? config::TimingMode::Realtime : config::TimingMode::Lockstep);
      print_summary(summarize_run(plan.run_file, s), s, "launch");
    } catch (const std::exception& e) {
      std::printf("launch: no summary of %s: %s\n", plan.run_file.c_str(), e.what());
    }
    std::printf("  recorded: %s\n", plan.run_file.c_str());
  }
}

const bool registered = register_command(
    {"launch", "start and supervise this host's part of a deployment manifest (deploy/*.yaml)", [](CLI::App& app) {
       auto o = std::make_shared<LaunchOptions>();
       app.add_option("manifest", o->manifest, "deployment manifest (deploy/*.yaml)")->required();
       app.add_option("--host", o->host, "which host of the manifest this is (default: the only one)");
       app.add_option("--out", o->out, "directory for the logs, the generated profiles and run.h5 (default runs/<timestamp>-<name>-<host>)");
       app.callback([o] { launch(*o); });
     }});

}  // namespace
}  // namespace drivebench::cli
