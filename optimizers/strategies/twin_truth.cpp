#include "optimizers/strategies/twin_truth.hpp"

#include <cmath>
#include <stdexcept>

#include "experiments/seeds.hpp"

namespace demcal::optimizers {

namespace {

// Stream of the noise of measurement k, apart from every replicate stream.
constexpr std::uint64_t kNoiseStream = 0x6e6f697365000000ull;

double unit_open(std::uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;  // in (0, 1)
}

}  // namespace

double standard_normal(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t state = experiments::derive_seed(seed, stream);
  const double u1 = unit_open(experiments::splitmix64_next(state));
  const double u2 = unit_open(experiments::splitmix64_next(state));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

TwinTruth synthesise_measurements(const StudyDefinition& def, RunLedger& ledger, int threads) {
  if (!def.twin)
    throw std::invalid_argument(def.file.string() + ": not a twin study (it has no [truth] table)");
  const TwinSettings& twin = *def.twin;

  // Every parameter fixed at its true value; measurement values are placeholders, only the simulated
  // means are used.
  objectives::Study truth_study = def.study;
  truth_study.seed = twin.seed;
  objectives::ParameterSpace fixed_space;
  for (auto p : def.study.space.parameters()) {
    p.fixed = twin.truth.at(p.name);
    p.lower = std::min(p.lower, *p.fixed);
    p.upper = std::max(p.upper, *p.fixed);
    fixed_space.add(p);
  }
  truth_study.space = fixed_space;
  for (auto& m : truth_study.measurements) {
    m.value = 1.0;
    m.kind = objectives::ErrorKind::absolute;
  }
  const std::size_t runs_before = ledger.runs();
  objectives::StudyObjective objective(truth_study, ledger.run_function(), ledger.objective_options(threads));
  const objectives::Evaluation at_truth = objective.evaluate(Eigen::VectorXd(0));

  TwinTruth out;
  out.truth = twin.truth;
  for (std::size_t k = 0; k < def.study.measurements.size(); ++k) {
    const auto& m = def.study.measurements[k];
    const double sim = at_truth.simulated[static_cast<Eigen::Index>(k)];
    if (!std::isfinite(sim))
      throw std::runtime_error("twin study: rig '" + m.rig + "' gave no measurable " + m.observable +
                               " at the true parameters");
    const double cv = k < def.measurement_cv.size() ? def.measurement_cv[k] : std::nan("");
    const double sd = twin.noise_scale * (std::isfinite(cv) ? cv * std::abs(sim) : m.spread);
    out.simulated.push_back(sim);
    out.noise_std.push_back(sd);
    out.measured.push_back(sim + sd * standard_normal(twin.seed, kNoiseStream + k));
  }
  out.rig_runs = ledger.runs() - runs_before;
  return out;
}

NoiseFloor noise_floor(const objectives::Study& study, const TwinTruth& twin, RunLedger& ledger,
                       int threads) {
  const std::size_t runs_before = ledger.runs();
  objectives::StudyObjective objective(study, ledger.run_function(), ledger.objective_options(threads));
  const objectives::Evaluation at_truth = objective.evaluate(study.space.free_vector(twin.truth));
  NoiseFloor floor;
  floor.error = at_truth.scalar;
  for (Eigen::Index k = 0; k < at_truth.simulated.size(); ++k)
    floor.simulated.push_back(at_truth.simulated[k]);
  floor.rig_runs = ledger.runs() - runs_before;
  return floor;
}

objectives::Study with_measured_values(const StudyDefinition& def, const std::vector<double>& measured) {
  objectives::Study study = def.study;
  if (measured.size() != study.measurements.size())
    throw std::invalid_argument("twin study: " + std::to_string(measured.size()) + " synthetic values for " +
                                std::to_string(study.measurements.size()) + " measurements");
  for (std::size_t k = 0; k < measured.size(); ++k) {
    auto& m = study.measurements[k];
    m.value = measured[k];
    const double cv = k < def.measurement_cv.size() ? def.measurement_cv[k] : std::nan("");
    if (std::isfinite(cv)) m.spread = cv * std::abs(m.value);
  }
  return study;
}

}  // namespace demcal::optimizers
