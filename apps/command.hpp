#pragma once
// Subcommand registry of the `demcal` executable. Each subcommand lives in its own apps/cmd_*.cpp
// and registers itself with a static `CommandRegistration`.
#include <functional>
#include <string>
#include <vector>

namespace demcal::app {

struct Command {
  std::string name;
  std::string summary;
  // Receives the arguments after the subcommand name; returns the process exit code.
  std::function<int(const std::vector<std::string>& args)> run;
};

std::vector<Command>& command_registry();

struct CommandRegistration {
  explicit CommandRegistration(Command c) { command_registry().push_back(std::move(c)); }
};

}  // namespace demcal::app
