// Checks every simulated world must pass the same way, shared by the worlds' own tests.
#pragma once

#include <gtest/gtest.h>

#include "skillab/simulator.hpp"

namespace skillab::test {

/// The ground truth cup_occluded, on a world with its roadmap installed, the cup at its default
/// home (2, 2) and the interactor idle: the open hand just south of the upright cup, between the
/// eyes and the cup, hides most of it; in the far south-east corner nothing of it.
inline void expect_arm_in_front_occludes_cup(Simulator& s) {
  s.reset({2, 1});
  GroundTruth g = s.ground_truth();
  EXPECT_FALSE(g.cup_toppled);
  EXPECT_GT(g.cup_occluded_share, 0.5);
  EXPECT_TRUE(g.cup_occluded);
  s.reset({9, 0});
  g = s.ground_truth();
  EXPECT_EQ(g.cup_occluded_share, 0.0);
  EXPECT_FALSE(g.cup_occluded);
}

}  // namespace skillab::test
