#include <gtest/gtest.h>

#include "stack_partition.hpp"

namespace pinhole::acquisition::detail {
namespace {

std::vector<bool> present_from(int size_z, int size_c, const std::vector<PlaneIndex>& planes) {
  std::vector<bool> p(static_cast<std::size_t>(size_z * size_c), false);
  for (const PlaneIndex& q : planes) p[static_cast<std::size_t>(q.z * size_c + q.c)] = true;
  return p;
}

TEST(StackPartition, CompleteStackIsAllInTheMainImage) {
  std::vector<bool> all(6, true);
  const auto p = partition_planes(3, 2, all);
  EXPECT_TRUE(p.complete);
  EXPECT_EQ(p.first_z, 0);
  EXPECT_EQ(p.size_z, 3);
  EXPECT_EQ(p.channels, (std::vector<int>{0, 1}));
  EXPECT_EQ(p.in_stack, (std::vector<PlaneIndex>{{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}, {2, 1}}));
  EXPECT_TRUE(p.missing.empty());
}

TEST(StackPartition, LongestRunWinsAndTheLowestOnATie) {
  // z: 0 1 . 3 4 5 . 7 8   -> run 3..5
  const auto p = partition_planes(9, 1, present_from(9, 1, {{0, 0}, {1, 0}, {3, 0}, {4, 0}, {5, 0}, {7, 0}, {8, 0}}));
  EXPECT_EQ(p.first_z, 3);
  EXPECT_EQ(p.size_z, 3);
  EXPECT_EQ(p.set_aside[0], (std::vector<PlaneIndex>{{0, 0}, {1, 0}, {7, 0}, {8, 0}}));
  EXPECT_EQ(p.missing, (std::vector<PlaneIndex>{{2, 0}, {6, 0}}));
  EXPECT_FALSE(p.complete);

  const auto tie = partition_planes(5, 1, present_from(5, 1, {{0, 0}, {1, 0}, {3, 0}, {4, 0}}));
  EXPECT_EQ(tie.first_z, 0);
  EXPECT_EQ(tie.size_z, 2);
}

TEST(StackPartition, AZPositionCountsOnlyWithEveryChannel) {
  const auto p = partition_planes(3, 2, present_from(3, 2, {{0, 0}, {0, 1}, {1, 0}, {2, 0}, {2, 1}}));
  EXPECT_EQ(p.size_z, 1);
  EXPECT_EQ(p.first_z, 0);
  EXPECT_EQ(p.set_aside[0], (std::vector<PlaneIndex>{{1, 0}, {2, 0}}));
  EXPECT_EQ(p.set_aside[1], (std::vector<PlaneIndex>{{2, 1}}));
}

TEST(StackPartition, FallsBackToTheChannelWithTheLongestRun) {
  const auto p = partition_planes(4, 2, present_from(4, 2, {{0, 0}, {1, 1}, {2, 1}}));
  EXPECT_EQ(p.channels, std::vector<int>{1});
  EXPECT_EQ(p.first_z, 1);
  EXPECT_EQ(p.size_z, 2);
  EXPECT_EQ(p.set_aside[0], (std::vector<PlaneIndex>{{0, 0}}));
}

TEST(StackPartition, NothingAcquired) {
  const auto p = partition_planes(2, 2, std::vector<bool>(4, false));
  EXPECT_EQ(p.size_z, 0);
  EXPECT_TRUE(p.channels.empty());
  EXPECT_EQ(p.missing.size(), 4u);
}

}  // namespace
}  // namespace pinhole::acquisition::detail
