#pragma once
// The runs of bodies the threads of a list build search for pairs. The force blocks share out a
// step's work, not the search's: a heap of clumps has more candidates per member in one block than in
// the other. So the runs start at the blocks and then follow the measured search times.
#include <vector>

namespace demcal::dem {

// The next runs (the first body slot of each thread's run, then the number of bodies) from this build's
// runs and the time each thread took to search its run. first_member[i] is body i's first member, and
// members are stored body by body (num_members after the last). The summed time is taken to grow
// linearly over each run's members, at that run's time per member. The next runs start halfway from the
// old starts to where that time reaches equal shares of the total, since a build's search times are a
// few hundred microseconds and jitter. Empty when the times cannot be used: fewer than two runs, or a
// time that is not positive (a thread of the team searched nothing, or was not timed).
std::vector<int> redraw_search_runs(const std::vector<int>& runs, const std::vector<double>& seconds,
                                    const std::vector<int>& first_member, int num_members);

}  // namespace demcal::dem
