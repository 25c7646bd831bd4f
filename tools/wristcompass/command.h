// The wristcompass CLI is a thin shell over the library: one file per
// subcommand (cmd_<name>.cc), each registering itself here. A subcommand's
// run function returns the process exit code; errors are printed as one line
// "wristcompass <cmd>: error: <message>" by the helper Fail().
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace wc::cli {

struct Command {
  std::string name;
  // Adds the subcommand's options to `sub` and returns the function to run.
  std::function<std::function<int()>(CLI::App* sub)> setup;
  int order = 100;  // position in --help
  // Takes the words after a "--" as they are (PassThroughArgs()), e.g. the
  // options `batch plan` gives each video's command.
  bool passthrough = false;
};

// The words after the first "--" of a passthrough command's line.
std::vector<std::string>& PassThroughArgs();

// Registers at static-initialisation time:  static Registrar r{{"eval", ...}};
struct Registrar {
  explicit Registrar(Command c);
};
std::vector<Command>& Commands();

// The library names an options field in backticks (`palm_every`); the
// command line names the flag that sets it (--palm-every).
std::string InFlagTerms(const std::string& message);
// Prints "wristcompass <cmd>: error: <message>" on stderr, the library's
// fields as flags (InFlagTerms), returns 1.
int Fail(const std::string& cmd, const std::string& message);

}  // namespace wc::cli
