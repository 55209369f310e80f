#include "dem/search_runs.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace demcal::dem {

std::vector<int> redraw_search_runs(const std::vector<int>& runs, const std::vector<double>& seconds,
                                    const std::vector<int>& first_member, int num_members) {
  const int team = static_cast<int>(seconds.size());
  const int nb = static_cast<int>(first_member.size());
  if (team < 2 || runs.size() != static_cast<size_t>(team) + 1 || runs.front() != 0 || runs.back() != nb ||
      std::any_of(seconds.begin(), seconds.end(), [](double x) { return !(x > 0); }))
    return {};
  const auto member_at = [&](int body) { return body < nb ? first_member[body] : num_members; };
  const double total = std::accumulate(seconds.begin(), seconds.end(), 0.0);
  std::vector<int> next(static_cast<size_t>(team) + 1, nb);
  next[0] = 0;
  double before = 0;  // the time of runs [0, j)
  for (int k = 1, j = 0; k < team; ++k) {
    const double target = total * k / team;
    while (j + 1 < team && before + seconds[j] < target) before += seconds[j++];
    const int m0 = member_at(runs[j]), m1 = member_at(runs[j + 1]);
    const double share = std::clamp((target - before) / seconds[j], 0.0, 1.0);  // of run j's members
    const int member = m0 + static_cast<int>(std::lround(share * (m1 - m0)));
    const auto body = static_cast<int>(std::lower_bound(first_member.begin(), first_member.end(), member) -
                                       first_member.begin());
    next[k] = std::max(next[k - 1], static_cast<int>(std::lround(0.5 * (runs[k] + body))));
  }
  return next;
}

}  // namespace demcal::dem
