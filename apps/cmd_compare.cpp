// `demcal compare STUDY.toml --strategies paper,nlopt:LN_BOBYQA,ceres --out DIR`: several calibration
// strategies on one study, sharing one evaluation store (DIR/evaluations.jsonl, so an interrupted
// comparison resumes without repeating finished runs); writes DIR/results.json and DIR/report.md with the
// comparison table, convergence and response-surface plots and the identifiability statements.
#include <boost/program_options.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "apps/command.hpp"
#include "optimizers/report/comparison.hpp"
#include "optimizers/report/report_markdown.hpp"
#include "optimizers/strategies/study_session.hpp"
#include "optimizers/study/study_loader.hpp"

namespace demcal::app {
namespace {

namespace po = boost::program_options;
namespace opt = demcal::optimizers;

int run_compare(const std::vector<std::string>& args) {
  po::options_description options("demcal compare STUDY.toml [--strategies LIST] [options]");
  options.add_options()("help,h", "print this help")("study", po::value<std::string>(), "study file (TOML)")(
      "strategies", po::value<std::string>(),
      "comma-separated strategies, e.g. paper,nlopt:LN_BOBYQA,ceres (default: the study's `strategies`)")(
      "out", po::value<std::string>(),
      "output directory: results.json, report.md, plots and the run journal evaluations.jsonl "
      "(default: compare-<study>)")("threads", po::value<int>(),
                                    "concurrent rig runs (default: the study's `threads`; 0 = all cores)")(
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
  if (!vm.count("study")) {
    std::cerr << "demcal compare: a study file is required\n" << options << "\n";
    return 1;
  }
  const std::string study_file = vm["study"].as<std::string>();
  const opt::StudyDefinition definition = opt::load_study(study_file);
  std::string list;
  for (const auto& s : definition.strategies) list += (list.empty() ? "" : ",") + s;
  if (vm.count("strategies")) list = vm["strategies"].as<std::string>();
  const auto strategies = opt::parse_strategy_list(list, definition);

  opt::SessionOptions session_options;
  session_options.out_dir = vm.count("out") ? vm["out"].as<std::string>()
                                            : "compare-" + std::filesystem::path(study_file).stem().string();
  if (vm.count("threads")) session_options.threads = vm["threads"].as<int>();
  if (!vm.count("quiet")) session_options.progress = &std::cerr;

  const opt::SessionResult session = opt::run_session(definition, strategies, session_options);
  opt::PlotSettings plots;
  plots.render = !vm.count("no-plots");
  opt::write_session_outputs(session, session_options.out_dir, plots);

  std::printf("%-24s %10s %12s %12s\n", "strategy", "rig runs", "rig-seconds", "error");
  for (const auto& r : session.strategies)
    std::printf("%-24s %10zu %12.0f %12.4g\n", r.strategy.c_str(), r.rig_runs, r.rig_seconds, r.error);
  for (const auto& line : opt::compare_strategies(session)) std::cout << "- " << line << "\n";
  std::cout << "wrote " << (session_options.out_dir / "results.json").string() << " and "
            << (session_options.out_dir / "report.md").string() << "\n";
  return 0;
}

const CommandRegistration registration{
    {"compare", "run several calibration strategies on a study and compare them", run_compare}};

}  // namespace
}  // namespace demcal::app
