#include <gtest/gtest.h>

#include "justask/core/string_util.h"

namespace justask {
namespace {

using Items = std::vector<std::string>;

TEST(SplitList, DropsEmptyItemsByDefault) {
  EXPECT_EQ(splitList("a,b,c"), (Items{"a", "b", "c"}));
  EXPECT_EQ(splitList("a,,b,"), (Items{"a", "b"}));
  EXPECT_EQ(splitList(",a"), (Items{"a"}));
  EXPECT_TRUE(splitList("").empty());
  EXPECT_TRUE(splitList(",,").empty());
  EXPECT_EQ(splitList("x y;z", ';'), (Items{"x y", "z"}));
}

TEST(SplitList, KeepsEmptyItemsBetweenSeparatorsAsGetlineDoes) {
  EXPECT_EQ(splitList("a,,b,", ',', false), (Items{"a", "", "b"}));
  EXPECT_EQ(splitList(",a", ',', false), (Items{"", "a"}));
  EXPECT_TRUE(splitList("", ',', false).empty());
}

}  // namespace
}  // namespace justask

namespace justask {
namespace {

TEST(JoinList, PutsTheSeparatorBetweenItemsOnly) {
  EXPECT_EQ(joinList({"a", "b", "c"}), "a, b, c");
  EXPECT_EQ(joinList({"a", "b"}, ","), "a,b");
  EXPECT_EQ(joinList({"only"}), "only");
  EXPECT_EQ(joinList({}), "");
  EXPECT_EQ(joinList(splitList("x,y,,z"), ","), "x,y,z");
}

}  // namespace
}  // namespace justask
