#pragma once
// A table of numbers read from CSV: '#' lines are comments, the first other line names the columns.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace demcal::optimizers {

struct NumericTable {
  std::string source;  // file name (or a label), quoted in every error message
  std::vector<std::string> columns;
  Eigen::MatrixXd values;  // rows x columns

  bool has_column(const std::string& name) const;
  Eigen::VectorXd column(const std::string& name) const;  // throws naming the source and the column
  Eigen::MatrixXd columns_named(const std::vector<std::string>& names) const;
};

// Errors name the file, the line number and the column.
NumericTable read_numeric_csv(const std::string& path);
NumericTable parse_numeric_csv(const std::string& text, const std::string& source);

}  // namespace demcal::optimizers
