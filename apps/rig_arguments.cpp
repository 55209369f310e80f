#include "apps/rig_arguments.hpp"

#include <iostream>
#include <stdexcept>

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

experiments::Config load_rig_config(const std::string& path, const std::vector<std::string>& sets,
                                    const po::variables_map& vm, int& replicates, std::uint64_t& seed) {
  namespace ex = experiments;
  ex::Config cfg = ex::Config::load(path);
  for (const std::string& s : sets)
    if (!cfg.set_assignment(s)) throw std::invalid_argument("--set '" + s + "': expected key=value");
  if (!vm.count("replicates"))
    replicates = static_cast<int>(cfg.get_int("replicates", 1, ex::Range{1, 1e6, "a count >= 1"}));
  else
    cfg.mark_used("replicates");
  if (!vm.count("seed"))
    seed = static_cast<std::uint64_t>(cfg.get_int("seed", 1, ex::Range{0, 9.2e18, "a seed >= 0"}));
  else
    cfg.mark_used("seed");
  return cfg;
}

}  // namespace demcal::app
