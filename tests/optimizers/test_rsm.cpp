// The study's DOE path checked against its own printed numbers: the response surface and ANOVA of
// Table 3 / Table 4 / eq. (16), the one-factor sweeps of eqs. (11), (13), (15), the steepest-ascent
// choice of Table 1 and the solution set of eq. (17).
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>

#include "optimizers/doe/coded_factor.hpp"
#include "optimizers/doe/designs.hpp"
#include "optimizers/doe/numeric_table.hpp"
#include "optimizers/doe/polynomial_sweep.hpp"
#include "optimizers/doe/rsm_fit.hpp"
#include "optimizers/doe/steepest_ascent.hpp"
#include "optimizers/doe/target_set.hpp"
#include "tests/support/reference_files.hpp"

using namespace demcal::optimizers;

namespace {

using demcal::testing::reference_file;

const std::vector<std::string> kFactors{"A", "B", "C"};

// |value - printed| within half a unit of the last printed digit (plus a hair for binary rounding).
bool within_rounding(double value, double printed, double last_digit) {
  return std::abs(value - printed) <= 0.5 * last_digit + 1e-12;
}

// Eq. (16) as printed.
ResponseSurface printed_equation_16() {
  Eigen::VectorXd b(10);
  b << 27.80, -0.24, 1.36, 1.17, 1.48, -0.031, 0.29, 0.27, -0.65, -0.79;
  return make_response_surface(kFactors, ModelKind::quadratic, b);
}

// The study's design as Design-Expert generates it: rotatable CCD with the exact alpha = 8^(1/4),
// which the paper prints rounded as 1.682; Table 3's runs are in this order (see test_designs).
RsmFit fit_table_3_on_exact_design() {
  const NumericTable table = read_numeric_csv(reference_file("paper-table3-ccd.csv"));
  return fit_response_surface(rotatable_central_composite(3, 6), table.column("y"), kFactors);
}

}  // namespace

TEST_CASE("Table 3 reproduces eq. (16) and every entry of Table 4") {
  const RsmFit fit = fit_table_3_on_exact_design();
  const ResponseSurface& s = fit.surface;
  const std::map<std::string, double> printed{{"1", 27.80},   {"A", -0.24},    {"B", 1.36},   {"C", 1.17},
                                              {"A*B", 1.48},  {"A*C", -0.031}, {"B*C", 0.29}, {"A^2", 0.27},
                                              {"B^2", -0.65}, {"C^2", -0.79}};
  for (const auto& [term, value] : printed) {
    INFO(term << ": fitted " << s.coefficient(term) << ", printed " << value);
    CHECK(within_rounding(s.coefficient(term), value, term == "A*C" ? 0.001 : 0.01));
  }
  CHECK(s.equation() ==
        "y = 27.80 - 0.24A + 1.36B + 1.17C + 1.48AB - 0.031AC + 0.29BC + 0.27A^2 - 0.65B^2 - 0.79C^2");

  const AnovaTable& a = fit.anova;
  CHECK(within_rounding(a.model.ss, 78.97, 0.01));
  CHECK(a.model.df == 9);
  CHECK(within_rounding(*a.model.ms, 8.77, 0.01));
  CHECK(within_rounding(*a.model.f, 20.30, 0.01));
  CHECK(*a.model.p < 1e-4);

  struct Row {
    const char* term;
    double ss, ss_digit, f, f_digit, p;  // p < 0 stands for the printed "<0.0001"
  };
  const Row table4[] = {
      {"A", 0.80, 0.01, 1.84, 0.01, 0.2044},         {"B", 25.08, 0.01, 58.02, 0.01, -1},
      {"C", 18.71, 0.01, 43.28, 0.01, -1},           {"A*B", 17.61, 0.01, 40.74, 0.01, -1},
      {"A*C", 7.813e-3, 1e-6, 0.018, 0.001, 0.8957}, {"B*C", 0.68, 0.01, 1.57, 0.01, 0.2388},
      {"A^2", 1.03, 0.01, 2.37, 0.01, 0.1546},       {"B^2", 6.07, 0.01, 14.04, 0.01, 0.0038},
      {"C^2", 9.04, 0.01, 20.92, 0.01, 0.0010}};
  for (const auto& row : table4) {
    const AnovaRow& r = a.term(row.term);
    INFO(row.term << ": SS " << r.ss << " F " << *r.f << " p " << *r.p);
    CHECK(r.df == 1);
    CHECK(within_rounding(r.ss, row.ss, row.ss_digit));
    CHECK(within_rounding(*r.f, row.f, row.f_digit));
    if (row.p < 0) {
      CHECK(*r.p < 1e-4);
    } else {
      CHECK(within_rounding(*r.p, row.p, 1e-4));
    }
  }
  CHECK(within_rounding(a.residual.ss, 4.32, 0.01));
  CHECK(a.residual.df == 10);
  CHECK(within_rounding(*a.residual.ms, 0.43, 0.01));
  REQUIRE(a.lack_of_fit);
  REQUIRE(a.pure_error);
  CHECK(within_rounding(a.lack_of_fit->ss, 3.45, 0.01));
  CHECK(a.lack_of_fit->df == 5);
  CHECK(within_rounding(*a.lack_of_fit->ms, 0.69, 0.01));
  CHECK(within_rounding(*a.lack_of_fit->f, 3.93, 0.01));
  CHECK(within_rounding(*a.lack_of_fit->p, 0.0797, 1e-4));
  CHECK(within_rounding(a.pure_error->ss, 0.88, 0.01));
  CHECK(a.pure_error->df == 5);
  CHECK(within_rounding(*a.pure_error->ms, 0.18, 0.01));
  CHECK(within_rounding(a.cor_total.ss, 83.30, 0.01));
  CHECK(a.cor_total.df == 19);
  // SS partition identities hold exactly.
  CHECK(a.model.ss + a.residual.ss == Approx(a.cor_total.ss).epsilon(1e-12));
  CHECK(a.lack_of_fit->ss + a.pure_error->ss == Approx(a.residual.ss).epsilon(1e-12));

  CHECK(within_rounding(a.r2, 0.948, 0.001));
  CHECK(within_rounding(a.r2_adj, 0.901, 0.001));
  CHECK(within_rounding(a.cv_percent, 2.44, 0.01));
  // The paper truncates here (0.6549 printed as 0.654), as it does for its e1 = 0.321 and u1 = 0.589.
  CHECK(a.r2_pred >= 0.654);
  CHECK(a.r2_pred < 0.655);
  CHECK(a.rows().size() == 1 + 9 + 4);
}

TEST_CASE("Table 3's printed coded columns (alpha rounded to 1.682) give the same surface within rounding") {
  const NumericTable table = read_numeric_csv(reference_file("paper-table3-ccd.csv"));
  const RsmFit fit = fit_response_surface(table.columns_named(kFactors), table.column("y"), kFactors);
  const RsmFit exact = fit_table_3_on_exact_design();
  CHECK((fit.surface.coefficients - exact.surface.coefficients).cwiseAbs().maxCoeff() < 0.002);
  CHECK(fit.surface.equation() == exact.surface.equation());
  CHECK(std::abs(fit.anova.model.ss - 78.97) < 0.01);
  // ...but the last printed digits of Table 4 drift (model SS 78.976, A^2 SS 1.0245 against 1.03,
  // model F 20.31 against 20.30): Design-Expert used the exact alpha, the paper prints it rounded.
  CHECK_FALSE(within_rounding(fit.anova.model.ss, 78.97, 0.01));
  CHECK_FALSE(within_rounding(fit.anova.term("A^2").ss, 1.03, 0.01));
  CHECK_FALSE(within_rounding(*fit.anova.model.f, 20.30, 0.01));
}

TEST_CASE("the rounded natural values of Table 3 give a different fit: the paper fitted the coded levels") {
  const NumericTable table = read_numeric_csv(reference_file("paper-table3-ccd.csv"));
  const std::vector<CodedFactor> coding{{"e2", 0.25, 0.06}, {"u2", 0.30, 0.06}, {"ur", 0.03, 0.01}};
  const Eigen::MatrixXd natural = table.columns_named({"e2", "u2", "ur"});
  // Rounding moves the axial runs to coded -+1.667 (A, B) and -+2 (C: 0.01 and 0.05).
  const RsmFit recoded = fit_response_surface(to_coded(natural, coding), table.column("y"), kFactors);
  const RsmFit paper = fit_table_3_on_exact_design();
  INFO("recoded: " << recoded.surface.equation() << ", R2 " << recoded.anova.r2);
  CHECK(std::abs(recoded.surface.coefficient("C^2") - (-0.79)) > 0.1);
  CHECK(std::abs(recoded.surface.coefficient("C") - 1.17) > 0.03);
  CHECK(std::abs(recoded.anova.r2 - 0.948) > 0.01);

  // A full quadratic is invariant under affine recoding: natural units give the same fitted values.
  const RsmFit in_natural_units = fit_response_surface(natural, table.column("y"), {"e2", "u2", "ur"});
  CHECK((in_natural_units.fitted - recoded.fitted).cwiseAbs().maxCoeff() < 1e-8);
  CHECK(in_natural_units.anova.r2 == Approx(recoded.anova.r2).epsilon(1e-10));
  CHECK((paper.fitted - recoded.fitted).cwiseAbs().maxCoeff() > 0.05);
}

TEST_CASE("a fit of exact quadratic data recovers its coefficients") {
  const Eigen::MatrixXd design = box_behnken(4, 3);
  const std::vector<std::string> names{"e1", "u1", "e2", "u2"};
  const auto terms = model_terms(names, ModelKind::quadratic);
  REQUIRE(terms.size() == 15);
  Eigen::VectorXd truth(15);
  for (int i = 0; i < 15; ++i) truth[i] = 0.7 * i - 3.1 + 0.05 * i * i;
  const Eigen::VectorXd y = model_matrix(design, terms) * truth;
  const RsmFit fit = fit_response_surface(design, y, names);
  CHECK((fit.surface.coefficients - truth).cwiseAbs().maxCoeff() < 1e-10);
  CHECK(fit.anova.r2 == Approx(1.0).epsilon(1e-12));
  CHECK(fit.anova.residual.ss < 1e-18);
  CHECK(fit.surface.predict(Eigen::Vector4d(0.3, -0.2, 0.9, 1.1)) ==
        Approx((model_matrix(Eigen::RowVector4d(0.3, -0.2, 0.9, 1.1), terms) * truth)(0)).epsilon(1e-12));
  CHECK(fit.surface.equation().find("*e1*u1 ") != std::string::npos);  // multi-letter names keep '*'
}

TEST_CASE("linear and two-factor-interaction models, term names and gradients") {
  const auto linear = model_terms(kFactors, ModelKind::linear);
  const auto tfi = model_terms(kFactors, ModelKind::two_factor_interaction);
  const auto quadratic = model_terms(kFactors, ModelKind::quadratic);
  REQUIRE(linear.size() == 4);
  REQUIRE(tfi.size() == 7);
  const char* names[] = {"1", "A", "B", "C", "A*B", "A*C", "B*C", "A^2", "B^2", "C^2"};
  for (size_t i = 0; i < quadratic.size(); ++i) CHECK(quadratic[i].name == names[i]);
  CHECK(parse_model_kind("2fi") == ModelKind::two_factor_interaction);
  CHECK_THROWS_AS(parse_model_kind("cubic"), std::invalid_argument);

  // A 2FI model on exact 2FI data: coefficients exact, and the quadratic model then finds zero squares.
  const Eigen::MatrixXd design = rotatable_central_composite(3, 4);
  Eigen::VectorXd truth(7);
  truth << 5.0, 1.0, -2.0, 0.5, 0.25, -0.75, 1.5;
  const Eigen::VectorXd y = model_matrix(design, tfi) * truth;
  const RsmFit fit = fit_response_surface(design, y, kFactors, ModelKind::two_factor_interaction);
  CHECK((fit.surface.coefficients - truth).cwiseAbs().maxCoeff() < 1e-12);
  const RsmFit full = fit_response_surface(design, y, kFactors, ModelKind::quadratic);
  CHECK(std::abs(full.surface.coefficient("B^2")) < 1e-12);

  // Gradient of eq. (16) at a point, against the hand derivative dy/dB = 1.36 + 1.48A + 0.29C - 1.30B.
  const ResponseSurface eq16 = printed_equation_16();
  const Eigen::Vector3d x(0.4, -0.3, 0.8);
  CHECK(eq16.gradient(x)[1] == Approx(1.36 + 1.48 * 0.4 + 0.29 * 0.8 - 2 * 0.65 * -0.3).epsilon(1e-14));
  // A design that cannot estimate the model is refused.
  CHECK_THROWS_AS(fit_response_surface(two_level_factorial(3), Eigen::VectorXd::Ones(8), kFactors),
                  std::invalid_argument);
}

TEST_CASE("single-factor sweeps invert the paper's fitted eqs. (11), (13), (15)") {
  // The paper reports three decimals truncated, not rounded (0.3216 -> 0.321, 0.5896 -> 0.589).
  const auto truncated_to = [](double x, double printed) { return x >= printed && x < printed + 0.001; };

  const PolynomialFit eq11 = polynomial_from_coefficients({2.4286, -14.891, 218.47}, 0.1, 0.9);
  const SweepInversion e1 = invert_polynomial(eq11, 20.23);
  REQUIRE(e1.status == InversionStatus::unique_root);
  CHECK(truncated_to(e1.roots[0], 0.321));
  CHECK(eq11(e1.roots[0]) == Approx(20.23).epsilon(1e-12));

  const PolynomialFit eq13 = polynomial_from_coefficients({0.3624, 51.867, -2.2825}, 0.1, 0.9);
  const SweepInversion u1 = invert_polynomial(eq13, 30.15);
  REQUIRE(u1.status == InversionStatus::unique_root);
  CHECK(truncated_to(u1.roots[0], 0.589));

  const PolynomialFit eq15 = polynomial_from_coefficients({-8.5972, 2066.5, 1494.6}, 0.05, 0.15);
  const SweepInversion mu = invert_polynomial(eq15, 161.32);
  REQUIRE(mu.status == InversionStatus::unique_root);
  CHECK(within_rounding(mu.roots[0], 0.078, 0.001));
  // Closed form of the quadratic for comparison.
  const double c = -8.5972 - 161.32;
  CHECK(mu.roots[0] ==
        Approx((-2066.5 + std::sqrt(2066.5 * 2066.5 - 4 * 1494.6 * c)) / (2 * 1494.6)).epsilon(1e-12));

  // Outside the swept range there is no root; the nearest end is reported.
  const SweepInversion none = invert_polynomial(eq11, 500.0);
  CHECK(none.status == InversionStatus::no_root_in_range);
  CHECK(none.roots.empty());
  CHECK(none.nearest_end == 0.9);
  CHECK_THAT(none.message, Catch::Contains("nearest end x = 0.9"));
  CHECK(none.nearest_end_response == Approx(218.47 * 0.81 - 14.891 * 0.9 + 2.4286));
  // Eq. (11) dips to 2.1749 at e = 0.0341: a target just above it is met twice on [0, 0.9].
  const SweepInversion twice = invert_polynomial(eq11, 2.3, 0.0, 0.9);
  REQUIRE(twice.status == InversionStatus::several_roots);
  REQUIRE(twice.roots.size() == 2);
  CHECK_THAT(twice.message, Catch::Contains("2 points"));
  for (double r : twice.roots) CHECK(eq11(r) == Approx(2.3).epsilon(1e-12));
  CHECK(twice.roots[0] < 14.891 / (2 * 218.47));
  CHECK(twice.roots[1] > 14.891 / (2 * 218.47));
  // A cubic with three roots in range, found from its monotone pieces.
  const auto cubic_roots = polynomial_roots_in({-0.006, 0.11, -0.6, 1.0}, 0.0, 1.0);  // (x-.1)(x-.2)(x-.3)
  REQUIRE(cubic_roots.size() == 3);
  CHECK(cubic_roots[0] == Approx(0.1).epsilon(1e-12));
  CHECK(cubic_roots[2] == Approx(0.3).epsilon(1e-12));
}

TEST_CASE("sweep data generated from the paper's equations fit back to them") {
  struct Sweep {
    std::vector<double> ascending;
    double first, step;
    int points;
  };
  const Sweep sweeps[] = {{{2.4286, -14.891, 218.47}, 0.1, 0.1, 9},
                          {{0.3624, 51.867, -2.2825}, 0.1, 0.1, 9},
                          {{-8.5972, 2066.5, 1494.6}, 0.05, 0.01, 11}};
  for (const auto& sweep : sweeps) {
    const PolynomialFit truth = polynomial_from_coefficients(sweep.ascending, 0, 1);
    Eigen::VectorXd x(sweep.points), y(sweep.points);
    for (int i = 0; i < sweep.points; ++i) {
      x[i] = sweep.first + i * sweep.step;
      y[i] = truth(x[i]);
    }
    const PolynomialFit fit = fit_polynomial(x, y);
    REQUIRE(fit.degree() == 2);
    for (int p = 0; p <= 2; ++p)
      CHECK(fit.coefficients[p] == Approx(sweep.ascending[p]).epsilon(1e-9).margin(1e-9));
    CHECK(fit.r2 == Approx(1.0).epsilon(1e-12));
    CHECK(fit.x_min == Approx(sweep.first));
    CHECK(fit.x_max == Approx(sweep.first + (sweep.points - 1) * sweep.step));
  }
  // Noise lowers R^2 below 1 and a straight line through a parabola is a poor fit.
  Eigen::VectorXd x(9), y(9);
  for (int i = 0; i < 9; ++i) {
    x[i] = 0.1 * (i + 1);
    y[i] = x[i] * x[i];
  }
  const PolynomialFit line = fit_polynomial(x, y, 1);
  CHECK(line.r2 < 0.99);
  CHECK(line.r2 > 0.9);
  CHECK_THROWS_AS(fit_polynomial(x.head(2), y.head(2), 2), std::invalid_argument);
}

TEST_CASE("steepest ascent picks Table 1's step 2 and centres the next design on it") {
  const NumericTable table = read_numeric_csv(reference_file("paper-table1-steepest-ascent.csv"));
  const Eigen::MatrixXd params = table.columns_named({"e2", "u2", "ur"});
  const Eigen::VectorXd angle = table.column("angle");
  std::vector<Eigen::VectorXd> steps;
  std::vector<double> responses;
  for (Eigen::Index i = 0; i < params.rows(); ++i) {
    steps.push_back(params.row(i).transpose());
    responses.push_back(angle[i]);
  }
  const SteepestAscentResult result = choose_steepest_ascent_step(steps, responses, 27.24);
  REQUIRE(result.path.size() == 6);
  CHECK(result.path[result.best].number == 2);
  CHECK(within_rounding(100.0 * result.path[result.best].relative_error, 3.16, 0.01));
  for (size_t i = 0; i < result.path.size(); ++i)
    CHECK(within_rounding(100.0 * result.path[i].relative_error, table.column("rel_err_percent")[i], 0.01));
  CHECK((result.centre - Eigen::Vector3d(0.25, 0.30, 0.03)).cwiseAbs().maxCoeff() < 1e-12);
  REQUIRE(result.previous);
  REQUIRE(result.next);
  CHECK(*result.previous == 0);
  CHECK(*result.next == 2);
  CHECK_FALSE(result.best_at_path_end);

  // Neighbours at coded -+1: the coded step is step 2 - step 1.
  const auto unit = result.coded_factors({"e2", "u2", "ur"});
  CHECK(unit[0].step == Approx(0.10));
  CHECK(unit[2].step == Approx(0.02));
  // Neighbours at the axial levels, as in the study's Table 2: 0.10 / 1.682 = 0.059 (printed 0.06) and
  // 0.02 / 1.682 = 0.012 (printed 0.01, which is why the rounded natural table codes C's axials as -+2).
  const auto axial = result.coded_factors({"e2", "u2", "ur"}, rotatable_alpha(3));
  CHECK(axial[0].centre == Approx(0.25));
  CHECK(within_rounding(axial[0].step, 0.06, 0.01));
  CHECK(within_rounding(axial[1].step, 0.06, 0.01));
  CHECK(within_rounding(axial[2].step, 0.01, 0.01));
  CHECK(axial[0].to_natural(-rotatable_alpha(3)) == Approx(0.15));

  // The same path generated from the start point and step, with the table as the response.
  const auto lookup = [&](const Eigen::VectorXd& p) {
    for (size_t i = 0; i < steps.size(); ++i)
      if ((steps[i] - p).cwiseAbs().maxCoeff() < 1e-9) return responses[i];
    FAIL("path point not in Table 1");
    return 0.0;
  };
  const SteepestAscentResult generated =
      run_steepest_ascent(steps[0], Eigen::Vector3d(0.10, 0.10, 0.02), 6, lookup, 27.24);
  CHECK(generated.best == result.best);
  CHECK((generated.path[5].parameters - Eigen::Vector3d(0.65, 0.70, 0.11)).cwiseAbs().maxCoeff() < 1e-12);

  // Best step at the end of the path is flagged.
  const SteepestAscentResult at_end = choose_steepest_ascent_step(steps, responses, 45.0);
  CHECK(at_end.best == 5);
  CHECK(at_end.best_at_path_end);
  CHECK_FALSE(at_end.next);
}

TEST_CASE("eq. (17): the parameter sets that reproduce 27.24 deg form a surface, not a point") {
  const RsmFit fit = fit_table_3_on_exact_design();
  const double alpha = rotatable_alpha(3);
  const Eigen::Vector3d lower = Eigen::Vector3d::Constant(-alpha), upper = Eigen::Vector3d::Constant(alpha);
  TargetSetOptions options;
  options.grid_points = 15;
  const TargetSet set = solve_target_set(fit.surface, lower, upper, 27.24, options);
  REQUIRE(set.points.size() > 100);
  for (const auto& p : set.points) {
    CHECK(std::abs(fit.surface.predict(p.x) - 27.24) < 1e-6);
    CHECK(p.predicted == Approx(fit.surface.predict(p.x)));
    CHECK(((p.x.array() >= lower.array()) && (p.x.array() <= upper.array())).all());
  }
  CHECK_FALSE(set.unique);
  CHECK(set.extent_max[1] - set.extent_min[1] > 2.0);  // B (static friction) in coded units
  CHECK(set.extent_max[2] - set.extent_min[2] > 1.0);  // C (rolling friction)
  REQUIRE(set.closest_to_centre);
  CHECK(std::abs(set.closest_to_centre->predicted - 27.24) < 1e-9);
  // The polished pick is the nearest point of the surface: the offset from the centre is parallel to
  // the gradient there, and no member of the cloud is nearer.
  const Eigen::Vector3d x = set.closest_to_centre->x;
  const Eigen::Vector3d g = fit.surface.gradient(x);
  CHECK(x.cross(g).norm() < 1e-8 * x.norm() * g.norm());
  for (const auto& p : set.points) CHECK(p.x.norm() >= x.norm() - 1e-12);

  // The paper's pick e2 = 0.21, u2 = 0.24, ur = 0.03 is coded A = -2/3, B = -1, C = 0. By hand from the
  // printed eq. (16): 27.80 + 0.24*2/3 - 1.36 + 1.48*2/3 + 0.27*4/9 - 0.65 = 27.0567 (not 27.24; the
  // paper's simulation there gave 28.36).
  const std::vector<CodedFactor> coding{{"e2", 0.25, 0.06}, {"u2", 0.30, 0.06}, {"ur", 0.03, 0.01}};
  const Eigen::VectorXd pick = coded_point(Eigen::Vector3d(0.21, 0.24, 0.03), coding);
  CHECK((pick - Eigen::Vector3d(-2.0 / 3.0, -1.0, 0.0)).norm() < 1e-12);
  const double by_hand = 27.80 + 0.24 * 2 / 3 - 1.36 + 1.48 * 2 / 3 + 0.27 * 4 / 9 - 0.65;
  CHECK(printed_equation_16().predict(pick) == Approx(by_hand).epsilon(1e-14));
  CHECK(by_hand == Approx(27.0567).margin(1e-4));
  CHECK(std::abs(fit.surface.predict(pick) - by_hand) < 0.01);

  // A target above the surface's maximum over the box has no solution.
  const TargetSet none = solve_target_set(fit.surface, lower, upper, 40.0, options);
  CHECK(none.empty());
  CHECK_FALSE(none.unique);
  CHECK_FALSE(none.closest_to_centre);
}

TEST_CASE("target set of a single-valued response in one factor is unique") {
  const auto line = [](const Eigen::VectorXd& x) { return 3.0 * x[0] + 1.0; };
  TargetSetOptions options;
  options.grid_points = 11;
  const TargetSet set = solve_target_set(line, Eigen::VectorXd::Constant(1, 0.0),
                                         Eigen::VectorXd::Constant(1, 1.0), 2.05, options);
  REQUIRE(set.points.size() == 1);
  CHECK(set.unique);
  CHECK(set.points[0].x[0] == Approx(0.35).epsilon(1e-12));
  REQUIRE(set.closest_to_centre);
  CHECK(set.closest_to_centre->x[0] == Approx(0.35).epsilon(1e-12));
}

TEST_CASE("CSV tables: comments, header, and errors that name file, line and column") {
  const NumericTable t = parse_numeric_csv("# comment\nx, y\n1,2\n\n# more\n3, 4.5\n", "mem.csv");
  REQUIRE(t.values.rows() == 2);
  CHECK(t.column("y")[1] == 4.5);
  CHECK(t.has_column("x"));
  CHECK_THROWS_WITH(t.column("z"), Catch::Contains("mem.csv") && Catch::Contains("'z'"));
  CHECK_THROWS_WITH(parse_numeric_csv("a,b\n1,2\n3,oops\n", "bad.csv"),
                    Catch::Contains("bad.csv:3") && Catch::Contains("column 'b'") && Catch::Contains("oops"));
  CHECK_THROWS_WITH(parse_numeric_csv("a,b\n1,2,3\n", "wide.csv"), Catch::Contains("wide.csv:2"));
  CHECK_THROWS_WITH(parse_numeric_csv("a,a\n", "dup.csv"), Catch::Contains("dup.csv:1"));
  CHECK_THROWS_WITH(read_numeric_csv("/nonexistent/table.csv"), Catch::Contains("/nonexistent/table.csv"));
}
