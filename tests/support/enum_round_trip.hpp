#pragma once
// One check for every enum's names (common/enum_names.hpp's tables behind to_string/from_string):
// each value's name is to_string's and reads back as the value, and each of `refused` is refused by
// from_string, which leaves the value it was given untouched; expect_names also checks names_of.
#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "qrl/names.hpp"

namespace qrl::test {

template <class E>
void expect_round_trip(std::initializer_list<std::pair<E, const char*>> names,
                       std::initializer_list<const char*> refused = {"bogus", ""}) {
  for (const auto& [value, name] : names) {
    EXPECT_STREQ(to_string(value), name);  // unqualified: ADL finds every enum's overload
    E parsed{};
    ASSERT_TRUE(from_string(name, &parsed)) << name;
    EXPECT_EQ(parsed, value) << name;
  }
  for (const char* text : refused) {
    E untouched = names.begin()->first;
    EXPECT_FALSE(from_string(text, &untouched)) << text;
    EXPECT_EQ(untouched, names.begin()->first) << text;
  }
}

// The same, for an enum with qrl::names_of (qrl/names.hpp): its names are these, in this order.
template <class E>
void expect_names(std::initializer_list<std::pair<E, const char*>> names,
                  std::initializer_list<const char*> refused = {"bogus", ""}) {
  expect_round_trip<E>(names, refused);
  std::vector<std::string> listed;
  for (const auto& entry : names) listed.emplace_back(entry.second);
  EXPECT_EQ(qrl::names_of<E>(), listed);
}

}  // namespace qrl::test
