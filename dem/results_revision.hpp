#pragma once
// The revision of the numbers the engine gives. It goes up with every change that alters what a rig
// run yields for the same config and seed (a change of physics or of the order of its sums), and stays
// when a change leaves every bit as it was. A study's journal records it with each run, and a resumed
// study reuses only runs of the present revision: a run of another engine is not the run it asks for.
//
// 1: every journal written before the revision was recorded.
// 2: the forces after a change from outside (first step, set_pose, add_body, remove_bodies) no longer
//    wind the contact springs on by an extra step.
// 3: the bodies are stored in slabs across the longest side of the box of the bodies in contact (was:
//    of all bodies), which changes the order of the sums wherever the two boxes' longest sides differ.
// 4: the neighbour list is built again when two members could have come a skin closer (by the box of
//    their displacements) or a member and a wall a skin (was: when a member had moved half a skin), so
//    the list builds, and the spatial sorts made at them, fall at other steps.
namespace demcal::dem {

inline constexpr int kResultsRevision = 4;

}  // namespace demcal::dem
