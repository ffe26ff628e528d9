#include "estimator_node.hpp"

int main(int argc, char** argv) {
  return run_node("estimator", "drivebench-estimator: sensorless speed estimation (SOGI-FLL, MESOGI-FLL, MRAS)", argc, argv, drivebench::nodes::run_estimator);
}
