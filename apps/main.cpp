// demcal: inverse calibration of DEM contact parameters. Dispatches to the registered subcommands.
#include <algorithm>
#include <exception>
#include <iostream>

#include "apps/command.hpp"
#include "demcal/version.hpp"

namespace demcal::app {
std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}
}  // namespace demcal::app

namespace {
void print_usage() {
  auto cmds = demcal::app::command_registry();
  std::sort(cmds.begin(), cmds.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::cout << "demcal " << demcal::kVersion << " (" << demcal::kGitDescribe << ")\n"
            << "usage: demcal <command> [options]   (demcal <command> --help for its options)\n\ncommands:\n";
  for (const auto& c : cmds)
    std::cout << "  " << c.name << std::string(12 - std::min<size_t>(11, c.name.size()), ' ') << c.summary
              << "\n";
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    print_usage();
    return argc < 2 ? 1 : 0;
  }
  if (std::string(argv[1]) == "--version") {
    std::cout << "demcal " << demcal::kVersion << " " << demcal::kGitDescribe << " " << demcal::kBuildType
              << "\n";
    return 0;
  }
  const std::string name = argv[1];
  for (const auto& c : demcal::app::command_registry()) {
    if (c.name != name) continue;
    try {
      return c.run(std::vector<std::string>(argv + 2, argv + argc));
    } catch (const std::exception& e) {
      std::cerr << "demcal " << name << ": error: " << e.what() << "\n";
      return 2;
    }
  }
  std::cerr << "demcal: unknown command '" << name << "'\n";
  print_usage();
  return 1;
}
