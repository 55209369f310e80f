#pragma once
// Command-line parsing shared by the commands that take one rig config as their positional argument
// (`demcal run`, `demcal sweep`).
#include <boost/program_options.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiments/config.hpp"

namespace demcal::app {

// Parses `args` against `options` plus the positional RIG.toml, stored in `config_path`, into `vm`.
// With --help, or without a config, prints the options and the registered rigs and returns the exit
// code the command should return (0 for --help, 1 otherwise); returns nothing when the command goes on.
std::optional<int> parse_rig_arguments(const std::vector<std::string>& args,
                                       const boost::program_options::options_description& options,
                                       std::string& config_path, boost::program_options::variables_map& vm);

// Loads the rig config at `path`, applies the --set key=value overrides and resolves the run-level keys
// at its top: `replicates` and `seed` come from the command line when given there (the config's keys are
// then marked as read), else from the config (defaults 1 and 1).
experiments::Config load_rig_config(const std::string& path, const std::vector<std::string>& sets,
                                    const boost::program_options::variables_map& vm, int& replicates,
                                    std::uint64_t& seed);

}  // namespace demcal::app
