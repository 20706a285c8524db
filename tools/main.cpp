// priortrack — command-line front end. `priortrack --help` lists the subcommands.
#include <algorithm>
#include <iostream>

#include "command_registry.h"
#include "priortrack/core/allocator.h"
#include "priortrack/core/error.h"

namespace priortrack::cli {
std::vector<CommandEntry>& command_entries() {
  static std::vector<CommandEntry> entries;
  return entries;
}
}  // namespace priortrack::cli

int main(int argc, char** argv) {
  using namespace priortrack;
  configure_allocator_for_solvers();  // see core/allocator.h
  CLI::App app{"priortrack: learned priors of human pose and motion for robust 3D tracking\n"
               "(motion data: mocap.cs.cmu.edu)",
               "priortrack"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "priortrack 0.1.0");
  auto& entries = cli::command_entries();
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.order < b.order; });
  for (const auto& e : entries) e.add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const cli::CliFailure& f) {
    std::cerr << "priortrack: " << f.message << "\n";
    return f.exit_code;
  } catch (const priortrack::Error& e) {
    std::cerr << "priortrack: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "priortrack: unexpected error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
