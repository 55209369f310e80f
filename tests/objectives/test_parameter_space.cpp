#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>

#include "objectives/parameter_space.hpp"

using namespace demcal::objectives;

namespace {

ParameterSpace three_parameters() {
  ParameterSpace s;
  s.add({"e_ss", "contact.stem-steel.restitution", 0.2, 0.8, std::nullopt, std::nullopt, std::nullopt});
  s.add({"mu_ss", "contact.stem-steel.static_friction", 0.3, 0.9, 0.5, std::nullopt, std::nullopt});
  // Coded as in a CCD: centre 0.05, one step 0.02 (axial points at +-1.682 fall inside the bounds).
  s.add({"mur_ss", "contact.stem-steel.rolling_friction", 0.01, 0.09, std::nullopt, 0.05, 0.02});
  return s;
}

bool message_contains(const std::exception& e, const std::string& text) {
  return std::string(e.what()).find(text) != std::string::npos;
}

}  // namespace

TEST_CASE("fixed parameters stay out of the free vector but appear in the maps", "[parameter_space]") {
  const auto s = three_parameters();
  REQUIRE(s.size() == 3);
  REQUIRE(s.free_size() == 2);
  REQUIRE(s.free_names() == std::vector<std::string>{"e_ss", "mur_ss"});

  Eigen::VectorXd x(2);
  x << 0.35, 0.07;
  const auto named = s.named(x);
  CHECK(named.at("e_ss") == 0.35);
  CHECK(named.at("mu_ss") == 0.5);
  CHECK(named.at("mur_ss") == 0.07);
  const auto config = s.config_values(x);
  CHECK(config.at("contact.stem-steel.static_friction") == 0.5);
  CHECK(config.at("contact.stem-steel.rolling_friction") == 0.07);

  CHECK(s.free_vector(named) == x);
  ParameterMap without_fixed{{"e_ss", 0.35}, {"mur_ss", 0.07}};
  CHECK(s.free_vector(without_fixed) == x);
}

TEST_CASE("unit and coded transforms invert each other", "[parameter_space]") {
  const auto s = three_parameters();
  Eigen::VectorXd x(2);
  x << 0.41, 0.0236;

  const Eigen::VectorXd u = s.to_unit(x);
  CHECK(u[0] == Approx((0.41 - 0.2) / 0.6).epsilon(1e-14));
  CHECK(u[1] == Approx((0.0236 - 0.01) / 0.08).epsilon(1e-14));
  CHECK((s.from_unit(u) - x).cwiseAbs().maxCoeff() < 1e-15);

  const Eigen::VectorXd c = s.to_coded(x);
  CHECK(c[0] == Approx((0.41 - 0.5) / 0.3).epsilon(1e-14));  // box coding: [0.2, 0.8] -> [-1, 1]
  CHECK(c[1] == Approx(-1.32).epsilon(1e-12));               // design coding: (0.0236 - 0.05) / 0.02
  CHECK((s.from_coded(c) - x).cwiseAbs().maxCoeff() < 1e-15);

  Eigen::VectorXd corners(2);
  corners << -1.0, 1.682;
  const Eigen::VectorXd natural = s.from_coded(corners);
  CHECK(natural[0] == Approx(0.2));
  CHECK(natural[1] == Approx(0.05 + 1.682 * 0.02));

  CHECK((s.centre() - Eigen::Vector2d(0.5, 0.05)).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("clamping and bound checks name the parameter", "[parameter_space]") {
  const auto s = three_parameters();
  Eigen::VectorXd x(2);
  x << 0.95, 0.005;
  CHECK_FALSE(s.contains(x));
  const Eigen::VectorXd clamped = s.clamp(x);
  CHECK(clamped[0] == 0.8);
  CHECK(clamped[1] == 0.01);
  CHECK(s.contains(clamped));

  try {
    s.check_inside(x);
    FAIL("a point outside the bounds was accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(message_contains(e, "e_ss"));
  }
  CHECK_THROWS_AS(s.named(Eigen::VectorXd(3)), std::invalid_argument);
  try {
    s.free_vector({{"e_ss", 0.3}});
    FAIL("a missing free parameter was accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(message_contains(e, "mur_ss"));
  }
  try {
    s.free_vector({{"e_ss", 0.3}, {"mur_ss", 0.02}, {"typo", 1.0}});
    FAIL("an unknown parameter name was accepted");
  } catch (const std::invalid_argument& e) {
    CHECK(message_contains(e, "typo"));
  }
}

TEST_CASE("inconsistent parameter definitions are rejected with the parameter's name", "[parameter_space]") {
  ParameterSpace s;
  s.add({"a", "x.a", 0.0, 1.0, std::nullopt, std::nullopt, std::nullopt});
  const auto rejects = [&](Parameter p, const std::string& expected) {
    try {
      s.add(p);
      FAIL("accepted parameter " + p.name);
    } catch (const std::invalid_argument& e) {
      CHECK(message_contains(e, expected));
    }
  };
  rejects({"b", "x.b", 1.0, 1.0, std::nullopt, std::nullopt, std::nullopt}, "'b'");
  rejects({"c", "x.c", 0.0, 1.0, 1.5, std::nullopt, std::nullopt}, "'c'");
  rejects({"a", "x.other", 0.0, 1.0, std::nullopt, std::nullopt, std::nullopt}, "twice");
  rejects({"d", "x.a", 0.0, 1.0, std::nullopt, std::nullopt, std::nullopt}, "x.a");
  rejects({"e", "x.e", 0.0, 1.0, std::nullopt, 0.5, std::nullopt}, "'e'");
  rejects({"f", "x.f", 0.0, 1.0, std::nullopt, 0.5, -0.1}, "'f'");
  CHECK(s.size() == 1);
}
