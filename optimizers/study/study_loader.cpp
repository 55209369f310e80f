#include "optimizers/study/study_loader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

namespace demcal::optimizers {

namespace {

using experiments::Config;
using experiments::ConfigError;
using experiments::Range;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTiny = std::numeric_limits<double>::min();

std::string join(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

[[noreturn]] void fail(const Config& cfg, const std::string& key, const std::string& message) {
  throw ConfigError(cfg.origin() + ": key '" + key + "': " + message);
}

std::vector<std::string> string_list(const Config& cfg, const std::string& key) {
  std::vector<std::string> out;
  if (!cfg.has(key)) return out;
  cfg.mark_used(key);
  for (const auto& i : cfg.children(key)) out.push_back(cfg.get_string(join(key, i)));
  return out;
}

// Names as a TOML array of strings, each one of `allowed`.
std::vector<std::string> choice_list(const Config& cfg, const std::string& key,
                                     const std::vector<std::string>& allowed) {
  std::vector<std::string> out;
  if (!cfg.has(key)) return out;
  cfg.mark_used(key);
  for (const auto& i : cfg.children(key)) out.push_back(cfg.get_choice(join(key, i), allowed));
  return out;
}

// A numeric array whose elements are read one by one, so that range errors name their line.
std::vector<double> number_list(const Config& cfg, const std::string& key, std::size_t expected_size,
                                const std::string& what) {
  auto values = cfg.get_double_array(key);
  if (values.size() != expected_size)
    fail(cfg, key,
         "expected " + std::to_string(expected_size) + " numbers (" + what + "), got " +
             std::to_string(values.size()));
  return values;
}

std::vector<std::string> parameter_names(const objectives::ParameterSpace& space) {
  std::vector<std::string> names;
  for (const auto& p : space.parameters()) names.push_back(p.name);
  return names;
}

const objectives::Parameter* parameter_with_key(const objectives::ParameterSpace& space,
                                                const std::string& key) {
  for (const auto& p : space.parameters())
    if (p.key == key) return &p;
  return nullptr;
}

// ---- top-level pieces ----------------------------------------------------------------------------

objectives::ParameterSpace read_parameters(const Config& cfg) {
  objectives::ParameterSpace space;
  const auto indices = cfg.children("parameters");
  if (indices.empty())
    fail(cfg, "parameters", "missing (expected [[parameters]] tables with name, key, bounds)");
  for (const auto& i : indices) {
    const std::string base = join("parameters", i);
    objectives::Parameter p;
    p.name = cfg.get_string(join(base, "name"));
    p.key = cfg.get_string(join(base, "key"));
    const std::string bounds = join(base, "bounds");
    number_list(cfg, bounds, 2, "[lower, upper]");
    p.lower = cfg.get_double(join(bounds, "0"));
    p.upper = cfg.get_double(join(bounds, "1"), Range{p.lower + std::abs(p.lower) * 1e-12 + kTiny, kInf,
                                                      "an upper bound above the lower bound"});
    if (cfg.has(join(base, "fixed")))
      p.fixed =
          cfg.get_double(join(base, "fixed"), Range{p.lower, p.upper, "a fixed value inside the bounds"});
    try {
      space.add(p);
    } catch (const std::invalid_argument& e) {
      fail(cfg, join(base, "name"), e.what());
    }
  }
  if (space.free_size() == 0) fail(cfg, "parameters", "every parameter is fixed: nothing to calibrate");
  return space;
}

void read_rigs(const Config& cfg, const std::filesystem::path& directory,
               const objectives::ParameterSpace& space, bool load_configs, StudyDefinition& def) {
  const auto ids = cfg.subtable_keys("rigs");
  if (ids.empty()) fail(cfg, "rigs", "missing (expected [rigs.<id>] tables with a config path)");
  for (const auto& unexpected : cfg.children("rigs"))
    if (std::find(ids.begin(), ids.end(), unexpected) == ids.end())
      fail(cfg, join("rigs", unexpected), "expected a table [rigs." + unexpected + "]");
  const auto names = parameter_names(space);
  for (const auto& id : ids) {
    const std::string base = join("rigs", id);
    RigSpec spec;
    spec.id = id;
    const std::string config_text = cfg.get_string(join(base, "config"));
    spec.config_file = std::filesystem::path(config_text).is_absolute()
                           ? std::filesystem::path(config_text)
                           : cfg.directory_of(join(base, "config"), directory) / config_text;
    spec.overrides = string_list(cfg, join(base, "set"));
    spec.parameters = choice_list(cfg, join(base, "parameters"), names);

    objectives::StudyRig rig;
    rig.id = id;
    rig.replicates =
        static_cast<int>(cfg.get_int(join(base, "replicates"), 1, Range{1, 999, "a replicate count"}));
    for (const auto& name : spec.parameters) rig.parameter_keys.push_back(space.parameter(name).key);

    if (!load_configs) {
      def.rig_specs.push_back(std::move(spec));
      def.study.rigs.push_back(std::move(rig));
      continue;
    }
    Config rig_cfg;
    try {
      rig_cfg = Config::load(spec.config_file);
    } catch (const ConfigError& e) {
      fail(cfg, join(base, "config"), std::string("cannot load the rig config: ") + e.what());
    }
    for (std::size_t k = 0; k < spec.overrides.size(); ++k) {
      const std::string& text = spec.overrides[k];
      const std::string key = join(join(base, "set"), std::to_string(k));
      bool well_formed = false;
      try {
        well_formed = rig_cfg.set_assignment(text);
      } catch (const ConfigError& e) {
        fail(cfg, key, e.what());
      }
      if (!well_formed) fail(cfg, key, "expected \"key=value\", got \"" + text + "\"");
    }
    def.rig_configs.emplace(id, std::move(rig_cfg));
    def.rig_specs.push_back(std::move(spec));
    def.study.rigs.push_back(std::move(rig));
  }
}

std::vector<double> read_measurements(const Config& cfg, StudyDefinition& def, bool twin) {
  std::vector<std::string> rig_ids;
  for (const auto& r : def.study.rigs) rig_ids.push_back(r.id);
  std::vector<double> cvs;
  const auto indices = cfg.children("measurements");
  if (indices.empty()) fail(cfg, "measurements", "missing (expected [[measurements]] tables)");
  std::set<std::string> labels;
  for (const auto& i : indices) {
    const std::string base = join("measurements", i);
    objectives::Measurement m;
    m.rig = cfg.get_choice(join(base, "rig"), rig_ids);
    m.observable = cfg.get_string(join(base, "observable"));
    if (!labels.insert(m.label()).second)
      fail(cfg, join(base, "observable"), "'" + m.label() + "' is measured twice");
    // A twin study makes its own measured values, so there the bench value is optional.
    m.value = twin ? cfg.get_double(join(base, "value"), std::numeric_limits<double>::quiet_NaN())
                   : cfg.get_double(join(base, "value"));
    m.kind = objectives::parse_error_kind(cfg.get_choice(
        join(base, "error"), {"relative", "standardised", "standardized", "absolute"}, "relative"));
    m.weight = cfg.get_double(join(base, "weight"), 1.0, Range{0.0, kInf, "a non-negative weight"});
    const bool has_spread = cfg.has(join(base, "spread")), has_cv = cfg.has(join(base, "cv"));
    if (has_spread && has_cv) fail(cfg, join(base, "cv"), "give either spread or cv, not both");
    double cv = std::numeric_limits<double>::quiet_NaN();
    if (has_spread) m.spread = cfg.get_double(join(base, "spread"), Range{kTiny, kInf, "a positive spread"});
    if (has_cv) {
      cv = cfg.get_double(join(base, "cv"), Range{kTiny, kInf, "a positive coefficient of variation"});
      if (std::isfinite(m.value)) m.spread = cv * std::abs(m.value);
    }
    if (!has_spread && !has_cv && (m.kind == objectives::ErrorKind::standardised || twin))
      fail(cfg, join(base, "spread"),
           std::string("missing: ") +
               (twin ? "a twin study adds bench-like noise of this size"
                     : "a standardised error divides by the bench spread") +
               " (give spread = <bench standard deviation> or cv = <relative spread>)");
    if (m.kind == objectives::ErrorKind::relative && m.value == 0.0)
      fail(cfg, join(base, "value"), "a relative error needs a non-zero measured value");
    cvs.push_back(cv);
    def.study.measurements.push_back(std::move(m));
  }
  for (const auto& rig : def.study.rigs) {
    bool measured = false;
    for (const auto& m : def.study.measurements) measured = measured || m.rig == rig.id;
    if (!measured)
      fail(cfg, join("rigs", rig.id),
           "no measurement uses this rig; add a [[measurements]] entry for it or remove the rig");
  }
  return cvs;
}

// ---- strategy settings ---------------------------------------------------------------------------

// The observable of the only measurement on `rig`, or the one the file names at `key`.
std::string observable_for(const Config& cfg, const std::string& key, const StudyDefinition& def,
                           const std::string& rig) {
  std::vector<std::string> observables;
  for (const auto& m : def.study.measurements)
    if (m.rig == rig) observables.push_back(m.observable);
  if (cfg.has(key)) return cfg.get_choice(key, observables);
  if (observables.size() != 1)
    fail(cfg, key,
         "missing: rig '" + rig + "' has " + std::to_string(observables.size()) +
             " measurements, name the one this stage fits");
  return observables.front();
}

struct DefaultSweep {
  const char* key;
  const char* rig;
  double from, to, step;
};
// The study's sweeps (paper sections 3.1 to 3.3).
constexpr DefaultSweep kDefaultSweeps[] = {
    {"contact.stem-steel.restitution", "drop", 0.1, 0.9, 0.1},
    {"contact.stem-steel.static_friction", "slide", 0.1, 0.9, 0.1},
    {"contact.stem-steel.rolling_friction", "roll", 0.05, 0.15, 0.01},
};

// Degree, replicates and the value of not yet calibrated parameters: from `base`, else `defaults`.
void read_sweep_common(const Config& cfg, const std::string& base, const StudyDefinition& def,
                       const SweepSettings& defaults, SweepSettings& s) {
  const auto& p = def.study.space.parameter(s.parameter);
  s.degree = static_cast<int>(
      cfg.get_int(join(base, "degree"), defaults.degree, Range{1, 6, "a polynomial degree"}));
  s.replicates = static_cast<int>(
      cfg.get_int(join(base, "replicates"), defaults.replicates, Range{1, 999, "a replicate count"}));
  s.uncalibrated_value = cfg.get_double(join(base, "uncalibrated_value"), defaults.uncalibrated_value);
  for (const auto& q : def.study.space.parameters()) {
    const std::string key = join(join(base, "hold"), q.name);
    if (q.name != p.name && cfg.has(key)) s.hold[q.name] = cfg.get_double(key);
  }
  const int points = static_cast<int>(std::floor((s.to - s.from) / s.step + 1e-9)) + 1;
  if (points <= s.degree)
    fail(cfg, join(base, "step"),
         "the sweep has " + std::to_string(points) + " points, a degree-" + std::to_string(s.degree) +
             " fit needs at least " + std::to_string(s.degree + 1));
}

std::vector<SweepSettings> read_sweeps(const Config& cfg, const StudyDefinition& def) {
  const auto& space = def.study.space;
  std::vector<std::string> names = parameter_names(space), rig_ids;
  for (const auto& r : def.study.rigs) rig_ids.push_back(r.id);
  // [paper.sweep_defaults]: degree, replicates and uncalibrated_value of every sweep.
  SweepSettings defaults;
  defaults.degree = static_cast<int>(
      cfg.get_int("paper.sweep_defaults.degree", defaults.degree, Range{1, 6, "a polynomial degree"}));
  defaults.replicates = static_cast<int>(cfg.get_int("paper.sweep_defaults.replicates", defaults.replicates,
                                                     Range{1, 999, "a replicate count"}));
  defaults.uncalibrated_value =
      cfg.get_double("paper.sweep_defaults.uncalibrated_value", defaults.uncalibrated_value);
  std::vector<SweepSettings> sweeps;
  if (cfg.has("paper.sweeps")) {
    for (const auto& i : cfg.children("paper.sweeps")) {
      const std::string base = join("paper.sweeps", i);
      SweepSettings s;
      s.parameter = cfg.get_choice(join(base, "parameter"), names);
      const auto& p = space.parameter(s.parameter);
      if (p.fixed)
        fail(cfg, join(base, "parameter"), "parameter '" + p.name + "' is fixed; it cannot be swept");
      s.rig = cfg.get_choice(join(base, "rig"), rig_ids);
      s.observable = observable_for(cfg, join(base, "observable"), def, s.rig);
      const std::string range = join(base, "range");
      number_list(cfg, range, 2, "[from, to]");
      const Range inside{p.lower, p.upper, "a value inside the bounds of '" + p.name + "'"};
      s.from = cfg.get_double(join(range, "0"), inside);
      s.to = cfg.get_double(join(range, "1"),
                            Range{s.from + kTiny, p.upper, "an end above the start, inside the bounds"});
      s.step =
          cfg.get_double(join(base, "step"), Range{kTiny, s.to - s.from, "a positive step within the range"});
      read_sweep_common(cfg, base, def, defaults, s);
      sweeps.push_back(std::move(s));
    }
    return sweeps;
  }
  for (const auto& d : kDefaultSweeps) {
    const auto* p = parameter_with_key(space, d.key);
    if (!p || p->fixed || std::find(rig_ids.begin(), rig_ids.end(), d.rig) == rig_ids.end()) continue;
    SweepSettings s;
    s.parameter = p->name;
    s.rig = d.rig;
    s.observable = observable_for(cfg, "paper.sweeps", def, s.rig);
    s.from = std::max(d.from, p->lower);
    s.to = std::min(d.to, p->upper);
    s.step = d.step;
    if (!(s.to > s.from)) continue;
    read_sweep_common(cfg, "paper.sweep_defaults", def, defaults, s);
    sweeps.push_back(std::move(s));
  }
  return sweeps;
}

SteepestAscentSettings read_steepest_ascent(const Config& cfg, const StudyDefinition& def) {
  const std::string base = "paper.steepest_ascent";
  const auto& space = def.study.space;
  std::vector<std::string> rig_ids;
  for (const auto& r : def.study.rigs) rig_ids.push_back(r.id);
  SteepestAscentSettings s;
  // Default: the study's Table 1 path over the stem-stem parameters on the repose rig.
  const char* stem_keys[] = {"contact.stem-stem.restitution", "contact.stem-stem.static_friction",
                             "contact.stem-stem.rolling_friction"};
  std::vector<std::string> default_parameters;
  for (const char* key : stem_keys)
    if (const auto* p = parameter_with_key(space, key); p && !p->fixed) default_parameters.push_back(p->name);
  const bool table_1 = default_parameters.size() == 3;
  const bool has_repose = std::find(rig_ids.begin(), rig_ids.end(), "repose") != rig_ids.end();

  if (cfg.has(join(base, "parameters"))) {
    s.parameters = choice_list(cfg, join(base, "parameters"), parameter_names(space));
    for (std::size_t i = 0; i < s.parameters.size(); ++i)
      if (space.parameter(s.parameters[i]).fixed)
        fail(cfg, join(join(base, "parameters"), std::to_string(i)),
             "parameter '" + s.parameters[i] + "' is fixed");
  } else {
    s.parameters = default_parameters;
  }
  if (cfg.has(join(base, "rig")) || !has_repose) {
    s.rig = cfg.has(join(base, "rig")) ? cfg.get_choice(join(base, "rig"), rig_ids) : "";
  } else {
    s.rig = "repose";
  }
  s.steps = static_cast<int>(cfg.get_int(join(base, "steps"), 6, Range{2, 100, "a number of path steps"}));
  s.replicates =
      static_cast<int>(cfg.get_int(join(base, "replicates"), 1, Range{1, 999, "a replicate count"}));
  if (s.rig.empty() || s.parameters.empty()) {
    cfg.mark_used(base);
    return s;  // the paper strategy reports what is missing if it is asked for
  }
  s.observable = observable_for(cfg, join(base, "observable"), def, s.rig);
  const std::size_t k = s.parameters.size();
  const bool use_table_1 = table_1 && s.parameters == default_parameters;
  const std::vector<double> table_1_start{0.15, 0.20, 0.01}, table_1_step{0.10, 0.10, 0.02};
  if (cfg.has(join(base, "start")) || !use_table_1) {
    number_list(cfg, join(base, "start"), k, "one per path parameter");
    for (std::size_t i = 0; i < k; ++i) {
      const auto& p = space.parameter(s.parameters[i]);
      s.start.push_back(
          cfg.get_double(join(join(base, "start"), std::to_string(i)),
                         Range{p.lower, p.upper, "a start inside the bounds of '" + p.name + "'"}));
    }
  } else {
    s.start = table_1_start;
  }
  if (cfg.has(join(base, "step")) || !use_table_1) {
    number_list(cfg, join(base, "step"), k, "one per path parameter");
    for (std::size_t i = 0; i < k; ++i) {
      const auto& p = space.parameter(s.parameters[i]);
      const double n = s.steps - 1;
      s.step.push_back(cfg.get_double(join(join(base, "step"), std::to_string(i)),
                                      Range{(p.lower - s.start[i]) / n, (p.upper - s.start[i]) / n,
                                            "a step that keeps all " + std::to_string(s.steps) +
                                                " path points inside the bounds of '" + p.name + "'"}));
    }
  } else {
    s.step = table_1_step;
  }
  for (std::size_t i = 0; i < k; ++i) {
    const auto& p = space.parameter(s.parameters[i]);
    const double last = s.start[i] + (s.steps - 1) * s.step[i];
    if (last < p.lower - 1e-12 || last > p.upper + 1e-12)
      fail(cfg, join(base, "steps"),
           "the path's last point puts '" + p.name + "' at " + std::to_string(last) + ", outside its bounds");
  }
  return s;
}

CcdSettings read_ccd(const Config& cfg) {
  const std::string base = "paper.ccd";
  CcdSettings c;
  c.centre_points = static_cast<int>(
      cfg.get_int(join(base, "centre_points"), c.centre_points, Range{0, 100, "a count of centre points"}));
  if (cfg.has(join(base, "alpha")))
    c.alpha = cfg.get_double(join(base, "alpha"), Range{kTiny, 10.0, "a positive axial distance"});
  c.replicates = static_cast<int>(
      cfg.get_int(join(base, "replicates"), c.replicates, Range{1, 999, "a replicate count"}));
  c.model =
      parse_model_kind(cfg.get_choice(join(base, "model"), {"linear", "2fi", "quadratic"}, "quadratic"));
  c.grid_points =
      static_cast<int>(cfg.get_int(join(base, "grid_points"), c.grid_points, Range{3, 201, "a grid size"}));
  return c;
}

StartKind parse_start_kind(const Config& cfg, const std::string& key) {
  return cfg.get_choice(key, {"physics", "centre"}) == "physics" ? StartKind::physics : StartKind::centre;
}

// `<table>.start` is either a start kind ("physics" or "centre") or a table of named start values that
// replace the [direct] start's value of those parameters.
void read_start(const Config& cfg, const std::string& table, const objectives::ParameterSpace& space,
                std::optional<StartKind>& kind, objectives::ParameterMap& values) {
  const std::string key = join(table, "start");
  if (!cfg.has(key)) return;
  const auto tables = cfg.subtable_keys(table);
  if (std::find(tables.begin(), tables.end(), "start") == tables.end()) {
    kind = parse_start_kind(cfg, key);
    return;
  }
  for (std::size_t i = 0; i < space.free_size(); ++i) {
    const auto& p = space.free_parameter(i);
    const std::string name_key = join(key, p.name);
    if (cfg.has(name_key))
      values[p.name] =
          cfg.get_double(name_key, Range{p.lower, p.upper, "a start inside the bounds of '" + p.name + "'"});
  }
}

DirectSettings read_direct(const Config& cfg, const StudyDefinition& def) {
  DirectSettings s;
  if (cfg.has("direct.start")) s.start = parse_start_kind(cfg, "direct.start");
  const std::string key = "direct.replicates";
  if (cfg.has(key)) {
    cfg.mark_used(key);
    for (const auto& id : cfg.children(key)) {
      const std::string rig_key = join(key, id);
      bool known = false;
      for (const auto& r : def.study.rigs) known = known || r.id == id;
      if (!known) fail(cfg, rig_key, "'" + id + "' is not a rig of the study");
      s.replicates[id] = static_cast<int>(cfg.get_int(rig_key, Range{1, 999, "a replicate count"}));
    }
  }
  return s;
}

NloptSettings read_nlopt(const Config& cfg, const StudyDefinition& def) {
  NloptSettings s;
  auto& o = s.options;
  const std::string b = "nlopt";
  o.algorithm = cfg.get_string(join(b, "algorithm"), o.algorithm);
  o.local_algorithm = cfg.get_string(join(b, "local_algorithm"), o.local_algorithm);
  const std::vector<std::pair<std::string, std::string>> algorithms{
      {join(b, "algorithm"), o.algorithm}, {join(b, "local_algorithm"), o.local_algorithm}};
  for (const auto& [key, name] : algorithms) {
    try {
      nlopt_algorithm_by_name(name);
    } catch (const std::invalid_argument& e) {
      fail(cfg, key, e.what());
    }
  }
  o.max_evaluations = static_cast<int>(
      cfg.get_int(join(b, "max_evaluations"), o.max_evaluations, Range{1, 1e9, "an evaluation budget"}));
  o.max_rig_runs = static_cast<std::size_t>(cfg.get_int(join(b, "max_rig_runs"),
                                                        static_cast<std::int64_t>(def.max_rig_runs),
                                                        Range{0, 1e15, "a rig-run budget"}));
  o.xtol_abs = cfg.get_double(join(b, "xtol_abs"), 1e-3, Range{0, 1, "a tolerance in the unit box"});
  o.xtol_rel = cfg.get_double(join(b, "xtol_rel"), o.xtol_rel, Range{0, 1, "a relative tolerance"});
  o.ftol_abs = cfg.get_double(join(b, "ftol_abs"), o.ftol_abs, Range{0, kInf, "a tolerance"});
  o.ftol_rel = cfg.get_double(join(b, "ftol_rel"), o.ftol_rel, Range{0, 1, "a relative tolerance"});
  o.initial_step =
      cfg.get_double(join(b, "initial_step"), o.initial_step, Range{0, 1, "a step in the unit box"});
  o.stopval = cfg.get_double(join(b, "stopval"), o.stopval);
  o.population = static_cast<int>(cfg.get_int(join(b, "population"), 0, Range{0, 1e6, "a population size"}));
  o.random_seed =
      static_cast<std::uint64_t>(cfg.get_int(join(b, "random_seed"), 1, Range{0, 9.2e18, "a seed"}));
  read_start(cfg, b, def.study.space, s.start, s.start_values);
  s.local_uncertainty = cfg.get_bool(join(b, "local_uncertainty"), s.local_uncertainty);
  s.fd_step =
      cfg.get_double(join(b, "fd_step"), s.fd_step, Range{1e-6, 0.5, "a step as a fraction of the range"});
  return s;
}

CeresSettings read_ceres(const Config& cfg, const StudyDefinition& def) {
  CeresSettings s;
  auto& o = s.options;
  const std::string b = "ceres";
  o.max_iterations =
      static_cast<int>(cfg.get_int(join(b, "max_iterations"), 20, Range{1, 1e6, "an iteration budget"}));
  o.max_rig_runs = static_cast<std::size_t>(cfg.get_int(join(b, "max_rig_runs"),
                                                        static_cast<std::int64_t>(def.max_rig_runs),
                                                        Range{0, 1e15, "a rig-run budget"}));
  o.differences.step_fraction_of_range =
      cfg.get_double(join(b, "fd_step"), o.differences.step_fraction_of_range,
                     Range{1e-6, 0.5, "a step as a fraction of the range"});
  // fd_steps = {parameter = step}: steps of their own for some parameters (fractions of their ranges).
  const std::string steps_key = join(b, "fd_steps");
  if (cfg.has(steps_key)) {
    const auto& space = def.study.space;
    cfg.mark_used(steps_key);
    o.differences.step_fraction_per_parameter.assign(space.free_size(), std::nan(""));
    const auto names = space.free_names();
    for (const auto& name : cfg.children(steps_key)) {
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end())
        fail(cfg, join(steps_key, name), "'" + name + "' is not a free parameter of the study");
      o.differences.step_fraction_per_parameter[static_cast<std::size_t>(it - names.begin())] =
          cfg.get_double(join(steps_key, name),
                         Range{1e-6, 0.5, "a step as a fraction of the parameter's range"});
    }
  }
  o.differences.scheme = cfg.get_choice(join(b, "fd_scheme"), {"forward", "central"}, "forward") == "central"
                             ? DifferenceScheme::central
                             : DifferenceScheme::forward;
  o.trust_region = parse_trust_region(
      cfg.get_choice(join(b, "trust_region"), {"lm", "levenberg_marquardt", "dogleg"}, "lm"));
  o.function_tolerance = cfg.get_double(join(b, "function_tolerance"), 1e-6, Range{0, 1, "a tolerance"});
  o.gradient_tolerance = cfg.get_double(join(b, "gradient_tolerance"), 1e-10, Range{0, 1, "a tolerance"});
  o.parameter_tolerance = cfg.get_double(join(b, "parameter_tolerance"), 1e-4, Range{0, 1, "a tolerance"});
  read_start(cfg, b, def.study.space, s.start, s.start_values);
  return s;
}

void check_strategy_name(const Config& cfg, const std::string& key, const std::string& name) {
  if (name == "paper" || name == "ceres" || name == "nlopt") return;
  if (name.rfind("nlopt:", 0) == 0) {
    try {
      nlopt_algorithm_by_name(name.substr(6));
    } catch (const std::invalid_argument& e) {
      fail(cfg, key, e.what());
    }
    return;
  }
  fail(cfg, key, "unknown strategy '" + name + "' (expected paper, nlopt:<ALGORITHM> or ceres)");
}

TwinSettings read_twin(const Config& cfg, const objectives::ParameterSpace& space) {
  TwinSettings t;
  for (const auto& p : space.parameters()) {
    const std::string key = join("truth", p.name);
    const Range inside{p.lower, p.upper, "a true value inside the bounds of '" + p.name + "'"};
    if (p.fixed) {
      t.truth[p.name] = cfg.get_double(key, *p.fixed, inside);
    } else {
      t.truth[p.name] = cfg.get_double(key, inside);
    }
  }
  t.seed = static_cast<std::uint64_t>(cfg.get_int("twin.seed", 7919, Range{0, 9.2e18, "a seed"}));
  t.noise_scale = cfg.get_double("twin.noise_scale", 1.0, Range{0.0, 100.0, "a noise scale"});
  return t;
}

}  // namespace

StudyDefinition parse_study(const Config& cfg, const std::filesystem::path& file,
                            const std::filesystem::path& directory, const StudyLoadOptions& options) {
  StudyDefinition def;
  def.file = file;
  def.name = cfg.get_string("name", file.stem().string());
  def.study.seed = static_cast<std::uint64_t>(cfg.get_int("seed", 1, Range{0, 9.2e18, "a seed"}));
  def.study.seed_policy = objectives::parse_seed_policy(
      cfg.get_choice("seed_policy", {"crn", "common", "common_random_numbers", "independent"}, "crn"));
  def.threads = static_cast<int>(cfg.get_int("threads", 0, Range{0, 4096, "a thread count"}));
  def.max_rig_runs =
      static_cast<std::size_t>(cfg.get_int("budgets.max_rig_runs", 0, Range{0, 1e15, "a rig-run budget"}));
  const bool twin = cfg.has("truth");

  def.study.space = read_parameters(cfg);
  read_rigs(cfg, directory, def.study.space, options.load_rig_configs, def);
  def.measurement_cv = read_measurements(cfg, def, twin);

  def.strategies = string_list(cfg, "strategies");
  if (def.strategies.empty()) def.strategies = {"paper", "nlopt:LN_BOBYQA", "ceres"};
  for (std::size_t i = 0; i < def.strategies.size(); ++i)
    check_strategy_name(cfg, join("strategies", std::to_string(i)), def.strategies[i]);

  def.paper.verify = cfg.get_bool("paper.verify", true);
  def.paper.sweeps = read_sweeps(cfg, def);
  def.paper.steepest_ascent = read_steepest_ascent(cfg, def);
  def.paper.ccd = read_ccd(cfg);
  def.direct = read_direct(cfg, def);
  def.nlopt = read_nlopt(cfg, def);
  def.ceres = read_ceres(cfg, def);
  if (twin) def.twin = read_twin(cfg, def.study.space);

  cfg.require_all_used();
  return def;
}

StudyDefinition load_study(const std::filesystem::path& file, const StudyLoadOptions& options) {
  const Config cfg = Config::load(file);
  return parse_study(cfg, file, file.parent_path(), options);
}

std::size_t StudyDefinition::rig_index(const std::string& id) const {
  for (std::size_t i = 0; i < study.rigs.size(); ++i)
    if (study.rigs[i].id == id) return i;
  throw std::invalid_argument("study '" + name + "' has no rig '" + id + "'");
}

const objectives::Measurement& StudyDefinition::measurement_of(const std::string& rig,
                                                               const std::string& observable) const {
  for (const auto& m : study.measurements)
    if (m.rig == rig && m.observable == observable) return m;
  throw std::invalid_argument("study '" + name + "' has no measurement of '" + rig + "." + observable + "'");
}

}  // namespace demcal::optimizers
