#include "app/cli_numbers.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "qrl/error.hpp"

namespace qrl::internal {

namespace {

// The shortest decimal text that reads back as v (0.67, not 0.67000000000000004).
std::string shortest(double v) {
  for (int precision = 1; precision <= 17; ++precision) {
    std::ostringstream s;
    s.precision(precision);
    s << v;
    if (std::strtod(s.str().c_str(), nullptr) == v) return s.str();
  }
  return std::to_string(v);
}

[[noreturn]] void refuse(const std::string& flag, const std::string& text, const std::string& why,
                         const std::string& allowed) {
  throw InvalidInput(flag + " = '" + text + "' " + why + ": allowed is " + allowed);
}

}  // namespace

double parse_real(const std::string& flag, const std::string& text, const std::string& allowed) {
  if (text.empty()) refuse(flag, text, "is empty", allowed);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) refuse(flag, text, "is not a number", allowed);
  // ERANGE also flags an underflow, whose result (subnormal, or 0 below half the smallest one) is
  // the correctly rounded value: only an overflow, inf, is not a finite number.
  if (std::isnan(v) || std::isinf(v)) refuse(flag, text, "is not a finite number", allowed);
  return v;
}

long long parse_integer(const std::string& flag, const std::string& text, const std::string& allowed) {
  if (text.empty()) refuse(flag, text, "is empty", allowed);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (end != text.c_str() + text.size()) refuse(flag, text, "is not an integer", allowed);
  if (errno == ERANGE) refuse(flag, text, "is out of range", allowed);
  return v;
}

void settle_default_lmin(QrlParameters& lattice, bool lmin_given, double smallest_acut,
                         bool angle_springs) {
  if (lmin_given) return;
  lattice.L_min = default_lmin(smallest_acut, angle_springs);
  if (lattice.L_min <= smallest_acut) return;
  throw InvalidInput("--lmin defaults to " + shortest(lattice.L_min) + " (d), above --acut = " +
                     shortest(smallest_acut) + " with angle springs (c_phi0 != 0): give --lmin <= " +
                     shortest(smallest_acut) + " (angle springs join triangles with sides in (lmin, acut))");
}

NumberOptions::Entry& NumberOptions::add(CLI::App& app, const std::string& flag,
                                         const std::string& what, const std::string& allowed,
                                         const std::string& default_text, bool generator) {
  entries_.push_back(std::make_unique<Entry>());
  Entry& e = *entries_.back();
  e.flag = flag;
  e.allowed = allowed;
  e.generator = generator;
  e.option = app.add_option(flag, e.text, what + " [allowed: " + allowed + "; default: " + default_text + "]");
  e.option->type_name("NUMBER");
  return e;
}

void NumberOptions::add_real(CLI::App& app, const std::string& flag, double& target,
                             const std::string& what, const std::string& allowed,
                             std::function<bool(double)> ok, bool generator) {
  Entry& e = add(app, flag, what, allowed, shortest(target), generator);
  e.apply = [&target, ok](const Entry& self) {
    const double v = parse_real(self.flag, self.text, self.allowed);
    if (!ok(v)) refuse(self.flag, self.text, "is out of range", self.allowed);
    target = v;
  };
}

std::string integer_range_text(long long min, long long max) {
  return "integer " + std::to_string(min) + ".." + std::to_string(max);
}

void NumberOptions::add_int(CLI::App& app, const std::string& flag, int& target,
                            const std::string& what, long min, long max, bool generator,
                            const std::string& condition) {
  const std::string allowed = integer_range_text(min, max) + (condition.empty() ? "" : " " + condition);
  Entry& e = add(app, flag, what, allowed, std::to_string(target), generator);
  e.option->type_name("INT");
  e.apply = [&target, min, max](const Entry& self) {
    const long long v = parse_integer(self.flag, self.text, self.allowed);
    if (v < min || v > max) refuse(self.flag, self.text, "is out of range", self.allowed);
    target = static_cast<int>(v);
  };
}

void NumberOptions::add_uint64(CLI::App& app, const std::string& flag, std::uint64_t& target,
                               const std::string& what, bool generator) {
  const std::string allowed = "an integer 0 .. 18446744073709551615";
  Entry& e = add(app, flag, what, allowed, std::to_string(target), generator);
  e.option->type_name("UINT64");
  e.apply = [&target](const Entry& self) {
    const std::string& t = self.text;
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos)
      refuse(self.flag, t, "is not a non-negative integer", self.allowed);
    errno = 0;
    const unsigned long long v = std::strtoull(t.c_str(), nullptr, 10);
    if (errno == ERANGE) refuse(self.flag, t, "is out of range", self.allowed);
    target = static_cast<std::uint64_t>(v);
  };
}

std::vector<std::string> split_list(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

void NumberOptions::convert() const {
  for (const auto& e : entries_)
    if (e->option->count() > 0) e->apply(*e);
}

std::string NumberOptions::given_generator_options() const {
  std::string given;
  for (const auto& e : entries_) {
    if (!e->generator || e->option->count() == 0) continue;
    if (!given.empty()) given += ", ";
    given += e->flag;
  }
  return given;
}

}  // namespace qrl::internal
