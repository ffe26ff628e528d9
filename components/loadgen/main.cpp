#include "loadgen_node.hpp"

int main(int argc, char** argv) {
  return run_node("loadgen", "drivebench-loadgen: speed reference and load torque of the scenario", argc, argv, drivebench::nodes::run_loadgen);
}
