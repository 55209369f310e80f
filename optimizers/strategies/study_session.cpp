#include "optimizers/strategies/study_session.hpp"

#include <chrono>
#include <sstream>
#include <stdexcept>

#include "experiments/parallel_for.hpp"
#include "objectives/rig_evaluator.hpp"
#include "optimizers/direct/nlopt_minimizer.hpp"
#include "optimizers/strategies/direct_strategy.hpp"
#include "optimizers/strategies/paper_strategy.hpp"

namespace demcal::optimizers {

std::string StrategyName::text() const {
  switch (kind) {
    case Kind::paper:
      return "paper";
    case Kind::ceres:
      return "ceres";
    case Kind::nlopt:
      return "nlopt:" + algorithm;
  }
  return "?";
}

StrategyName parse_strategy_name(const std::string& text, const StudyDefinition& definition) {
  StrategyName name;
  if (text == "paper") return name;
  if (text == "ceres") {
    name.kind = StrategyName::Kind::ceres;
    return name;
  }
  if (text == "nlopt" || text.rfind("nlopt:", 0) == 0) {
    name.kind = StrategyName::Kind::nlopt;
    name.algorithm = text == "nlopt" ? definition.nlopt.options.algorithm : text.substr(6);
    nlopt_algorithm_by_name(name.algorithm);  // throws listing the valid names
    return name;
  }
  throw std::invalid_argument("unknown strategy '" + text +
                              "' (expected paper, ceres or nlopt:<ALGORITHM>, e.g. "
                              "nlopt:LN_BOBYQA)");
}

std::vector<StrategyName> parse_strategy_list(const std::string& text, const StudyDefinition& definition) {
  std::vector<StrategyName> names;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    const auto first = item.find_first_not_of(' ');
    const auto last = item.find_last_not_of(' ');
    if (first == std::string::npos) throw std::invalid_argument("strategy list '" + text + "': empty name");
    names.push_back(parse_strategy_name(item.substr(first, last - first + 1), definition));
  }
  if (names.empty()) throw std::invalid_argument("strategy list is empty");
  return names;
}

StrategyResult run_strategy(const StrategyName& name, const StrategyContext& context) {
  switch (name.kind) {
    case StrategyName::Kind::paper:
      return run_paper_strategy(context);
    case StrategyName::Kind::nlopt:
      return run_nlopt_strategy(context, name.algorithm);
    case StrategyName::Kind::ceres:
      return run_ceres_strategy(context);
  }
  throw std::logic_error("unhandled strategy kind");
}

SessionResult run_session(const StudyDefinition& definition, const std::vector<StrategyName>& strategies,
                          const SessionOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  SessionResult session;
  session.definition = definition;
  session.threads =
      experiments::resolve_thread_count(options.threads >= 0 ? options.threads : definition.threads);

  auto store = options.out_dir.empty() ? objectives::EvaluationStore::in_memory()
                                       : objectives::EvaluationStore::open(options.out_dir);
  session.store_records_loaded = store->loaded();
  session.store_records_stale = store->stale();
  objectives::RunFunction run = options.run;
  objectives::ConfigHashFunction hash = options.hash;
  if (!run) {
    const objectives::RigEvaluator evaluator(definition.rig_configs);
    run = evaluator.run_function();
    if (!hash) hash = evaluator.hash_function();
  }

  session.study = definition.study;
  if (definition.is_twin()) {
    ProgressReporter progress(options.progress, "twin truth", session.threads);
    RunLedger ledger(store, run, hash, &progress);
    session.twin = synthesise_measurements(definition, ledger, session.threads);
    session.study = with_measured_values(definition, session.twin->measured);
    // Under common random numbers the direct strategies' replicates are a subset of the rigs' own,
    // so the second floor costs no runs.
    session.floor_paper = noise_floor(session.study, *session.twin, ledger, session.threads);
    session.floor_direct = noise_floor(with_direct_replicates(definition, session.study), *session.twin,
                                       ledger, session.threads);
    progress.finish(ledger.runs(), "synthetic measurements and the noise floor made");
  }

  for (const auto& name : strategies) {
    ProgressReporter progress(options.progress, name.text(), session.threads);
    RunLedger ledger(store, run, hash, &progress);
    const StrategyContext context{definition, session.study, ledger, &progress, session.threads};
    session.strategies.push_back(run_strategy(name, context));
    if (session.twin) {
      const auto& floor = name.kind == StrategyName::Kind::paper ? session.floor_paper : session.floor_direct;
      session.strategies.back().noise_floor = floor->error;
    }
    progress.finish(ledger.runs(), "done");
  }
  session.store_new_runs = store->new_runs();
  session.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return session;
}

}  // namespace demcal::optimizers
