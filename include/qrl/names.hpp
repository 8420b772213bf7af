#pragma once
// The names of an enum's values, in declaration order: what to_string gives and from_string reads
// (one table per enum in the library), so that a command line's list of choices, its --help and a
// binding's docstring are made from the library's names instead of restating them. Specialised for
// the enums of the public headers that have to_string / from_string (declared beside each enum).
#include <string>
#include <vector>

namespace qrl {

template <class E>
std::vector<std::string> names_of();

}  // namespace qrl
