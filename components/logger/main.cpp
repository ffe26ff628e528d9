#include "logger_node.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  return drivebench::dds::run_node("logger", "drivebench-logger: records the drive's topics into one HDF5 file", argc, argv, drivebench::nodes::run_logger,
                                   [](CLI::App& app, drivebench::dds::NodeArgs& a) { app.add_option("--out", a.out, "output HDF5 file (default run.h5)"); });
}
