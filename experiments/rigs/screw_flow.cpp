#include "experiments/rigs/screw_flow.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace demcal::experiments {

OutletFlowMeter::OutletFlowMeter(double bin_width) : bin_width_(bin_width) {
  if (!(bin_width > 0))
    throw std::invalid_argument("OutletFlowMeter: bin_width must be positive, got " +
                                std::to_string(bin_width));
}

void OutletFlowMeter::record(double time, double mass) {
  if (!events_.empty() && time < events_.back().first)
    throw std::invalid_argument("OutletFlowMeter::record: times must not decrease");
  events_.emplace_back(time, mass);
  total_mass_ += mass;
  ++pieces_;
}

double OutletFlowMeter::mass_between(double t0, double t1) const {
  double m = 0;
  for (const auto& [t, mass] : events_)
    if (t > t0 && t <= t1) m += mass;
  return m;
}

double OutletFlowMeter::mean_flow(double t0, double t1) const {
  if (!(t1 > t0)) throw std::invalid_argument("OutletFlowMeter::mean_flow: the window must have t1 > t0");
  return mass_between(t0, t1) / (t1 - t0);
}

std::vector<double> OutletFlowMeter::bin_lengths(double t_end) const {
  std::vector<double> lengths;
  if (!(t_end > 0)) return lengths;
  const auto full = static_cast<std::size_t>(std::floor(t_end / bin_width_));
  for (std::size_t k = 0; k < full; ++k) lengths.push_back(bin_width_);
  const double rest = t_end - static_cast<double>(full) * bin_width_;
  // A remainder under half a bin joins the last bin rather than standing alone: a bin a few time
  // steps long would turn one discharged piece into a spike.
  if (lengths.empty() || rest >= 0.5 * bin_width_)
    lengths.push_back(rest);
  else
    lengths.back() += rest;
  return lengths;
}

std::vector<std::pair<double, double>> OutletFlowMeter::series(double t_end) const {
  const std::vector<double> lengths = bin_lengths(t_end);
  std::vector<std::pair<double, double>> out;
  double start = 0;
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    // The last bin closes at t_end itself, so nothing recorded by then is lost to rounding.
    const double end = k + 1 == lengths.size() ? t_end : start + lengths[k];
    out.emplace_back(0.5 * (start + end), mass_between(k == 0 ? -1.0 : start, end) / (end - start));
    start = end;
  }
  return out;
}

}  // namespace demcal::experiments
