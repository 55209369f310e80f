#include "optimizers/doe/anova.hpp"

#include <algorithm>
#include <boost/math/distributions/fisher_f.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "optimizers/doe/least_squares.hpp"

namespace demcal::optimizers {

namespace {

constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();

std::optional<double> upper_tail_p(double f, int df_numerator, int df_denominator) {
  if (!std::isfinite(f) || df_numerator <= 0 || df_denominator <= 0) return std::nullopt;
  const boost::math::fisher_f_distribution<double> distribution(df_numerator, df_denominator);
  return boost::math::cdf(boost::math::complement(distribution, std::max(f, 0.0)));
}

AnovaRow make_row(std::string source, double ss, int df) {
  AnovaRow row{std::move(source), std::max(ss, 0.0), df, std::nullopt, std::nullopt, std::nullopt};
  if (df > 0) row.ms = row.ss / df;
  return row;
}

// F test of a row against a denominator mean square; left undefined when that mean square vanishes.
void add_f_test(AnovaRow& row, const AnovaRow& denominator) {
  if (!row.ms || !denominator.ms || !(*denominator.ms > 0.0)) return;
  row.f = *row.ms / *denominator.ms;
  row.p = upper_tail_p(*row.f, row.df, denominator.df);
}

bool same_design_point(const Eigen::MatrixXd& runs, Eigen::Index a, Eigen::Index b) {
  for (Eigen::Index j = 0; j < runs.cols(); ++j) {
    const double x = runs(a, j), y = runs(b, j);
    if (std::abs(x - y) > 1e-9 * std::max({1.0, std::abs(x), std::abs(y)})) return false;
  }
  return true;
}

// Sum of squares of the responses about their replicate-group means, and its degrees of freedom.
std::pair<double, int> pure_error(const Eigen::MatrixXd& runs, const Eigen::VectorXd& y) {
  const Eigen::Index n = runs.rows();
  std::vector<Eigen::Index> group(static_cast<size_t>(n), -1);
  int groups = 0;
  double ss = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (group[static_cast<size_t>(i)] >= 0) continue;
    std::vector<Eigen::Index> members{i};
    group[static_cast<size_t>(i)] = groups;
    for (Eigen::Index j = i + 1; j < n; ++j)
      if (group[static_cast<size_t>(j)] < 0 && same_design_point(runs, i, j)) {
        group[static_cast<size_t>(j)] = groups;
        members.push_back(j);
      }
    double mean = 0.0;
    for (auto m : members) mean += y[m];
    mean /= static_cast<double>(members.size());
    for (auto m : members) ss += (y[m] - mean) * (y[m] - mean);
    ++groups;
  }
  return {ss, static_cast<int>(n) - groups};
}

Eigen::MatrixXd without_column(const Eigen::MatrixXd& x, Eigen::Index column) {
  Eigen::MatrixXd reduced(x.rows(), x.cols() - 1);
  reduced.leftCols(column) = x.leftCols(column);
  reduced.rightCols(x.cols() - column - 1) = x.rightCols(x.cols() - column - 1);
  return reduced;
}

std::string format_optional(const std::optional<double>& value, const char* format) {
  if (!value) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, *value);
  return buffer;
}

std::string format_p(const std::optional<double>& p) {
  if (!p) return "";
  if (*p < 1e-4) return "< 0.0001";
  return format_optional(p, "%.4f");
}

}  // namespace

std::vector<AnovaRow> AnovaTable::rows() const {
  std::vector<AnovaRow> all{model};
  all.insert(all.end(), terms.begin(), terms.end());
  all.push_back(residual);
  if (lack_of_fit) all.push_back(*lack_of_fit);
  if (pure_error) all.push_back(*pure_error);
  all.push_back(cor_total);
  return all;
}

const AnovaRow& AnovaTable::term(const std::string& name) const {
  for (const auto& row : terms)
    if (row.source == name) return row;
  throw std::out_of_range("ANOVA table: no term '" + name + "'");
}

AnovaTable analyse_variance(const Eigen::MatrixXd& runs, const Eigen::VectorXd& y,
                            const std::vector<ModelTerm>& terms) {
  if (terms.empty() || !terms.front().is_intercept())
    throw std::invalid_argument("analyse_variance: the first model term must be the intercept");
  const Eigen::MatrixXd x = model_matrix(runs, terms);
  const LeastSquaresFit full = least_squares(x, y);
  const auto n = static_cast<int>(y.size());
  const auto p = static_cast<int>(terms.size());

  AnovaTable table;
  table.mean = y.mean();
  const double total_ss = (y.array() - table.mean).matrix().squaredNorm();
  table.cor_total = make_row("Cor Total", total_ss, n - 1);
  table.cor_total.ms.reset();
  table.residual = make_row("Residual", full.residual_ss, n - p);
  table.model = make_row("Model", total_ss - full.residual_ss, p - 1);
  add_f_test(table.model, table.residual);

  // Partial (Type III) sum of squares: what the fit loses when only this term is dropped.
  for (int t = 1; t < p; ++t) {
    const LeastSquaresFit reduced = least_squares(without_column(x, t), y);
    AnovaRow row = make_row(terms[static_cast<size_t>(t)].name, reduced.residual_ss - full.residual_ss, 1);
    add_f_test(row, table.residual);
    table.terms.push_back(row);
  }

  const auto [pure_ss, pure_df] = pure_error(runs, y);
  const int lack_df = (n - p) - pure_df;
  if (pure_df > 0) {
    table.pure_error = make_row("Pure Error", pure_ss, pure_df);
    if (lack_df > 0) {
      table.lack_of_fit = make_row("Lack of Fit", full.residual_ss - pure_ss, lack_df);
      add_f_test(*table.lack_of_fit, *table.pure_error);
    }
  }

  const double mse = table.residual.ms ? *table.residual.ms : kUndefined;
  table.r2 = total_ss > 0.0 ? 1.0 - full.residual_ss / total_ss : kUndefined;
  table.r2_adj = total_ss > 0.0 && n > 1 ? 1.0 - mse / (total_ss / (n - 1)) : kUndefined;
  const Eigen::VectorXd h = leverages(x);
  table.press = 0.0;
  for (int i = 0; i < n; ++i) {
    const double deleted = 1.0 - h[i];
    const double e = full.residuals[i];
    table.press += deleted > 1e-12 ? (e / deleted) * (e / deleted) : (std::abs(e) > 0 ? kUndefined : 0.0);
  }
  table.r2_pred = total_ss > 0.0 ? 1.0 - table.press / total_ss : kUndefined;
  table.std_dev = std::sqrt(mse);
  table.cv_percent = table.mean != 0.0 ? 100.0 * table.std_dev / std::abs(table.mean) : kUndefined;
  // Design-Expert's signal-to-noise ratio: range of the predictions over the runs against the average
  // standard error of prediction, sqrt(p * MSE / n).
  const Eigen::VectorXd fitted = x * full.coefficients;
  table.adequate_precision = (fitted.maxCoeff() - fitted.minCoeff()) / std::sqrt(p * mse / n);
  return table;
}

std::string format_anova_table(const AnovaTable& table) {
  std::string text;
  char line[256];
  std::snprintf(line, sizeof line, "%-14s %14s %4s %14s %10s %10s\n", "Source", "Sum of Squares", "df",
                "Mean Square", "F-value", "p-value");
  text += line;
  for (const auto& row : table.rows()) {
    std::snprintf(line, sizeof line, "%-14s %14.6g %4d %14s %10s %10s\n", row.source.c_str(), row.ss, row.df,
                  format_optional(row.ms, "%.6g").c_str(), format_optional(row.f, "%.4g").c_str(),
                  format_p(row.p).c_str());
    text += line;
  }
  std::snprintf(line, sizeof line,
                "\nStd. Dev. %.4g   Mean %.4g   C.V. %% %.3g   PRESS %.4g\n"
                "R-Squared %.4f   Adj R-Squared %.4f   Pred R-Squared %.4f   Adeq Precision %.3f\n",
                table.std_dev, table.mean, table.cv_percent, table.press, table.r2, table.r2_adj,
                table.r2_pred, table.adequate_precision);
  text += line;
  return text;
}

}  // namespace demcal::optimizers
