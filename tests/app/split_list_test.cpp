// split_list: the parts of a list option, empty ones kept so that each is refused on its own.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/cli_numbers.hpp"

namespace {

using qrl::internal::split_list;
using Parts = std::vector<std::string>;

TEST(SplitList, KeepsEmptyPartsAndATrailingOne) {
  EXPECT_EQ(split_list("", ','), Parts{});
  EXPECT_EQ(split_list("5", ','), Parts{"5"});
  EXPECT_EQ(split_list("5,,10", ','), (Parts{"5", "", "10"}));
  EXPECT_EQ(split_list("3,", ','), (Parts{"3", ""}));
  EXPECT_EQ(split_list(",", ','), (Parts{"", ""}));
  EXPECT_EQ(split_list("0:0.9:0.05", ':'), (Parts{"0", "0.9", "0.05"}));
}

}  // namespace
