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
    require_stress_free(make_spring_system(network));
  } catch (const NetworkItemError& error) {
    throw InvalidInput(located_message(path, lines, error));
  }
  return network;
}

}  // namespace qrl::internal
