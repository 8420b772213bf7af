// libFuzzer target: the qrl-network v1 reader (qrl::read_network) on arbitrary bytes, with the
// rules of tests/fuzz/network_reader_check.hpp. Build with -DQRL_FUZZ=ON (clang); run e.g.
//   build-fuzz/tests/fuzz/fuzz_network_reader -max_total_time=60 -timeout=10 corpus/
// with a copy of tests/fuzz/corpus/network_reader/ as corpus/. An input that fails goes into
// tests/fuzz/regressions/network_reader/, which the normal test suite replays.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "fuzz/network_reader_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    qrl_fuzz::check_network_input(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const qrl_fuzz::Violation& v) {
    std::fprintf(stderr, "qrl fuzz: rule broken: %s\n", v.what());
    std::abort();
  }
  // Any other exception escapes: libFuzzer reports it as a crash (only InvalidInput is allowed).
  return 0;
}
