#include "procspace/models/param_groups.hpp"

#include <gtest/gtest.h>

namespace procspace {
namespace {

TEST(ParamGroups, FollowTheDottedPrefixInSpecOrder) {
  const ParamSpec spec({{"body.height", 0, 1, 0.5, ""},
                        {"seed", 0, 1, 0.5, ""},
                        {"rod.count", 0, 1, 0.5, ""},
                        {"body.width", 0, 1, 0.5, ""}});
  const std::vector<ParamGroup> groups = group_params(spec);
  ASSERT_EQ(groups.size(), 3u);
  EXPECT_EQ(groups[0].name, "body");
  EXPECT_EQ(groups[0].indices, (std::vector<size_t>{0, 3}));
  EXPECT_EQ(groups[1].name, "general");
  EXPECT_EQ(groups[1].indices, (std::vector<size_t>{1}));
  EXPECT_EQ(groups[2].name, "rod");
  EXPECT_EQ(groups[2].indices, (std::vector<size_t>{2}));
  EXPECT_TRUE(group_params(ParamSpec()).empty());
}

}  // namespace
}  // namespace procspace
