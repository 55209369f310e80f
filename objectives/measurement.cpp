#include "objectives/measurement.hpp"

#include <cmath>
#include <stdexcept>

namespace demcal::objectives {

std::string to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::relative:
      return "relative";
    case ErrorKind::standardised:
      return "standardised";
    case ErrorKind::absolute:
      return "absolute";
  }
  return "unknown";
}

ErrorKind parse_error_kind(const std::string& text) {
  if (text == "relative") return ErrorKind::relative;
  if (text == "standardised" || text == "standardized") return ErrorKind::standardised;
  if (text == "absolute") return ErrorKind::absolute;
  throw std::invalid_argument("unknown error kind '" + text +
                              "' (expected relative, standardised or absolute)");
}

double residual(const Measurement& m, double simulated) {
  const double difference = simulated - m.value;
  double scaled = difference;
  if (m.kind == ErrorKind::relative) scaled = difference / m.value;
  if (m.kind == ErrorKind::standardised) scaled = difference / m.spread;
  return scaled * std::sqrt(m.weight);
}

void check_measurement(const Measurement& m) {
  const std::string what = "measurement '" + m.label() + "'";
  if (m.rig.empty() || m.observable.empty())
    throw std::invalid_argument(what + ": needs both a rig id and an observable name");
  if (!std::isfinite(m.value)) throw std::invalid_argument(what + ": measured value must be finite");
  if (!(std::isfinite(m.weight) && m.weight >= 0.0))
    throw std::invalid_argument(what + ": weight must be finite and >= 0");
  if (m.kind == ErrorKind::relative && m.value == 0.0)
    throw std::invalid_argument(what + ": a relative error needs a non-zero measured value");
  if (m.kind == ErrorKind::standardised && !(std::isfinite(m.spread) && m.spread > 0.0))
    throw std::invalid_argument(what + ": a standardised error needs a positive spread");
}

}  // namespace demcal::objectives
