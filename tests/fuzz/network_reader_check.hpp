#pragma once
// What the network reader must do with any bytes (tests/fuzz/fuzz_network_reader.cpp runs it
// under libFuzzer; tests/network/network_io_corpus_test.cpp replays the seed corpus and every
// input that ever failed, tests/fuzz/regressions/network_reader/, in the normal test suite):
//   - refuse with qrl::InvalidInput whose message starts with "<source>:" and quotes the file's
//     bytes escaped (no byte outside printable ASCII but '\n') — never another exception, a
//     crash, a hang or a sanitizer report;
//   - or accept, and then the network passes qrl::validate, write_network writes it, and reading
//     that text back gives the same text again (the writer's output is always readable and the
//     round trip is exact).
// A broken rule throws qrl_fuzz::Violation.
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "fuzz/violation.hpp"
#include "qrl/error.hpp"
#include "qrl/network.hpp"
#include "qrl/network_io.hpp"

namespace qrl_fuzz {

inline void check_network_input(std::string_view bytes) {
  const std::string source = "fuzz.qrl";
  qrl::Network network;
  try {
    std::istringstream in{std::string(bytes)};
    network = qrl::read_network(in, source);
  } catch (const qrl::InvalidInput& e) {
    const std::string message = e.what();
    if (message.rfind(source + ":", 0) != 0)
      throw Violation("a refusal that does not start with the source: " + message);
    if (message.size() <= source.size() + 2) throw Violation("an empty refusal: " + message);
    for (const char c : message)
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e)
        throw Violation("a refusal with a raw byte " + std::to_string(static_cast<unsigned char>(c)));
    return;
  }
  try {
    qrl::validate(network);
  } catch (const qrl::InvalidInput& e) {
    throw Violation(std::string("accepted a network that validate() refuses: ") + e.what());
  }
  std::ostringstream first;
  qrl::write_network(first, network);
  qrl::Network again;
  try {
    std::istringstream in(first.str());
    again = qrl::read_network(in, "written");
  } catch (const qrl::InvalidInput& e) {
    throw Violation(std::string("refused what write_network wrote: ") + e.what() + "\n" + first.str());
  }
  std::ostringstream second;
  qrl::write_network(second, again);
  if (second.str() != first.str()) throw Violation("the round trip changed the network:\n" + first.str());
  if (again.particle_count() != network.particle_count() ||
      again.bonds().size() != network.bonds().size() ||
      again.angles().size() != network.angles().size())
    throw Violation("the round trip changed the counts");
}

}  // namespace qrl_fuzz
