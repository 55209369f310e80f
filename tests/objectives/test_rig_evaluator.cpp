#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

#include "experiments/config.hpp"
#include "experiments/rig.hpp"
#include "objectives/rig_evaluator.hpp"

using namespace demcal::objectives;
namespace ex = demcal::experiments;

namespace {

// A rig that reads its parameters from the config the way real rigs do.
ex::RigResult linear_rig(const ex::Config& cfg, const ex::RunContext& context) {
  ex::RigResult r;
  const double e = cfg.get_double("contact.stem-steel.restitution");
  const double height = cfg.get_double("drop.height");
  r.observables["rebound"] = height * e * e;
  r.observables["seed_low_bits"] = static_cast<double>(context.seed % 1024);
  r.observables["threads"] = context.threads;
  return r;
}

const ex::RigRegistration registration{"objectives-test-linear-rig", linear_rig};

ex::Config drop_config(double height) {
  return ex::Config::parse("rig = \"objectives-test-linear-rig\"\n[drop]\nheight = " +
                               std::to_string(height) + "\n[contact.stem-steel]\nrestitution = 0.5\n",
                           "drop.toml");
}

}  // namespace

TEST_CASE("a run request becomes the rig's config with the parameters set", "[rig_evaluator]") {
  RigEvaluator evaluator({{"drop", drop_config(200.0)}, {"drop-low", drop_config(100.0)}});
  const RunRequest request{"drop", {{"contact.stem-steel.restitution", 0.6}}, 77};
  CHECK(evaluator.resolve(request).get_double("contact.stem-steel.restitution") == 0.6);

  const Observables obs = evaluator.run(request);
  CHECK(obs.at("rebound") == Approx(200.0 * 0.36).epsilon(1e-14));
  CHECK(obs.at("seed_low_bits") == 77.0);
  CHECK(obs.at("threads") == 1.0);

  // The key follows the resolved config: parameter values and anything else in the rig file.
  const auto h = evaluator.config_hash(request);
  CHECK(h == evaluator.config_hash({"drop", {{"contact.stem-steel.restitution", 0.6}}, 5}));
  CHECK(h != evaluator.config_hash({"drop", {{"contact.stem-steel.restitution", 0.61}}, 77}));
  CHECK(h != evaluator.config_hash({"drop-low", {{"contact.stem-steel.restitution", 0.6}}, 77}));
  CHECK(h == evaluator.resolve(request).hash());
  CHECK(h != drop_config(200.0).hash());
  // Setting a key to the value the file already has leaves the resolved config, and its key, unchanged.
  CHECK(evaluator.config_hash({"drop", {{"contact.stem-steel.restitution", 0.5}}, 1}) ==
        drop_config(200.0).hash());

  try {
    evaluator.run({"heap", {}, 1});
    FAIL("an unknown rig id was accepted");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("heap") != std::string::npos);
    CHECK(what.find("drop-low") != std::string::npos);
  }
}

TEST_CASE("a study over configured rigs evaluates through the evaluator", "[rig_evaluator]") {
  RigEvaluator evaluator({{"drop", drop_config(200.0)}});
  Study s;
  s.space.add({"e", "contact.stem-steel.restitution", 0.1, 0.9, std::nullopt, std::nullopt, std::nullopt});
  s.rigs = {{"drop", 2, {}}};
  s.measurements = {{"drop", "rebound", 60.5, 0.0, ErrorKind::relative, 1.0}};
  StudyObjective objective(s, evaluator.run_function(), rig_objective_options(evaluator, nullptr, 1));
  const Evaluation ev = objective.evaluate(Eigen::VectorXd::Constant(1, 0.55));
  CHECK(ev.simulated[0] == Approx(60.5).epsilon(1e-14));
  CHECK(std::abs(ev.residuals[0]) < 1e-14);
  CHECK(ev.new_runs == 2);
  const auto runs = objective.runs_for(Eigen::VectorXd::Constant(1, 0.55));
  CHECK(objective.key_for(runs[0]).config_hash == evaluator.config_hash(runs[0]));
}
