#include "plant_node.hpp"

int main(int argc, char** argv) {
  return run_node("plant", "drivebench-plant: emulated inverter, induction motor, brake and sensors", argc, argv, drivebench::nodes::run_plant);
}
