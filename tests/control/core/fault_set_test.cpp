// SPDX-License-Identifier: MIT
#include "control/core/fault.hpp"

#include <gtest/gtest.h>

namespace strider::core {

TEST(FaultSetTest, KeepsTheFirstFaultAndTheFirstRecordOfEachId) {
  FaultSet f;
  EXPECT_FALSE(f.any());
  f.Latch(FaultId::kJointVelocityLimit, 10, 3, 25.0);
  f.Latch(FaultId::kStalePlan, 11, -1, 0.4);
  f.Latch(FaultId::kJointVelocityLimit, 12, 4, 30.0);
  ASSERT_TRUE(f.any());
  EXPECT_TRUE(f.has(FaultId::kStalePlan));
  EXPECT_FALSE(f.has(FaultId::kFall));
  EXPECT_EQ(f.first().id, FaultId::kJointVelocityLimit);
  EXPECT_EQ(f.first().cycle, 10u);
  EXPECT_EQ(f.record(FaultId::kJointVelocityLimit).index, 3);
  EXPECT_DOUBLE_EQ(f.record(FaultId::kJointVelocityLimit).value, 25.0);
  f.Clear();
  EXPECT_FALSE(f.any());
}

TEST(FaultSetTest, EveryIdHasAName) {
  for (int i = 0; i < static_cast<int>(FaultId::kCount); ++i)
    EXPECT_STRNE(ToString(static_cast<FaultId>(i)), "unknown") << i;
}

}  // namespace strider::core
