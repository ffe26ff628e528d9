#pragma once
// Subcommands of the `drivebench` CLI register themselves here, one file per
// command (tools/cli/cmd_<name>.cpp), so adding a command never edits main.
//
//   static const bool registered = drivebench::cli::register_command(
//       {"stability", "closed-loop poles of the V/f speed loop", [](CLI::App& app) {
//          auto opts = std::make_shared<Options>();
//          app.add_option("--kp", opts->kp, "...");
//          app.callback([opts] { /* run; throw CommandFailure{code, why} on failure */ });
//        }});
#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace drivebench::cli {

struct Command {
  std::string name;
  std::string help;
  std::function<void(CLI::App&)> setup;  ///< adds options and a callback to the subcommand
};

/// Thrown by a command callback: main prints `what()` (unless empty) and exits with `code`.
struct CommandFailure : std::runtime_error {
  CommandFailure(int c, const std::string& why) : std::runtime_error(why), code(c) {}
  int code;
};

bool register_command(Command command);
const std::vector<Command>& commands();

}  // namespace drivebench::cli
