#include "optimizers/doe/numeric_table.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace demcal::optimizers {

namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream stream(line);
  std::string cell;
  while (std::getline(stream, cell, ',')) cells.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

double parse_number(const std::string& cell, const std::string& where) {
  if (cell.empty()) throw std::runtime_error(where + ": empty cell, expected a number");
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size() || errno == ERANGE)
    throw std::runtime_error(where + ": cannot read '" + cell + "' as a number");
  return value;
}

}  // namespace

bool NumericTable::has_column(const std::string& name) const {
  return std::find(columns.begin(), columns.end(), name) != columns.end();
}

Eigen::VectorXd NumericTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) {
    std::string known;
    for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c;
    throw std::out_of_range(source + ": no column '" + name + "' (columns: " + known + ")");
  }
  return values.col(it - columns.begin());
}

Eigen::MatrixXd NumericTable::columns_named(const std::vector<std::string>& names) const {
  Eigen::MatrixXd selected(values.rows(), static_cast<Eigen::Index>(names.size()));
  for (size_t j = 0; j < names.size(); ++j) selected.col(static_cast<Eigen::Index>(j)) = column(names[j]);
  return selected;
}

NumericTable parse_numeric_csv(const std::string& text, const std::string& source) {
  NumericTable table;
  table.source = source;
  std::vector<std::vector<double>> rows;
  std::stringstream stream(text);
  std::string line;
  int line_number = 0;
  while (std::getline(stream, line)) {
    ++line_number;
    const std::string content = trim(line);
    if (content.empty() || content.front() == '#') continue;
    const auto cells = split_cells(content);
    const std::string where = source + ":" + std::to_string(line_number);
    if (table.columns.empty()) {
      for (size_t j = 0; j < cells.size(); ++j) {
        if (cells[j].empty())
          throw std::runtime_error(where + ": header column " + std::to_string(j + 1) + " has no name");
        if (std::find(table.columns.begin(), table.columns.end(), cells[j]) != table.columns.end())
          throw std::runtime_error(where + ": header names column '" + cells[j] + "' twice");
        table.columns.push_back(cells[j]);
      }
      continue;
    }
    if (cells.size() != table.columns.size())
      throw std::runtime_error(where + ": " + std::to_string(cells.size()) + " cells, the header names " +
                               std::to_string(table.columns.size()) + " columns");
    std::vector<double> row;
    for (size_t j = 0; j < cells.size(); ++j)
      row.push_back(parse_number(cells[j], where + ": column '" + table.columns[j] + "'"));
    rows.push_back(std::move(row));
  }
  if (table.columns.empty())
    throw std::runtime_error(source + ": no header row (only comments or blank lines)");
  table.values.resize(static_cast<Eigen::Index>(rows.size()),
                      static_cast<Eigen::Index>(table.columns.size()));
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t j = 0; j < rows[i].size(); ++j)
      table.values(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return table;
}

NumericTable read_numeric_csv(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error(path + ": cannot open the file for reading");
  std::stringstream buffer;
  buffer << file.rdbuf();
  return parse_numeric_csv(buffer.str(), path);
}

}  // namespace demcal::optimizers
