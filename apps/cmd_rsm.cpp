// `demcal rsm`: fit a response surface to a table of design runs (the study's CCD step), print its
// ANOVA and coded equation, and optionally the set of factor settings that reach a target response.
#include <boost/program_options.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "apps/command.hpp"
#include "optimizers/doe/designs.hpp"
#include "optimizers/doe/numeric_table.hpp"
#include "optimizers/doe/rsm_fit.hpp"
#include "optimizers/doe/target_set.hpp"

namespace demcal::app {
namespace {

namespace po = boost::program_options;
namespace opt = demcal::optimizers;
using Json = nlohmann::ordered_json;

std::vector<std::string> split_list(const std::string& text, const std::string& option) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    const auto first = item.find_first_not_of(' ');
    const auto last = item.find_last_not_of(' ');
    if (first == std::string::npos)
      throw std::invalid_argument("--" + option + " '" + text + "': empty name in the list");
    items.push_back(item.substr(first, last - first + 1));
  }
  if (items.empty())
    throw std::invalid_argument("--" + option + ": expected a comma-separated list of column names");
  return items;
}

Json number_or_null(double value) { return std::isfinite(value) ? Json(value) : Json(nullptr); }

Json optional_or_null(const std::optional<double>& value) {
  return value && std::isfinite(*value) ? Json(*value) : Json(nullptr);
}

Json fit_to_json(const opt::RsmFit& fit) {
  Json out;
  Json coefficients = Json::object();
  for (size_t t = 0; t < fit.surface.terms.size(); ++t)
    coefficients[fit.surface.terms[t].name] = fit.surface.coefficients[static_cast<Eigen::Index>(t)];
  out["coefficients"] = coefficients;
  Json rows = Json::array();
  for (const auto& row : fit.anova.rows())
    rows.push_back({{"source", row.source},
                    {"ss", row.ss},
                    {"df", row.df},
                    {"ms", optional_or_null(row.ms)},
                    {"f", optional_or_null(row.f)},
                    {"p", optional_or_null(row.p)}});
  out["anova"] = rows;
  out["r2"] = number_or_null(fit.anova.r2);
  out["r2_adj"] = number_or_null(fit.anova.r2_adj);
  out["r2_pred"] = number_or_null(fit.anova.r2_pred);
  out["cv_percent"] = number_or_null(fit.anova.cv_percent);
  const auto& lof = fit.anova.lack_of_fit;
  out["lack_of_fit"] = lof ? Json{{"ss", lof->ss},
                                  {"df", lof->df},
                                  {"f", optional_or_null(lof->f)},
                                  {"p", optional_or_null(lof->p)}}
                           : Json(nullptr);
  const auto& pe = fit.anova.pure_error;
  out["pure_error"] = pe ? Json{{"ss", pe->ss}, {"df", pe->df}} : Json(nullptr);
  out["equation"] = fit.surface.equation();
  return out;
}

Json point_to_json(const opt::TargetPoint& point, const std::vector<std::string>& factors) {
  Json p = Json::object();
  for (size_t j = 0; j < factors.size(); ++j) p[factors[j]] = point.x[static_cast<Eigen::Index>(j)];
  p["predicted"] = point.predicted;
  return p;
}

Json target_set_to_json(const opt::TargetSet& set, const std::vector<std::string>& factors,
                        const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  Json out;
  out["target"] = set.target;
  out["count"] = set.points.size();
  out["unique"] = set.unique;
  Json bounds = Json::object(), extent = Json::object();
  for (size_t j = 0; j < factors.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    bounds[factors[j]] = {lower[i], upper[i]};
    extent[factors[j]] = set.empty() ? Json(nullptr) : Json{set.extent_min[i], set.extent_max[i]};
  }
  out["bounds"] = bounds;
  out["extent"] = extent;
  out["closest_to_centre"] =
      set.closest_to_centre ? point_to_json(*set.closest_to_centre, factors) : Json(nullptr);
  Json points = Json::array();
  for (const auto& p : set.points) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < p.x.size(); ++j) row.push_back(p.x[j]);
    row.push_back(p.predicted);
    points.push_back(row);
  }
  out["points_columns"] = factors;
  out["points_columns"].push_back("predicted");
  out["points"] = points;
  return out;
}

void print_target_set(const opt::TargetSet& set, const std::vector<std::string>& factors) {
  std::printf(
      "\nTarget %.6g: %zu points on the iso-surface inside the design's range; %s\n", set.target,
      set.points.size(),
      set.empty() ? "no solution" : (set.unique ? "unique" : "NOT unique (a whole set of settings fits)"));
  if (set.empty()) return;
  for (size_t j = 0; j < factors.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    std::printf("  %-8s %10.4g .. %.4g\n", factors[j].c_str(), set.extent_min[i], set.extent_max[i]);
  }
  if (set.closest_to_centre) {
    std::printf("  closest to the design centre:");
    for (size_t j = 0; j < factors.size(); ++j)
      std::printf(" %s = %.4g", factors[j].c_str(), set.closest_to_centre->x[static_cast<Eigen::Index>(j)]);
    std::printf("  (predicted %.6g)\n", set.closest_to_centre->predicted);
  }
}

int run_rsm(const std::vector<std::string>& args) {
  po::options_description options("demcal rsm TABLE.csv --factors A,B,C --response y [options]");
  options.add_options()("help,h", "print this help")("table", po::value<std::string>(),
                                                     "CSV of design runs ('#' comments, header row)")(
      "factors", po::value<std::string>(), "comma-separated factor columns, in model order")(
      "response", po::value<std::string>(), "response column")(
      "model", po::value<std::string>()->default_value("quadratic"), "quadratic | 2fi | linear")(
      "json", po::value<std::string>(), "write coefficients, ANOVA and fit statistics to this JSON file")(
      "target", po::value<double>(),
      "also solve for the factor settings whose predicted response equals this")(
      "grid", po::value<int>()->default_value(21), "grid points per factor for the --target solution set")(
      "exact-alpha",
      "read coded levels within 5e-4 of the rotatable alpha (2^k)^(1/4) as that exact value "
      "(tables that print 1.682 for 1.68179)");
  po::positional_options_description positional;
  positional.add("table", 1);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(options).positional(positional).run(), vm);
  po::notify(vm);
  if (vm.count("help")) {
    std::cout << options << "\n";
    return 0;
  }
  for (const char* required : {"table", "factors", "response"})
    if (!vm.count(required)) {
      std::cerr << "demcal rsm: missing "
                << (std::string(required) == "table" ? "TABLE.csv" : "--" + std::string(required)) << "\n"
                << options << "\n";
      return 1;
    }

  const std::string path = vm["table"].as<std::string>();
  const auto factors = split_list(vm["factors"].as<std::string>(), "factors");
  const std::string response = vm["response"].as<std::string>();
  opt::ModelKind kind;
  try {
    kind = opt::parse_model_kind(vm["model"].as<std::string>());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--") + e.what());
  }

  const opt::NumericTable table = opt::read_numeric_csv(path);
  const Eigen::MatrixXd columns = table.columns_named(factors);
  const Eigen::MatrixXd runs = vm.count("exact-alpha") ? opt::snap_to_rotatable_alpha(columns) : columns;
  const Eigen::VectorXd y = table.column(response);
  if (runs.rows() == 0) throw std::runtime_error(path + ": no data rows");
  const opt::RsmFit fit = opt::fit_response_surface(runs, y, factors, kind, response);

  std::printf("%s: %s model of %s in %zu factors, %ld runs\n\n", path.c_str(), opt::to_string(kind).c_str(),
              response.c_str(), factors.size(), static_cast<long>(runs.rows()));
  std::cout << opt::format_anova_table(fit.anova) << "\n" << fit.surface.equation() << "\n";

  Json out = fit_to_json(fit);
  if (vm.count("target")) {
    opt::TargetSetOptions target_options;
    target_options.grid_points = vm["grid"].as<int>();
    const Eigen::VectorXd lower = runs.colwise().minCoeff().transpose();
    const Eigen::VectorXd upper = runs.colwise().maxCoeff().transpose();
    const opt::TargetSet set =
        opt::solve_target_set(fit.surface, lower, upper, vm["target"].as<double>(), target_options);
    print_target_set(set, factors);
    out["target_set"] = target_set_to_json(set, factors, lower, upper);
  }
  if (vm.count("json")) {
    const std::string json_path = vm["json"].as<std::string>();
    std::ofstream file(json_path);
    if (!file) throw std::runtime_error("--json " + json_path + ": cannot open the file for writing");
    file << out.dump(2) << "\n";
    if (!file) throw std::runtime_error("--json " + json_path + ": write failed");
  }
  return 0;
}

const CommandRegistration registration{Command{
    "rsm", "fit a response surface (ANOVA, coded equation, target set) to a CSV of design runs", run_rsm}};

}  // namespace
}  // namespace demcal::app
