// `demcal calibrate STUDY.toml --strategy paper|nlopt:<ALGORITHM>|ceres [--out DIR] [--threads N]`: one
// calibration strategy on a study; writes DIR/results.json, DIR/report.md and the plots, and keeps every
// rig run in DIR/evaluations.jsonl so that an interrupted calibration resumes where it stopped.
#include <boost/program_options.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "apps/command.hpp"
#include "optimizers/report/report_markdown.hpp"
#include "optimizers/strategies/study_session.hpp"
#include "optimizers/study/study_loader.hpp"

namespace demcal::app {
namespace {

namespace po = boost::program_options;
namespace opt = demcal::optimizers;

std::string default_out_dir(const std::string& study, const std::string& strategy) {
  std::string name = strategy;
  for (char& c : name)
    if (c == ':') c = '-';
  return "calibrate-" + std::filesystem::path(study).stem().string() + "-" + name;
}

int run_calibrate(const std::vector<std::string>& args) {
  po::options_description options("demcal calibrate STUDY.toml --strategy NAME [options]");
  options.add_options()("help,h", "print this help")("study", po::value<std::string>(), "study file (TOML)")(
      "strategy", po::value<std::string>(), "paper | nlopt:<ALGORITHM> (e.g. nlopt:LN_BOBYQA) | ceres")(
      "out", po::value<std::string>(),
      "output directory: results.json, report.md, plots and the run journal evaluations.jsonl "
      "(default: calibrate-<study>-<strategy>)")(
      "threads", po::value<int>(), "concurrent rig runs (default: the study's `threads`; 0 = all cores)")(
      "no-plots", "write the gnuplot scripts and data but do not run gnuplot")("quiet,q",
                                                                               "no progress lines on stderr");
  po::positional_options_description positional;
  positional.add("study", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(options).positional(positional).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  if (!vm.count("study") || !vm.count("strategy")) {
    std::cerr << "demcal calibrate: a study file and --strategy are required\n" << options << "\n";
    return 1;
  }
  const std::string study_file = vm["study"].as<std::string>();
  const opt::StudyDefinition definition = opt::load_study(study_file);
  const opt::StrategyName strategy = opt::parse_strategy_name(vm["strategy"].as<std::string>(), definition);

  opt::SessionOptions session_options;
  session_options.out_dir =
      vm.count("out") ? vm["out"].as<std::string>() : default_out_dir(study_file, strategy.text());
  if (vm.count("threads")) session_options.threads = vm["threads"].as<int>();
  if (!vm.count("quiet")) session_options.progress = &std::cerr;

  const opt::SessionResult session = opt::run_session(definition, {strategy}, session_options);
  opt::PlotSettings plots;
  plots.render = !vm.count("no-plots");
  opt::write_session_outputs(session, session_options.out_dir, plots);

  const auto& r = session.strategies.front();
  std::cout << r.strategy << ": error " << r.error << " after " << r.rig_runs << " rig runs ("
            << r.simulated_runs << " simulated now, " << r.reused_runs << " reused)\n";
  for (const auto& [name, value] : r.parameters) std::cout << "  " << name << " = " << value << "\n";
  std::cout << "wrote " << (session_options.out_dir / "results.json").string() << " and "
            << (session_options.out_dir / "report.md").string() << "\n";
  return 0;
}

const CommandRegistration registration{
    {"calibrate", "calibrate a study's contact parameters with one strategy", run_calibrate}};

}  // namespace
}  // namespace demcal::app
