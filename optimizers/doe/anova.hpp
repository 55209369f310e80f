#pragma once
// Analysis of variance of a least-squares response surface, laid out like Design-Expert's ANOVA:
// partial (Type III) sums of squares per term, lack of fit against pure error from replicated runs,
// and the fit statistics R^2, adjusted R^2, predicted R^2 (PRESS), CV % and adequate precision.
#include <Eigen/Dense>
#include <optional>
#include <string>
#include <vector>

#include "optimizers/doe/model_terms.hpp"

namespace demcal::optimizers {

struct AnovaRow {
  std::string source;
  double ss = 0.0;
  int df = 0;
  std::optional<double> ms;  // absent when df = 0
  std::optional<double> f;   // absent where no F test applies
  std::optional<double> p;
};

struct AnovaTable {
  AnovaRow model;
  std::vector<AnovaRow> terms;  // every model term except the intercept, in model order
  AnovaRow residual;
  std::optional<AnovaRow> lack_of_fit;  // present when the design has replicated runs
  std::optional<AnovaRow> pure_error;   // and residual degrees of freedom beyond them
  AnovaRow cor_total;

  // NaN where undefined (no residual degrees of freedom, a run with leverage 1, zero mean).
  double r2 = 0.0;
  double r2_adj = 0.0;
  double r2_pred = 0.0;
  double press = 0.0;
  double mean = 0.0;
  double std_dev = 0.0;
  double cv_percent = 0.0;
  double adequate_precision = 0.0;

  // Model, the terms, Residual, Lack of Fit, Pure Error, Cor Total (the last two when present).
  std::vector<AnovaRow> rows() const;
  const AnovaRow& term(const std::string& name) const;  // throws for an unknown term
};

// Runs are compared for replication with a relative tolerance, so that coded levels read back from a
// file group as the same design point.
AnovaTable analyse_variance(const Eigen::MatrixXd& runs, const Eigen::VectorXd& y,
                            const std::vector<ModelTerm>& terms);

// Fixed-width text table for terminals and logs.
std::string format_anova_table(const AnovaTable& table);

}  // namespace demcal::optimizers
