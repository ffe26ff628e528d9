#include "controller_node.hpp"

int main(int argc, char** argv) {
  return run_node("controller", "drivebench-controller: V/f, DTC or FOC drive control", argc, argv, drivebench::nodes::run_controller);
}
