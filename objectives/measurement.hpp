#pragma once
// A bench measurement the simulation should reproduce, and how its misfit enters the residual vector.
#include <string>

namespace demcal::objectives {

enum class ErrorKind {
  relative,      // (sim - measured) / measured
  standardised,  // (sim - measured) / spread
  absolute,      // sim - measured
};

std::string to_string(ErrorKind kind);
ErrorKind parse_error_kind(const std::string& text);  // throws naming the text and the valid kinds

struct Measurement {
  std::string rig;         // rig id in the study
  std::string observable;  // name of the rig's observable
  double value = 0.0;      // bench mean
  double spread = 0.0;     // bench standard deviation (needed for standardised errors)
  ErrorKind kind = ErrorKind::relative;
  double weight = 1.0;  // the residual is multiplied by sqrt(weight)

  std::string label() const { return rig + "." + observable; }
};

// The weighted residual of one simulated mean against the measurement.
double residual(const Measurement& m, double simulated);

// Throws std::invalid_argument naming the measurement when it cannot define a residual.
void check_measurement(const Measurement& m);

}  // namespace demcal::objectives
