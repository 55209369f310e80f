#include "experiments/sweep.hpp"

#include <omp.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "experiments/result_json.hpp"
#include "experiments/seeds.hpp"

namespace demcal::experiments {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

double parse_number(const std::string& text, const std::string& key, const std::string& list,
                    const std::string& what) {
  const std::string t = trim(text);
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (t.empty() || used != t.size() || !std::isfinite(v))
    throw std::invalid_argument("--values '" + list + "' for " + key + ": " + what + " '" + t +
                                "' is not a number (expected comma-separated numbers or start:stop:step)");
  return v;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

std::vector<double> parse_sweep_values(const std::string& list, const std::string& key) {
  if (trim(list).empty())
    throw std::invalid_argument("--values for " + key +
                                " is empty: expected comma-separated numbers or start:stop:step");
  std::vector<double> values;
  if (list.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(list);
    for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
    if (list.back() == ':') parts.push_back("");
    if (parts.size() != 3)
      throw std::invalid_argument("--values '" + list + "' for " + key +
                                  ": expected start:stop:step (three numbers), got " +
                                  std::to_string(parts.size()) + " fields");
    const double start = parse_number(parts[0], key, list, "start");
    const double stop = parse_number(parts[1], key, list, "stop");
    const double step = parse_number(parts[2], key, list, "step");
    if (!(step > 0))
      throw std::invalid_argument("--values '" + list + "' for " + key + ": the step must be > 0");
    if (stop < start)
      throw std::invalid_argument("--values '" + list + "' for " + key + ": stop is below start");
    const double count = (stop - start) / step;
    if (count > 1e5)
      throw std::invalid_argument("--values '" + list + "' for " + key + ": more than 100000 values");
    const auto n = static_cast<long>(std::floor(count + 1e-9));
    // Round each value to 12 significant digits of the step's scale: 0.1 + 2 * 0.1 prints as 0.3.
    const double scale =
        std::pow(10.0, 12 - std::ceil(std::log10(std::max(std::abs(start), std::abs(stop)) + step)));
    for (long i = 0; i <= n; ++i)
      values.push_back(std::round((start + static_cast<double>(i) * step) * scale) / scale);
  } else {
    std::stringstream ss(list);
    for (std::string part; std::getline(ss, part, ',');)
      values.push_back(parse_number(part, key, list, "value"));
    if (list.back() == ',') parse_number("", key, list, "value");
  }
  return values;
}

std::string main_observable(const std::string& rig) {
  if (rig == "drop") return "rebound_height_mm";
  if (rig == "slide") return "sliding_angle_deg";
  if (rig == "roll") return "rolling_distance_mm";
  if (rig == "repose") return "repose_angle_deg";
  if (rig == "screw") return "mass_flow_kg_s";
  return "";
}

SweepResult run_sweep(const Config& cfg, const SweepSettings& settings, const SweepProgress& progress) {
  if (settings.values.empty()) throw std::invalid_argument("sweep of " + settings.key + ": no values");
  if (settings.replicates < 1)
    throw std::invalid_argument("sweep of " + settings.key + ": replicates must be at least 1, got " +
                                std::to_string(settings.replicates));
  if (settings.key.empty()) throw ConfigError("sweep: the key is empty (expected a dotted config key)");
  // A copy: the keys the sweep reads are recorded in it, as in the copies its runs read, not in `cfg`.
  const Config base = cfg;  // NOLINT(performance-unnecessary-copy-initialization)
  if (!base.has(settings.key))
    throw ConfigError(
        "sweep key '" + settings.key + "' is not in the config " + cfg.origin() +
        " (expected an existing numeric key such as contact.stem-steel.restitution; add it with "
        "--set " +
        settings.key + "=VALUE)");
  try {
    // A copy, so that this check does not count as a use of the key in the sweep's config.
    const Config probe = base;  // NOLINT(performance-unnecessary-copy-initialization)
    probe.get_double(settings.key);
  } catch (const ConfigError& e) {
    throw ConfigError("sweep key '" + settings.key + "': expected a number in the config: " + e.what());
  }

  SweepResult result;
  result.rig = rig_name(base);
  const RigFunction& rig = find_rig(result.rig);
  result.key = settings.key;
  result.observable = settings.observable.empty() ? main_observable(result.rig) : settings.observable;
  result.config = base;
  const int reps = settings.replicates;
  for (int i = 0; i < reps; ++i)
    result.seeds.push_back(derive_seed(settings.seed, static_cast<std::uint64_t>(i)));

  const int points = static_cast<int>(settings.values.size());
  const int total = points * reps;
  std::vector<Config> configs;
  configs.reserve(points);
  for (double v : settings.values) {
    Config c = base;
    c.set(settings.key, v);
    configs.push_back(std::move(c));
  }

  std::vector<RigResult> runs(total);
  std::vector<double> cpu(total, 0.0);
  std::vector<std::exception_ptr> errors(total);
  std::atomic<int> next{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  int done = 0;
  std::string missing_message;
  const auto t0 = std::chrono::steady_clock::now();

  auto worker = [&] {
    for (int job = next++; job < total && !stop; job = next++) {
      const int point = job / reps, replicate = job % reps;
      try {
        const Config copy = configs[point];
        RunContext context;
        context.seed = result.seeds[replicate];
        context.threads = 1;
        const double c0 = thread_cpu_seconds();
        runs[job] = rig(copy, context);
        cpu[job] = thread_cpu_seconds() - c0;
      } catch (...) {
        errors[job] = std::current_exception();
        stop = true;
      }
      std::lock_guard lock(mutex);
      if (!errors[job] && result.observable.empty() && !runs[job].observables.empty())
        result.observable = runs[job].observables.begin()->first;
      if (!errors[job] && !runs[job].observables.count(result.observable) && !stop) {
        std::string known;
        for (const auto& [name, v] : runs[job].observables) known += (known.empty() ? "" : ", ") + name;
        missing_message = "unknown observable '" + result.observable + "' for rig " + result.rig +
                          " (expected one of: " + (known.empty() ? "none reported" : known) + ")";
        stop = true;
      }
      ++done;
      if (progress && !stop) progress(done, total);
    }
  };
  const int threads = std::min(settings.threads > 0 ? settings.threads : omp_get_max_threads(), total);
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<size_t>(threads));
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& t : pool) t.join();
  }
  for (const std::exception_ptr& e : errors) {
    if (!e) continue;
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& ex) {
      throw std::runtime_error("sweep of " + settings.key + ": " + ex.what());
    }
  }
  if (!missing_message.empty()) throw std::invalid_argument(missing_message);
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  for (const auto& [name, v] : runs.front().observables) result.observables.push_back(name);
  for (int p = 0; p < points; ++p) {
    const auto first = runs.begin() + static_cast<std::ptrdiff_t>(p) * reps;
    const std::vector<RigResult> slice(first, first + reps);
    SweepPoint point;
    point.value = settings.values[p];
    point.summary = summarise(slice).at(result.observable);
    for (int i = 0; i < reps; ++i) point.cpu_s += cpu[p * reps + i];
    result.points.push_back(std::move(point));
  }
  return result;
}

nlohmann::json sweep_json(const SweepResult& result) {
  nlohmann::json values = nlohmann::json::array(), points = nlohmann::json::array();
  for (const SweepPoint& p : result.points) {
    values.push_back(p.value);
    nlohmann::json runs = nlohmann::json::array();
    for (double v : p.summary.values) runs.push_back(number_or_null(v));
    points.push_back({{"value", p.value},
                      {"mean", number_or_null(p.summary.mean)},
                      {"std", number_or_null(p.summary.std)},
                      {"n", p.summary.n},
                      {"invalid", p.summary.invalid},
                      {"values", std::move(runs)},
                      {"cpu_s", p.cpu_s}});
  }
  return {{"rig", result.rig},
          {"key", result.key},
          {"observable", result.observable},
          {"values", std::move(values)},
          {"points", std::move(points)},
          {"seeds", result.seeds},
          {"observables", result.observables},
          {"config", result.config.to_json()},
          {"wall_s", result.wall_s},
          {"demcal", build_identity_json()}};
}

}  // namespace demcal::experiments
