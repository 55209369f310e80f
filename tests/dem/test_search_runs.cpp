// The runs of bodies the threads of a list build search: they follow the measured search times.
#include <catch2/catch.hpp>
#include <numeric>
#include <vector>

#include "dem/search_runs.hpp"

using demcal::dem::redraw_search_runs;

namespace {
// n bodies of one member each.
std::vector<int> spheres(int n) {
  std::vector<int> first(static_cast<size_t>(n));
  std::iota(first.begin(), first.end(), 0);
  return first;
}
}  // namespace

TEST_CASE("search runs: equal times keep the runs", "[neighbour]") {
  const auto first = spheres(100);
  CHECK(redraw_search_runs({0, 50, 100}, {1e-3, 1e-3}, first, 100) == std::vector<int>{0, 50, 100});
  CHECK(redraw_search_runs({0, 30, 100}, {2e-3, 2e-3}, first, 100) == std::vector<int>{0, 30, 100});
}

TEST_CASE("search runs: the slower run gives bodies to the faster, halfway to the balance", "[neighbour]") {
  const auto first = spheres(100);
  // Run 1 takes three times as long per body: time is balanced at 2 of 4 units, a third of the way
  // into run 1 (body 67); the next boundary lies halfway from 50 there, at 58.5, rounded.
  CHECK(redraw_search_runs({0, 50, 100}, {1.0, 3.0}, first, 100) == std::vector<int>{0, 59, 100});
  // The other way round: balance two thirds of the way into run 0 (body 33), next boundary 41.5, rounded.
  CHECK(redraw_search_runs({0, 50, 100}, {3.0, 1.0}, first, 100) == std::vector<int>{0, 42, 100});
  // Repeated with the rates those times imply, the runs converge on the balanced boundary.
  std::vector<int> runs{0, 50, 100};
  for (int build = 0; build < 20; ++build) {
    const double t0 = runs[1] * 1.0, t1 = (100 - runs[1]) * 3.0;  // 1 and 3 time units per body
    runs = redraw_search_runs(runs, {t0, t1}, first, 100);
  }
  CHECK(runs[1] == 75);  // 75 bodies at 1 unit balance 25 at 3
}

TEST_CASE("search runs: clumps are weighed by their members", "[neighbour]") {
  // Ten bodies of 10 members each, then ten spheres: 110 members. Runs {0, 10, 20}: 100 members, then 10.
  std::vector<int> first;
  for (int i = 0; i < 10; ++i) first.push_back(10 * i);
  for (int i = 0; i < 10; ++i) first.push_back(100 + i);
  // Equal time per member (10 and 1 units): balance at member 55, in body 5; the run starts at the next
  // body, 6, and the boundary moves halfway from 10 there.
  CHECK(redraw_search_runs({0, 10, 20}, {10.0, 1.0}, first, 110) == std::vector<int>{0, 8, 20});
}

TEST_CASE("search runs: unusable times give no runs", "[neighbour]") {
  const auto first = spheres(100);
  CHECK(redraw_search_runs({0, 50, 100}, {1.0, 0.0}, first, 100).empty());  // a thread not timed
  CHECK(redraw_search_runs({0, 100}, {1.0}, first, 100).empty());           // one thread
  CHECK(redraw_search_runs({0, 50, 90}, {1.0, 1.0}, first, 100).empty());   // runs of another body count
}
