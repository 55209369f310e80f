#include "apps/rig_arguments.hpp"

#include <iostream>

#include "experiments/rig.hpp"

namespace demcal::app {

namespace po = boost::program_options;

std::optional<int> parse_rig_arguments(const std::vector<std::string>& args,
                                       const po::options_description& options, std::string& config_path,
                                       po::variables_map& vm) {
  po::options_description hidden;
  hidden.add_options()("config", po::value(&config_path));
  po::positional_options_description positional;
  positional.add("config", 1);
  po::options_description all;
  all.add(options).add(hidden);
  po::store(po::command_line_parser(args).options(all).positional(positional).run(), vm);
  po::notify(vm);
  if (!vm.count("help") && !config_path.empty()) return std::nullopt;
  std::cout << options << "\nrigs: ";
  for (const auto& name : experiments::rig_names()) std::cout << name << " ";
  std::cout << "\n";
  return vm.count("help") ? 0 : 1;
}

}  // namespace demcal::app
