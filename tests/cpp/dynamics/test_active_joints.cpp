// The active-joint spec (auto | front | back | J3 | [J3, J5] | all) and the order auto tries.
#include <gtest/gtest.h>

#include "freeswing/core/error.hpp"
#include "freeswing/dynamics/active_joints.hpp"

using namespace freeswing;

TEST(ActiveSpec, ParsesEveryForm) {
  EXPECT_EQ(parse_active_spec("auto").kind, ActiveSpec::Kind::Auto);
  EXPECT_EQ(parse_active_spec(" Front ").kind, ActiveSpec::Kind::Side);
  EXPECT_EQ(parse_active_spec("back").side, ActiveSide::Back);
  const ActiveSpec j3 = parse_active_spec("J3");
  ASSERT_EQ(j3.kind, ActiveSpec::Kind::Joint);
  EXPECT_EQ(j3.joints, std::vector<int>{2});
  EXPECT_EQ(parse_active_spec("j3").joints, std::vector<int>{2});
  EXPECT_EQ(parse_active_spec("4").joints, std::vector<int>{3});
  const ActiveSpec two = parse_active_spec("[J3, J5]");
  EXPECT_EQ(two.kind, ActiveSpec::Kind::Several);
  EXPECT_EQ(two.joints, (std::vector<int>{2, 4}));
  EXPECT_EQ(two.text(), "[J3, J5]");
  EXPECT_EQ(parse_active_spec("all").text(), "all");
  for (const char* bad : {"sideways", "J0", "J", "[J3, J3]", "[J3", "J3,", ""})
    EXPECT_THROW(parse_active_spec(bad), InputError) << bad;
}

TEST(ActiveSpec, CandidatesStartWithThePapersNeighbourAndCoverEveryHealthyJoint) {
  // J4 of 7 fails: J3 (front) first, then J5, then J2, J6, J1, J7.
  EXPECT_EQ(active_candidates(7, 3, parse_active_spec("auto")), (std::vector<int>{2, 4, 1, 5, 0, 6}));
  // J1 fails: J2 (the paper's choice for J1) first.
  EXPECT_EQ(active_candidates(7, 0, parse_active_spec("auto")), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(active_candidates(7, 6, parse_active_spec("auto")), (std::vector<int>{5, 4, 3, 2, 1, 0}));
  EXPECT_EQ(active_candidates(7, 3, parse_active_spec("back")), std::vector<int>{4});
  EXPECT_EQ(active_candidates(7, 3, parse_active_spec("J1")), std::vector<int>{0});
  EXPECT_THROW(active_candidates(7, 3, parse_active_spec("J4")), InputError);  // the failed joint
  EXPECT_THROW(active_candidates(7, 3, parse_active_spec("J9")), InputError);
  EXPECT_THROW(active_candidates(7, 6, parse_active_spec("back")), InputError);
  // A several-joint controller is registered in every build (cruise; ocp too with CasADi), so
  // several joints at once are no single candidate: several_active_joints() gives the set.
  EXPECT_TRUE(active_candidates(7, 3, parse_active_spec("[J3, J5]")).empty());
  EXPECT_EQ(several_active_joints(7, 3, parse_active_spec("[J5, J3]")), (std::vector<int>{2, 4}));
  EXPECT_EQ(several_active_joints(7, 3, parse_active_spec("all")), (std::vector<int>{0, 1, 2, 4, 5, 6}));
  EXPECT_THROW(several_active_joints(7, 3, parse_active_spec("[J3, J4]")), InputError);  // J4 failed
}
