// Designs and coding: run order and levels of the study's Table 3, and the moment conditions that
// define rotatability, checked from theory rather than from stored matrices.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "optimizers/doe/coded_factor.hpp"
#include "optimizers/doe/designs.hpp"
#include "optimizers/doe/numeric_table.hpp"
#include "tests/support/reference_files.hpp"

using namespace demcal::optimizers;

namespace {

using demcal::testing::reference_file;

// Sum over runs of x_i^p x_j^q.
double moment(const Eigen::MatrixXd& d, int i, int p, int j, int q) {
  return (d.col(i).array().pow(p) * d.col(j).array().pow(q)).sum();
}

// A design with centre points is rotatable when odd moments vanish and [iiii] = 3 [iijj].
bool is_rotatable(const Eigen::MatrixXd& d) {
  const auto k = static_cast<int>(d.cols());
  for (int i = 0; i < k; ++i) {
    if (std::abs(d.col(i).sum()) > 1e-12 || std::abs(d.col(i).array().cube().sum()) > 1e-12) return false;
    for (int j = 0; j < k; ++j) {
      if (i == j) continue;
      if (std::abs(moment(d, i, 4, i, 0) - 3.0 * moment(d, i, 2, j, 2)) > 1e-9) return false;
      if (std::abs(moment(d, i, 1, j, 1)) > 1e-12) return false;
    }
  }
  return true;
}

}  // namespace

TEST_CASE("full factorial lists every combination with the first factor varying fastest") {
  const Eigen::MatrixXd d = full_factorial({{0.0, 1.0, 2.0}, {-1.0, 1.0}});
  REQUIRE(d.rows() == 6);
  REQUIRE(d.cols() == 2);
  const double expected[6][2] = {{0, -1}, {1, -1}, {2, -1}, {0, 1}, {1, 1}, {2, 1}};
  for (int i = 0; i < 6; ++i) {
    CHECK(d(i, 0) == expected[i][0]);
    CHECK(d(i, 1) == expected[i][1]);
  }
  const Eigen::MatrixXd cube = two_level_factorial(4);
  CHECK(cube.rows() == 16);
  CHECK(cube.colwise().sum().cwiseAbs().maxCoeff() == 0.0);  // balanced
  CHECK((cube.transpose() * cube - 16.0 * Eigen::MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff() == 0.0);
  CHECK_THROWS_AS(full_factorial({}), std::invalid_argument);
  CHECK_THROWS_AS(full_factorial({{1.0}, {}}), std::invalid_argument);
}

TEST_CASE("rotatable CCD for three factors reproduces the coded columns of the study's Table 3") {
  CHECK(rotatable_alpha(3) == Approx(std::pow(8.0, 0.25)).epsilon(1e-15));
  CHECK(std::abs(rotatable_alpha(3) - 1.682) < 5e-4);
  const Eigen::MatrixXd design = rotatable_central_composite(3, 6);
  const NumericTable table = read_numeric_csv(reference_file("paper-table3-ccd.csv"));
  const Eigen::MatrixXd printed = table.columns_named({"A", "B", "C"});
  REQUIRE(design.rows() == printed.rows());
  REQUIRE(design.cols() == 3);
  // The paper prints alpha = 1.682 for 1.68179...
  CHECK((design - printed).cwiseAbs().maxCoeff() < 5e-4);
  CHECK((snap_to_rotatable_alpha(printed) - design).cwiseAbs().maxCoeff() < 1e-15);
  // Levels that are not a rounded alpha stay as they are.
  const Eigen::MatrixXd other = Eigen::MatrixXd::Constant(2, 3, 1.5);
  CHECK(snap_to_rotatable_alpha(other) == other);
}

TEST_CASE("CCD with alpha = (2^k)^(1/4) is rotatable, other axial distances are not") {
  for (int k = 2; k <= 5; ++k) {
    INFO("k = " << k);
    const Eigen::MatrixXd d = rotatable_central_composite(k, 3);
    CHECK(d.rows() == (1 << k) + 2 * k + 3);
    CHECK(is_rotatable(d));
    CHECK_FALSE(is_rotatable(face_centred_central_composite(k, 3)));
  }
}

TEST_CASE("face-centred CCD puts the axial points on the cube faces") {
  const Eigen::MatrixXd d = face_centred_central_composite(3, 2);
  REQUIRE(d.rows() == 8 + 6 + 2);
  for (Eigen::Index i = 0; i < d.rows(); ++i)
    for (Eigen::Index j = 0; j < d.cols(); ++j) CHECK((d(i, j) == -1.0 || d(i, j) == 0.0 || d(i, j) == 1.0));
  CHECK(d(8, 0) == -1.0);
  CHECK(d(9, 0) == 1.0);
  CHECK(d.row(15).norm() == 0.0);
}

TEST_CASE("Box-Behnken: pairs of factors at +-1, others at 0; rotatable only for four factors") {
  for (int k = 3; k <= 5; ++k) {
    INFO("k = " << k);
    const int pairs = k * (k - 1) / 2;
    const Eigen::MatrixXd d = box_behnken(k, 3);
    REQUIRE(d.rows() == 4 * pairs + 3);
    for (Eigen::Index i = 0; i < 4 * Eigen::Index{pairs}; ++i) CHECK((d.row(i).array() != 0.0).count() == 2);
    CHECK(d.bottomRows(3).norm() == 0.0);
    // Each factor sits in k-1 pairs of four runs: main-effect columns are orthogonal with equal norm.
    const Eigen::MatrixXd gram = d.transpose() * d;
    CHECK((gram - 4.0 * (k - 1) * Eigen::MatrixXd::Identity(k, k)).cwiseAbs().maxCoeff() == 0.0);
    CHECK(is_rotatable(d) == (k == 4));
  }
  // The first pair (A, B) in standard order.
  const Eigen::MatrixXd d3 = box_behnken(3, 0);
  CHECK(d3(0, 0) == -1.0);
  CHECK(d3(0, 1) == -1.0);
  CHECK(d3(1, 0) == 1.0);
  CHECK(d3(1, 1) == -1.0);
  CHECK(d3(4, 0) == -1.0);
  CHECK(d3(4, 2) == -1.0);
  CHECK_THROWS_AS(box_behnken(2, 1), std::invalid_argument);
  CHECK_THROWS_AS(box_behnken(6, 1), std::invalid_argument);
}

TEST_CASE("coded factors map Table 3 onto the natural values the paper prints") {
  const std::vector<CodedFactor> coding{{"e2", 0.25, 0.06}, {"u2", 0.30, 0.06}, {"ur", 0.03, 0.01}};
  const NumericTable table = read_numeric_csv(reference_file("paper-table3-ccd.csv"));
  const Eigen::MatrixXd natural = to_natural(table.columns_named({"A", "B", "C"}), coding);
  const Eigen::MatrixXd printed = table.columns_named({"e2", "u2", "ur"});
  // The printed natural values are the coded levels mapped and rounded to two decimals.
  CHECK(((natural * 100.0).array().round() / 100.0 - printed.array()).abs().maxCoeff() < 1e-12);
  const Eigen::MatrixXd back = to_coded(natural, coding);
  CHECK((back - table.columns_named({"A", "B", "C"})).cwiseAbs().maxCoeff() < 1e-12);

  const CodedFactor f{"x", 2.0, 0.5};
  CHECK(f.to_natural(-1.682) == Approx(2.0 - 0.841));
  CHECK(f.to_coded(f.to_natural(0.37)) == Approx(0.37));
  CHECK_THROWS_AS((CodedFactor{"bad", 1.0, 0.0}.to_coded(1.0)), std::invalid_argument);
  CHECK_THROWS_AS(to_natural(Eigen::MatrixXd::Zero(2, 2), coding), std::invalid_argument);
}
