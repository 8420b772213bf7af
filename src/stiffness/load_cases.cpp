// The names of the cross-checks' load cases, one table for to_string, from_string and names_of.
#include <string>
#include <utility>
#include <vector>

#include "common/enum_names.hpp"
#include "qrl/cross_checks.hpp"

namespace qrl {

namespace {
constexpr std::pair<LoadCases, const char*> kLoadCases[] = {{LoadCases::paper, "paper"}, {LoadCases::all, "all"}};
}  // namespace

const char* to_string(LoadCases value) { return internal::name_of(kLoadCases, value); }
bool from_string(const std::string& text, LoadCases* value) { return internal::value_of(kLoadCases, text, value); }
template <>
std::vector<std::string> names_of<LoadCases>() { return internal::names_in(kLoadCases); }

}  // namespace qrl
