// drivebench-composite: several components in one process (like ROS 2
// composable nodes), each on its own thread with its own participant, the same
// code and the same topics as the separate processes. Fast DDS delivers
// between participants of one process without the shared-memory transport.
//   drivebench-composite --config SCENARIO --nodes estimator,controller,loadgen
//   drivebench-composite --config SCENARIO --nodes plant,estimator,controller,loadgen,logger --out run.h5
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "controller_node.hpp"
#include "estimator_node.hpp"
#include "loadgen_node.hpp"
#include "logger_node.hpp"
#include "plant_node.hpp"

namespace nodes = drivebench::nodes;
namespace config = drivebench::config;

int main(int argc, char** argv) {
  std::vector<std::string> nodes{"estimator", "controller", "loadgen"};
  return drivebench::dds::run_node(
      "composite", "drivebench-composite: several drivebench components in one process", argc, argv,
      [&](const config::ScenarioConfig& s, const drivebench::dds::NodeArgs& args) {
        using Run = int (*)(const config::ScenarioConfig&, const drivebench::dds::NodeArgs&);
        const std::map<std::string, Run> known{{"plant", nodes::run_plant},
                                                {"estimator", nodes::run_estimator},
                                                {"controller", nodes::run_controller},
                                                {"loadgen", nodes::run_loadgen},
                                                {"logger", nodes::run_logger}};
        std::vector<std::thread> threads;
        std::vector<int> codes(nodes.size(), 0);
        for (std::size_t i = 0; i < nodes.size(); ++i) {
          auto it = known.find(nodes[i]);
          if (it == known.end()) {
            std::fprintf(stderr, "drivebench-composite: --nodes: unknown component '%s' (known: plant, estimator, controller, loadgen, logger)\n",
                         nodes[i].c_str());
            return static_cast<int>(drivebench::dds::kExitConfig);
          }
        }
        // With the plant here, real-time components step inside its write (Follow::RealTimeOnDelivery).
        drivebench::dds::NodeArgs node_args = args;
        node_args.plant_in_process = std::find(nodes.begin(), nodes.end(), "plant") != nodes.end();
        node_args.composed = true;
        // Real time on delivery: the plant's write hands measurement k to the
        // local readers in the order its writer matched them, and every
        // component ahead of the controller adds its own step and writes (30-50
        // us each here) to the controller's latency. So the plant starts first,
        // the controller next, then the estimator and load generator, and the
        // logger last (its callbacks only queue the samples), each group a while
        // after the one before, so that the writer most likely matches them in that order.
        auto rank = [](const std::string& n) { return n == "plant" ? 0 : n == "controller" ? 1 : n == "logger" ? 3 : 2; };
        if (node_args.plant_in_process)
          std::stable_sort(nodes.begin(), nodes.end(), [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
        for (std::size_t i = 0; i < nodes.size(); ++i) {
          const Run run = known.at(nodes[i]);
          if (node_args.plant_in_process && i > 0 && rank(nodes[i]) != rank(nodes[i - 1]))
            std::this_thread::sleep_for(std::chrono::milliseconds(300));
          threads.emplace_back([&, i, run] {
            try {
              codes[i] = run(s, node_args);
            } catch (const std::exception& e) {
              std::fprintf(stderr, "drivebench-composite: %s: %s\n", nodes[i].c_str(), e.what());
              codes[i] = drivebench::dds::kExitFailure;
            }
          });
        }
        for (auto& t : threads) t.join();
        int worst = 0;
        for (std::size_t i = 0; i < nodes.size(); ++i)
          if (codes[i] != 0) {
            std::fprintf(stderr, "drivebench-composite: component %s exited with %d\n", nodes[i].c_str(), codes[i]);
            worst = codes[i];
          }
        return worst;
      },
      [&](CLI::App& app, drivebench::dds::NodeArgs& a) {
        app.add_option("--nodes", nodes, "components to run in this process")->delimiter(',');
        app.add_option("--out", a.out, "the logger's output HDF5 file, when it is one of the nodes (default run.h5)");
      });
}
