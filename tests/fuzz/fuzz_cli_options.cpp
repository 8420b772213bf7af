// libFuzzer target: qrl-stiffness's option parsing (CLI11 + qrl::internal::NumberOptions + the
// cross-option checks, tests/fuzz/cli_options_check.hpp) on arbitrary argument vectors, one
// argument per line of the input. Build with -DQRL_FUZZ=ON (clang); run e.g.
//   build-fuzz/tests/fuzz/fuzz_cli_options -max_total_time=60 -timeout=10 -dict=cli_options.dict corpus/
// with a copy of tests/fuzz/corpus/cli_options/ as corpus/. An input that fails goes into
// tests/fuzz/regressions/cli_options/, which the normal test suite replays.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "fuzz/cli_options_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    qrl_fuzz::check_cli_arguments(
        qrl_fuzz::arguments_from_bytes(reinterpret_cast<const char*>(data), size));
  } catch (const qrl_fuzz::Violation& v) {
    std::fprintf(stderr, "qrl fuzz: rule broken: %s\n", v.what());
    std::abort();
  }
  // Any other exception escapes: libFuzzer reports it as a crash.
  return 0;
}
