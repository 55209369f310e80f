// `demcal bench settle|clumps|cores`: engine throughput on fixed scenes, and the machine's core-to-core
// latency, written as JSON.
#include <boost/program_options.hpp>
#include <fstream>
#include <iostream>

#include "apps/command.hpp"
#include "bench/core_latency.hpp"
#include "bench/settle_scene.hpp"

namespace po = boost::program_options;

namespace {

int run_bench(const std::vector<std::string>& args) {
  std::string scene = args.empty() ? "" : args[0];
  po::options_description opts("demcal bench settle|clumps|cores [options]");
  demcal::bench::SettleOptions settle;
  demcal::bench::ClumpBoxOptions clumps;
  std::string json_path;
  std::int64_t steps = -1;
  int threads = 1;
  opts.add_options()("help,h", "show this help")(
      "spheres", po::value(&settle.spheres)->default_value(settle.spheres), "settle: number of spheres")(
      "pieces", po::value(&clumps.pieces)->default_value(clumps.pieces), "clumps: number of stem pieces")(
      "resolution", po::value(&clumps.resolution)->default_value(clumps.resolution),
      "clumps: stem model resolution")(
      "steps", po::value(&steps), "time steps (settle: 30000, clumps: 80000, which lands the top layer)")(
      "warmup", po::value(&settle.warmup)->default_value(settle.warmup),
      "settle: untimed steps before the timed ones")("threads", po::value(&threads)->default_value(1),
                                                     "engine threads")(
      "seed", po::value(&settle.seed)->default_value(settle.seed), "placement seed")(
      "json", po::value(&json_path), "write the result to this file");
  po::variables_map vm;
  std::vector<std::string> rest(args.begin() + (args.empty() ? 0 : 1), args.end());
  po::store(po::command_line_parser(rest).options(opts).run(), vm);
  po::notify(vm);
  if (vm.count("help") || (scene != "settle" && scene != "clumps" && scene != "cores")) {
    std::cout
        << opts
        << "\nscenes:\n  settle   8000 spheres settling in a 60 x 60 mm box (the LIGGGHTS deck's set-up)\n"
        << "  clumps   stem pieces of about 50 spheres each falling into an 80 x 80 mm box\n"
        << "  cores    the machine's one-way latency of a written cache line between its first two CPUs,\n"
        << "           which the two-thread rates depend on (not the engine's)\n";
    return vm.count("help") ? 0 : 1;
  }
  nlohmann::json result;
  if (scene == "cores") {
    result = demcal::bench::run_core_latency({});
  } else if (scene == "settle") {
    settle.threads = threads;
    if (steps >= 0) settle.steps = steps;
    result = demcal::bench::run_settle(settle);
  } else {
    clumps.threads = threads;
    clumps.seed = settle.seed;
    if (steps >= 0) clumps.steps = steps;
    result = demcal::bench::run_clump_box(clumps);
  }
  result["scene"] = scene;
  std::cout << result.dump(2) << "\n";
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!f) throw std::runtime_error("cannot write " + json_path);
    f << result.dump(2) << "\n";
  }
  return 0;
}

const demcal::app::CommandRegistration reg{
    {"bench", "engine benchmarks (settle: vs LIGGGHTS; clumps)", run_bench}};

}  // namespace
