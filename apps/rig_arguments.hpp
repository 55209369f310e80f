#pragma once
// Command-line parsing shared by the commands that take one rig config as their positional argument
// (`demcal run`, `demcal sweep`).
#include <boost/program_options.hpp>
#include <optional>
#include <string>
#include <vector>

namespace demcal::app {

// Parses `args` against `options` plus the positional RIG.toml, stored in `config_path`, into `vm`.
// With --help, or without a config, prints the options and the registered rigs and returns the exit
// code the command should return (0 for --help, 1 otherwise); returns nothing when the command goes on.
std::optional<int> parse_rig_arguments(const std::vector<std::string>& args,
                                       const boost::program_options::options_description& options,
                                       std::string& config_path, boost::program_options::variables_map& vm);

}  // namespace demcal::app
