#pragma once
// Where the records of a network read from a file are, so that a problem found after parsing (by
// validate(), or by a solver's stress-free check) can name the file line of the offending
// particle, bond or angle spring, as the reader's own refusals do.
#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "qrl/error.hpp"
#include "qrl/network.hpp"

namespace qrl::internal {

// A refusal about one item of a network: what() names it ("bond 17: ..."); `item` ("particle",
// "bond" or "angle") and `index` say which one it is.
class NetworkItemError : public InvalidInput {
 public:
  NetworkItemError(const char* item, std::size_t index, const std::string& message)
      : InvalidInput(message), item(item), index(index) {}
  const char* item;
  std::size_t index;
};

// The file lines of a network's records. Records are mostly on consecutive lines, so each
// section keeps only its runs of records on consecutive lines (a few words per section, not one
// per record).
struct NetworkLines {
  struct Run {
    std::size_t first = 0;  // the run's first record
    long long line = 0;     // and its line
    std::size_t count = 0;
  };
  std::vector<Run> particles, bonds, angles;

  // The line of record `index` of `item` ("particle", "bond", "angle"); 0 if unknown.
  long long line_of(const char* item, std::size_t index) const;
  // Notes that the next record of a section (runs) is on `line`.
  static void record(std::vector<Run>& runs, long long line);
};

// qrl::read_network, also filling `lines`; a problem validate() finds names "<source>:<line>:".
Network read_network(std::istream& in, const std::string& source, NetworkLines& lines);
Network read_network_file(const std::string& path, NetworkLines& lines);

// "<source>:<line>: <what>" for an error about an item of a network read from `source` (just
// "<source>: <what>" when its line is unknown).
std::string located_message(const std::string& source, const NetworkLines& lines,
                            const NetworkItemError& error);

}  // namespace qrl::internal
