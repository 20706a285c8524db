// tools/command_registry.h — subcommands of the `priortrack` executable register themselves.
//
// Each tools/cmd_*.cpp defines `void add_xxx(CLI::App& app)` that adds one subcommand with its
// options and callback, and registers it with PRIORTRACK_COMMAND. The files are compiled into
// the executable (not the library), so the registrations are never dropped by the linker.
// Callbacks report failure by throwing priortrack::Error (printed by main, exit code 1) or
// CliFailure (a message and an exit code of the command's choosing).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace priortrack::cli {

struct CommandEntry {
  std::string name;
  int order;  ///< position in `priortrack --help`
  std::function<void(CLI::App&)> add;
};

std::vector<CommandEntry>& command_entries();

struct CommandRegistration {
  CommandRegistration(std::string name, int order, std::function<void(CLI::App&)> add) {
    command_entries().push_back({std::move(name), order, std::move(add)});
  }
};

/// A command failure that is not an exception of the library (e.g. a target not met).
struct CliFailure {
  std::string message;
  int exit_code = 1;
};

}  // namespace priortrack::cli

#define PRIORTRACK_CONCAT_INNER(a, b) a##b
#define PRIORTRACK_CONCAT(a, b) PRIORTRACK_CONCAT_INNER(a, b)
#define PRIORTRACK_COMMAND(name, order, function) \
  static ::priortrack::cli::CommandRegistration PRIORTRACK_CONCAT(priortrack_command_, __COUNTER__)(name, order, function)
