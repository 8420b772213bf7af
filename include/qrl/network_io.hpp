#pragma once
// The `qrl-network v1` text format (conventions §5):
//   # qrl-network v1
//   box Lx Ly Lz
//   particles N      then N lines  x y z
//   bonds M          then M lines  i j r0 k
//   angles K         then K lines  i j k theta0 kphi     (vertex i, radians)
// Whitespace separated, 0-based indices, '#' starts a comment line.
#include <iosfwd>
#include <string>

#include "qrl/network.hpp"

namespace qrl {

// Reads a network; throws qrl::InvalidInput with "<source>:<line>: <what was expected>" on any
// malformed input. The result has passed qrl::validate.
Network read_network(std::istream& in, const std::string& source = "<stream>");
Network read_network_file(const std::string& path);

// Writes the network exactly in the v1 format, with round-trip precision (%.17g).
void write_network(std::ostream& out, const Network& network);

}  // namespace qrl
