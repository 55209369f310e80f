#pragma once
// Time-scale estimates for choosing and checking the integration step.
#include <cmath>

#include "dem/math.hpp"

namespace demcal::dem {

// Rayleigh wave time of the smallest sphere: T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766).
inline double rayleigh_time(double radius, double density, double shear_modulus, double poisson) {
  return kPi * radius * std::sqrt(density / shear_modulus) / (0.1631 * poisson + 0.8766);
}

// Duration of an undamped Hertz impact at approach speed v: t_c = 3.2181 (m*^2 / (k^2 v))^(1/5) with
// k = 4/3 Y* sqrt(R*); 3.2181 is the duration of X'' = -X^(3/2) entered at unit speed.
inline double hertz_contact_time(double mass_eff, double radius_eff, double youngs_eff, double speed) {
  const double k = 4.0 / 3.0 * youngs_eff * std::sqrt(radius_eff);
  return 3.2180 * std::pow(mass_eff * mass_eff / (k * k * speed), 0.2);
}

}  // namespace demcal::dem
