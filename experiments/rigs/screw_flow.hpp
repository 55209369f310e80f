#pragma once
// Mass flow at a conveyor outlet as the bench's scale sees it: discharged pieces are recorded with the
// time they left, and the flow is read per time bin (the scale read every bin) and as a mean over a
// window (the steady flow after start-up).
#include <cstddef>
#include <utility>
#include <vector>

namespace demcal::experiments {

class OutletFlowMeter {
 public:
  // Throws std::invalid_argument unless bin_width > 0.
  explicit OutletFlowMeter(double bin_width);

  // A piece of `mass` kg discharged at `time` s (times must not decrease).
  void record(double time, double mass);

  double bin_width() const { return bin_width_; }
  double total_mass() const { return total_mass_; }
  std::size_t pieces() const { return pieces_; }
  // Mass discharged in the window (t0, t1], kg.
  double mass_between(double t0, double t1) const;
  // mass_between(t0, t1) / (t1 - t0), kg/s; throws std::invalid_argument unless t1 > t0.
  double mean_flow(double t0, double t1) const;
  // Flow per bin (k w, (k + 1) w] up to t_end, as (bin centre, kg/s). The last bin ends at t_end: a
  // remainder of at least half a bin is a bin of its own, a shorter one lengthens the last full bin.
  // So the bins tile (0, t_end] and the sum of flow times bin length is the mass discharged by t_end.
  std::vector<std::pair<double, double>> series(double t_end) const;
  // Lengths of the bins of series(t_end), s.
  std::vector<double> bin_lengths(double t_end) const;

 private:
  double bin_width_;
  std::vector<std::pair<double, double>> events_;  // (time, mass)
  double total_mass_ = 0;
  std::size_t pieces_ = 0;
};

}  // namespace demcal::experiments
