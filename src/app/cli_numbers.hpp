#pragma once
// Numeric command-line options, parsed strictly and checked against their allowed range, for the
// qrl tools. CLI11 collects the raw text; convert() turns it into numbers, so that every bad value
// (not a number, NaN, inf, out of range) gets one kind of message: it names the option, the value
// and the allowed range.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "qrl/lattice.hpp"

namespace qrl::internal {

class NumberOptions {
 public:
  // generator: the option defines how a lattice is generated (refused together with --network).
  void add_real(CLI::App& app, const std::string& flag, double& target, const std::string& what,
                const std::string& allowed, std::function<bool(double)> ok, bool generator);
  // Allowed: "integer <min>..<max>", then `condition` when there is one (what else the value must
  // satisfy, checked later), so that --help and the refusal state the range that is checked.
  void add_int(CLI::App& app, const std::string& flag, int& target, const std::string& what, long min,
               long max, bool generator, const std::string& condition = "");
  void add_uint64(CLI::App& app, const std::string& flag, std::uint64_t& target,
                  const std::string& what, bool generator);

  // Converts and checks every given option; throws qrl::InvalidInput on the first bad one.
  void convert() const;

  // The generator options given on the command line, e.g. "--cells, --kdev" ("" if none).
  std::string given_generator_options() const;

 private:
  struct Entry {
    std::string flag, allowed;
    std::string text;
    CLI::Option* option = nullptr;
    bool generator = false;
    std::function<void(const Entry&)> apply;
  };
  std::vector<std::unique_ptr<Entry>> entries_;
  Entry& add(CLI::App& app, const std::string& flag, const std::string& what,
             const std::string& allowed, const std::string& default_text, bool generator);
};

// The user gave no --lmin: L_min is qrl::default_lmin (without angle springs anywhere in the run
// it follows the smallest a_cut); one above that a_cut, with angle springs, is refused saying that
// the offending L_min is the default and how to fix it.
void settle_default_lmin(QrlParameters& lattice, bool lmin_given, double smallest_acut,
                         bool angle_springs);

// "integer <min>..<max>", the allowed range of an integer option as help and refusals state it.
std::string integer_range_text(long long min, long long max);

// Strict conversions; throw qrl::InvalidInput("<flag> = '<text>' ...: allowed is <allowed>").
double parse_real(const std::string& flag, const std::string& text, const std::string& allowed);
long long parse_integer(const std::string& flag, const std::string& text, const std::string& allowed);

// The parts of an option's list text between the separators, empty ones kept (a trailing
// separator gives a last empty part, "" gives none), so that each part is parsed and refused on
// its own: "5,,10" -> "5", "", "10".
std::vector<std::string> split_list(const std::string& text, char separator);

}  // namespace qrl::internal
