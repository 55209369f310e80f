// `demcal sweep RIG.toml --key KEY --values LIST`: the single-factor sweep of the EDEM workflow. Runs
// the rig at each value of one config key with the same replicate seeds, prints the observable per
// value, fits a polynomial, optionally inverts it at a target and writes sweep.json, sweep.csv and a
// plot.
#include <Eigen/Dense>
#include <algorithm>
#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>

#include "apps/command.hpp"
#include "apps/rig_arguments.hpp"
#include "experiments/config.hpp"
#include "experiments/rig.hpp"
#include "experiments/sweep.hpp"
#include "optimizers/doe/polynomial_sweep.hpp"
#include "optimizers/report/gnuplot.hpp"

namespace po = boost::program_options;
namespace ex = demcal::experiments;
namespace opt = demcal::optimizers;

namespace {

std::string num(double v) { return opt::gnuplot_number(v); }
std::string short_num(double v) { return opt::gnuplot_short_number(v); }
std::string quoted(const std::string& s) { return opt::gnuplot_quoted(s); }

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

// "c2,c1,c0" (highest power first) -> ascending coefficients.
std::vector<double> parse_reference(const std::string& text) {
  std::vector<double> highest_first;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < part.size() && (part[used] == ' ' || part[used] == '\t')) ++used;
    if (part.empty() || used != part.size() || !std::isfinite(v))
      throw std::invalid_argument("--reference '" + text + "': '" + part +
                                  "' is not a number (expected coefficients highest power first, e.g. "
                                  "\"218.47,-14.891,2.4286\")");
    highest_first.push_back(v);
  }
  if (highest_first.empty() || text.back() == ',')
    throw std::invalid_argument("--reference '" + text + "': expected coefficients highest power first");
  return {highest_first.rbegin(), highest_first.rend()};
}

std::string status_name(opt::InversionStatus s) {
  switch (s) {
    case opt::InversionStatus::unique_root:
      return "unique_root";
    case opt::InversionStatus::no_root_in_range:
      return "no_root_in_range";
    case opt::InversionStatus::several_roots:
      return "several_roots";
  }
  return "";
}

nlohmann::json inversion_json(const opt::SweepInversion& inv, double target) {
  nlohmann::json j = {{"target", target},
                      {"status", status_name(inv.status)},
                      {"roots", inv.roots},
                      {"message", inv.message}};
  if (inv.status == opt::InversionStatus::no_root_in_range) {
    j["nearest_end"] = inv.nearest_end;
    j["nearest_end_response"] = inv.nearest_end_response;
  }
  return j;
}

nlohmann::json fit_json(const opt::PolynomialFit& fit, const std::string& variable,
                        const std::string& response) {
  return {
      {"degree", fit.degree()},
      {"coefficients_ascending", fit.coefficients},
      {"coefficients_highest_first", std::vector<double>(fit.coefficients.rbegin(), fit.coefficients.rend())},
      {"equation", fit.equation(variable, response)},
      {"r2", number_or_null(fit.r2)},
      {"x_min", fit.x_min},
      {"x_max", fit.x_max}};
}

int run(const std::vector<std::string>& args) {
  po::options_description opts(
      "demcal sweep RIG.toml --key KEY --values LIST [options]\n"
      "Runs the rig at each value of one config key (the same replicate seeds at every value), prints the\n"
      "observable per value and fits a polynomial to it");
  std::vector<std::string> sets;
  int replicates = 0, threads = 0, degree = 2;
  std::uint64_t seed = 0;
  double target = 0;
  std::string config_path, key, values_text, observable, reference_text, out_dir;
  opts.add_options()("help,h", "show this help")(
      "key", po::value(&key), "the config key to sweep, e.g. contact.stem-steel.restitution")(
      "values", po::value(&values_text),
      "comma-separated values (0.1,0.2,0.4) or start:stop:step (0.1:0.9:0.1)")(
      "set", po::value(&sets)->composing(), "override a config value: --set key=value (repeatable)")(
      "replicates", po::value(&replicates),
      "replicates per value (default: the config's `replicates`, else 1)")(
      "seed", po::value(&seed), "base seed (default: the config's `seed`, else 1)")(
      "threads", po::value(&threads)->default_value(0), "runs at once (0 = all cores)")(
      "observable", po::value(&observable), "observable to sweep (default: the rig's main observable)")(
      "degree", po::value(&degree)->default_value(2), "degree of the fitted polynomial")(
      "target", po::value(&target), "invert the fit at this observable value (e.g. the bench measurement)")(
      "reference", po::value(&reference_text),
      "a reference polynomial to compare with, coefficients highest power first: \"c2,c1,c0\"")(
      "out", po::value(&out_dir), "write sweep.json, sweep.csv and sweep.png (gnuplot) to this directory");
  po::variables_map vm;
  if (const auto exit_code = demcal::app::parse_rig_arguments(args, opts, config_path, vm)) return *exit_code;
  if (key.empty())
    throw std::invalid_argument("--key is required (e.g. --key contact.stem-steel.restitution)");
  if (!vm.count("values"))
    throw std::invalid_argument("--values is required for " + key +
                                " (comma-separated values or start:stop:step)");
  if (degree < 0 || degree > 10)
    throw std::invalid_argument("--degree " + std::to_string(degree) + ": expected a degree in 0..10");
  const std::vector<double> values = ex::parse_sweep_values(values_text, key);
  const double lo = *std::min_element(values.begin(), values.end());
  const double hi = *std::max_element(values.begin(), values.end());
  std::vector<double> reference;
  if (vm.count("reference")) reference = parse_reference(reference_text);

  ex::Config cfg = demcal::app::load_rig_config(config_path, sets, vm, replicates, seed);
  if (replicates < 1) throw std::invalid_argument("--replicates must be at least 1");

  ex::SweepSettings settings;
  settings.key = key;
  settings.values = values;
  settings.observable = observable;
  settings.seed = seed;
  settings.replicates = replicates;
  settings.threads = threads;
  std::cerr << "demcal sweep: " << key << " over " << values.size() << " value(s), " << replicates
            << " replicate(s) each, seed " << seed << "\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto progress = [&](int done, int total) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cerr << "  run " << done << "/" << total << " done, " << short_num(el) << " s elapsed, about "
              << short_num(el / done * (total - done)) << " s left\n";
  };
  const ex::SweepResult result = ex::run_sweep(cfg, settings, progress);

  std::printf("rig %s, %s against %s\n", result.rig.c_str(), result.observable.c_str(), key.c_str());
  std::printf("%14s %14s %12s %5s %8s\n", "value", "mean", "std", "n", "invalid");
  double cpu = 0;
  std::vector<double> xs, ys;
  for (const auto& p : result.points) {
    std::printf("%14.6g %14.6g %12.5g %5d %8d\n", p.value, p.summary.mean, p.summary.std, p.summary.n,
                p.summary.invalid);
    cpu += p.cpu_s;
    if (std::isfinite(p.summary.mean)) {
      xs.push_back(p.value);
      ys.push_back(p.summary.mean);
    }
  }
  const int runs = static_cast<int>(result.points.size()) * replicates;
  std::printf("wall time %.2f s, %.3g CPU-s per run (%d runs)\n", result.wall_s, cpu / runs, runs);

  const std::string variable = " " + key.substr(key.rfind('.') + 1);
  nlohmann::json j = ex::sweep_json(result);
  j["replicates"] = replicates;
  j["seed"] = seed;
  j["cpu_s_per_run"] = cpu / runs;

  std::optional<opt::PolynomialFit> fit;
  std::optional<opt::SweepInversion> inversion;
  std::set<double> distinct(xs.begin(), xs.end());
  if (static_cast<int>(distinct.size()) > degree) {
    fit = opt::fit_polynomial(
        Eigen::Map<const Eigen::VectorXd>(xs.data(), static_cast<Eigen::Index>(xs.size())),
        Eigen::Map<const Eigen::VectorXd>(ys.data(), static_cast<Eigen::Index>(ys.size())), degree);
    std::printf("fit: %s  (R^2 = %.4f)\n", fit->equation(variable, result.observable).c_str(), fit->r2);
    j["fit"] = fit_json(*fit, variable, result.observable);
  } else {
    std::printf(
        "no fit: a degree-%d polynomial needs more than %d distinct values with a valid mean, got %zu\n",
        degree, degree, distinct.size());
    j["fit"] = nullptr;
  }
  if (vm.count("target")) {
    if (fit) {
      inversion = opt::invert_polynomial(*fit, target);
      std::printf("inversion at %s = %g: %s\n", result.observable.c_str(), target,
                  inversion->message.c_str());
      j["inversion"] = inversion_json(*inversion, target);
    } else {
      std::printf("no inversion at %s = %g: there is no fit\n", result.observable.c_str(), target);
      j["inversion"] = nullptr;
    }
  }
  if (!reference.empty()) {
    const opt::PolynomialFit ref = opt::polynomial_from_coefficients(reference, lo, hi);
    std::printf("reference: %s\n", ref.equation(variable, result.observable).c_str());
    nlohmann::json r = fit_json(ref, variable, result.observable);
    r.erase("r2");
    if (vm.count("target")) {
      const opt::SweepInversion inv = opt::invert_polynomial(ref, target);
      std::printf("reference inversion at %g: %s\n", target, inv.message.c_str());
      r["inversion"] = inversion_json(inv, target);
    }
    j["reference"] = r;
  }

  if (!out_dir.empty()) {
    const std::filesystem::path dir(out_dir);
    std::filesystem::create_directories(dir);
    {
      std::ofstream f(dir / "sweep.json");
      if (!f) throw std::runtime_error("cannot write " + (dir / "sweep.json").string());
      f << j.dump(2) << "\n";
    }
    std::ostringstream csv, dat;
    csv << "value,mean,std,n,invalid";
    for (int i = 0; i < replicates; ++i) csv << ",replicate_" << i;
    csv << "\n";
    dat << "# " << key << " " << result.observable << "_mean std n\n";
    for (const auto& p : result.points) {
      const auto& s = p.summary;
      csv << num(p.value) << "," << (std::isfinite(s.mean) ? num(s.mean) : "") << ","
          << (std::isfinite(s.std) ? num(s.std) : "") << "," << s.n << "," << s.invalid;
      for (double v : s.values) csv << "," << (std::isfinite(v) ? num(v) : "");
      csv << "\n";
      if (std::isfinite(s.mean)) {
        const double sd = std::isfinite(s.std) ? s.std : 0.0;
        dat << num(p.value) << " " << num(s.mean) << " " << num(sd) << " " << s.n << "\n";
      }
    }
    opt::write_text_file(dir, "sweep.csv", csv.str());
    opt::write_text_file(dir, "sweep.dat", dat.str());

    const double pad = 0.05 * std::max(hi - lo, 1e-12);
    std::ostringstream body;
    if (fit) body << opt::gnuplot_polynomial("f", fit->coefficients);
    if (!reference.empty()) body << opt::gnuplot_polynomial("g", reference);
    body << "set title "
         << quoted(result.rig + ": " + result.observable + " against " + key + " (" +
                   std::to_string(replicates) + " replicates per value)")
         << "\nset xlabel " << quoted(key) << "\nset ylabel " << quoted(result.observable)
         << "\nset grid\nset key left top\nset samples 400\n"
         << "set xrange [" << num(lo - pad) << ":" << num(hi + pad) << "]\n";
    if (inversion && inversion->status == opt::InversionStatus::unique_root) {
      const double x = inversion->roots.front();
      body << "set arrow 1 from first " << num(x) << ", graph 0 to first " << num(x)
           << ", graph 1 nohead dt 3 lc rgb 'dark-green'\n"
           << "set label 1 " << quoted("fit inverts to " + short_num(x)) << " at first " << num(x)
           << ", graph 0.05 offset 1,0 tc rgb 'dark-green'\n";
    }
    body << "plot " << quoted("sweep.dat") << " using 1:2:3 with yerrorbars pt 7 lc rgb 'black' title "
         << quoted("simulated mean +- std");
    if (fit) {
      char r2[32];
      std::snprintf(r2, sizeof r2, "%.4f", fit->r2);
      body << ", \\\n     f(x) lw 2 lc rgb 'blue' title "
           << quoted("fit: " + fit->equation("x", "y") + ", R^2 = " + r2);
    }
    if (!reference.empty()) {
      const opt::PolynomialFit ref = opt::polynomial_from_coefficients(reference, lo, hi);
      body << ", \\\n     g(x) lw 2 dt 2 lc rgb 'orange-red' title "
           << quoted("reference: " + ref.equation("x", "y"));
    }
    if (vm.count("target"))
      body << ", \\\n     " << num(target) << " dt 4 lw 1 lc rgb 'red' title "
           << quoted("target " + short_num(target));
    body << "\n";
    const opt::PlotOutput plot = opt::render_gnuplot(dir, "sweep", body.str(), true, 900, 600);
    std::printf("wrote %s/sweep.json, sweep.csv%s\n", out_dir.c_str(),
                plot.rendered ? ", sweep.png" : (", sweep.gp (" + plot.message + ")").c_str());
  }
  return 0;
}

const demcal::app::CommandRegistration reg{
    {"sweep", "run a rig at each value of one parameter, fit a polynomial and invert it", run}};

}  // namespace
