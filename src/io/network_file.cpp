#include "io/network_file.hpp"

#include "mechanics/linear_response.hpp"
#include "mechanics/spring_system.hpp"
#include "network/network_source.hpp"

namespace qrl::internal {

Network read_network_to_solve(const std::string& path) {
  NetworkLines lines;
  Network network = read_network_file(path, lines);
  // The solvers check this too, but when they do, the file and its lines are gone.
  try {
    // In the units the solvers use (powers of two: exact), so that a network at 1e±160 is judged
    // as the solvers will judge it.
    SpringSystem system = make_spring_system(network);
    rescale(system, natural_units(system));
    require_stress_free(system);
  } catch (const NetworkItemError& error) {
    throw InvalidInput(located_message(path, lines, error));
  }
  return network;
}

}  // namespace qrl::internal
