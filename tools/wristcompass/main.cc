// wristcompass: command-line front end. Every subcommand lives in its own
// cmd_<name>.cc and calls into libwristcompass.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <map>

#include "command.h"
#include "wristcompass/version.h"

namespace wc::cli {

std::vector<Command>& Commands() {
  static std::vector<Command> commands;
  return commands;
}

std::vector<std::string>& PassThroughArgs() {
  static std::vector<std::string> args;
  return args;
}

Registrar::Registrar(Command c) { Commands().push_back(std::move(c)); }

std::string InFlagTerms(const std::string& message) {
  // The fields whose flag is not their name in kebab case.
  static const std::map<std::string, std::string> renamed = {
      {"fov_deg", "fov"},
      {"image_fps", "fps"},
      {"max_epochs", "epochs"},
      {"batch_size", "batch"},
      {"threads_per_task", "per-task-threads"}};
  std::string out;
  size_t from = 0;
  for (size_t a, b; (a = message.find('`', from)) != std::string::npos &&
                    (b = message.find('`', a + 1)) != std::string::npos;
       from = b + 1) {
    std::string field = message.substr(a + 1, b - a - 1);
    const bool is_field = !field.empty() && std::all_of(field.begin(), field.end(), [](char c) {
      return std::islower(static_cast<unsigned char>(c)) ||
             std::isdigit(static_cast<unsigned char>(c)) || c == '_';
    });
    if (!is_field) {
      out += message.substr(from, b + 1 - from);
      continue;
    }
    const auto it = renamed.find(field);
    std::string flag = it == renamed.end() ? field : it->second;
    std::replace(flag.begin(), flag.end(), '_', '-');
    out += message.substr(from, a - from) + "--" + flag;
  }
  return out + message.substr(from);
}

int Fail(const std::string& cmd, const std::string& message) {
  std::fprintf(stderr, "wristcompass %s: error: %s\n", cmd.c_str(), InFlagTerms(message).c_str());
  return 1;
}

}  // namespace wc::cli

int main(int argc, char** argv) {
  using namespace wc::cli;
  std::string cpu_error;
  if (!wc::BuildRunsOnThisCpu(&cpu_error)) {
    std::fprintf(stderr, "wristcompass: error: %s\n", cpu_error.c_str());
    return 1;
  }
  CLI::App app{"WristCompass: egocentric camera orientation from wrist motion"};
  app.require_subcommand(1);
  app.set_version_flag("--version",
                       std::string(wc::Version()) + " (build: " + wc::BuildArch() + ")");
  auto commands = Commands();
  std::stable_sort(commands.begin(), commands.end(),
                   [](const Command& a, const Command& b) { return a.order < b.order; });
  std::map<CLI::App*, std::function<int()>> runs;
  for (const auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c.name, "");
    runs[sub] = c.setup(sub);
  }
  // The first word that is not an option names the subcommand: an unknown
  // one is named as unknown (CLI11 would say "a subcommand is required", and
  // `nosuch --help` would print the main help and exit 0).
  const auto named = [&](const Command& c) { return argc > 1 && c.name == argv[1]; };
  if (argc > 1 && argv[1][0] != '-' && std::none_of(commands.begin(), commands.end(), named)) {
    std::string known;
    for (const auto& c : commands) known += (known.empty() ? "" : ", ") + c.name;
    std::fprintf(stderr, "wristcompass: error: unknown subcommand '%s' (known: %s)\n", argv[1],
                 known.c_str());
    return 2;
  }
  // A passthrough command's words after "--" are its own, not CLI11's.
  const auto passthrough = [&](const Command& c) { return named(c) && c.passthrough; };
  if (std::any_of(commands.begin(), commands.end(), passthrough)) {
    for (int i = 2; i < argc; ++i) {
      if (std::string(argv[i]) != "--") continue;
      PassThroughArgs().assign(argv + i + 1, argv + argc);
      argc = i;
      break;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; a usage error prints one line and exits 2.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string sub = "";
    for (auto* s : app.get_subcommands()) sub = s->get_name();
    std::fprintf(stderr, "wristcompass%s%s: error: %s (see --help)\n", sub.empty() ? "" : " ",
                 sub.c_str(), e.what());
    return 2;
  }
  for (auto* s : app.get_subcommands()) {
    try {
      return runs[s]();
    } catch (const std::exception& e) {
      return Fail(s->get_name(), std::string("internal error: ") + e.what());
    }
  }
  return 2;
}
