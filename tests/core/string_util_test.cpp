#include <gtest/gtest.h>

#include <cstdint>

#include "justask/core/json_util.h"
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

TEST(JsonUtil, IsIntegerInComparesBeforeNarrowing) {
  using nlohmann::json;
  EXPECT_TRUE(justask::isIntegerIn(json(5), 0, 10));
  EXPECT_TRUE(justask::isIntegerIn(json(-3), -3, 0));
  EXPECT_FALSE(justask::isIntegerIn(json(-4), -3, 0));
  EXPECT_FALSE(justask::isIntegerIn(json(4294967296LL), 0, 2147483647));          // 2^32 is not 0
  EXPECT_FALSE(justask::isIntegerIn(json(18446744073709551615ULL), -1, 2147483647));  // 2^64 - 1 is not -1
  EXPECT_FALSE(justask::isIntegerIn(json(18446744073709551615ULL), 0, INT64_MAX));  // over int64
  EXPECT_FALSE(justask::isIntegerIn(json(1.0), 0, 10));
  EXPECT_FALSE(justask::isIntegerIn(json("3"), 0, 10));
  EXPECT_FALSE(justask::isIntegerIn(json(3u), 4, 10));
  EXPECT_FALSE(justask::isIntegerIn(json(0u), -5, -1));
}
