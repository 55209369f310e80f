// `demcal run RIG.toml`: runs replicates of one rig config and prints (and saves) its observables.
#include <boost/program_options.hpp>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "apps/command.hpp"
#include "apps/rig_arguments.hpp"
#include "experiments/config.hpp"
#include "experiments/result_json.hpp"
#include "experiments/rig.hpp"

namespace po = boost::program_options;
namespace ex = demcal::experiments;

namespace {

int run(const std::vector<std::string>& args) {
  po::options_description opts("demcal run RIG.toml [options]");
  std::vector<std::string> sets;
  int replicates = 0, threads = 0;
  std::uint64_t seed = 0;
  std::string json_path, vtk_dir, config_path;
  opts.add_options()("help,h", "show this help")("set", po::value(&sets)->composing(),
                                                 "override a config value: --set key=value (repeatable)")(
      "replicates", po::value(&replicates), "replicates (default: the config's `replicates`, else 1)")(
      "seed", po::value(&seed), "base seed (default: the config's `seed`, else 1)")(
      "threads", po::value(&threads)->default_value(0), "replicates run at once (0 = all cores)")(
      "json", po::value(&json_path), "write the result (observables, resolved config, seeds, build) here")(
      "vtk", po::value(&vtk_dir), "write ParaView snapshots under this directory");
  po::variables_map vm;
  if (const auto exit_code = demcal::app::parse_rig_arguments(args, opts, config_path, vm)) return *exit_code;
  // Run-level keys live at the top of the config and are read here, not by the rig.
  ex::Config cfg = demcal::app::load_rig_config(config_path, sets, vm, replicates, seed);
  const std::string rig = ex::rig_name(cfg);
  std::cerr << "demcal run: " << rig << ", " << replicates << " replicate(s), seed " << seed << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](int done, int total) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "  replicate " << done << "/" << total << " done, " << el << " s elapsed, about "
              << el / done * (total - done) << " s left\n";
  };
  const ex::ReplicateSummary summary = ex::run_replicates(cfg, seed, replicates, threads, progress, vtk_dir);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%-28s %12s %12s %5s %8s\n", "observable", "mean", "std", "n", "invalid");
  for (const auto& [name, o] : summary.observables)
    std::printf("%-28s %12.5g %12.5g %5d %8d\n", name.c_str(), o.mean, o.std, o.n, o.invalid);
  std::printf("wall time %.2f s\n", wall);
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!f) throw std::runtime_error("cannot write " + json_path);
    f << ex::run_result_json(rig, summary, cfg, seed, wall).dump(2) << "\n";
  }
  return 0;
}

const demcal::app::CommandRegistration reg{{"run", "run replicates of one rig config", run}};

}  // namespace
