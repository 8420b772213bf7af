# libFuzzer targets (configure with -DQRL_FUZZ=ON, clang; .ci/run adds
# -DQRL_SANITIZE=address,undefined). The top-level CMakeLists.txt compiles everything with
# -fsanitize=fuzzer-no-link for coverage feedback; these executables link libFuzzer's main.
#   fuzz_network_reader  qrl::read_network (the qrl-network v1 reader) on arbitrary bytes
#   fuzz_cli_options     qrl-stiffness's option parsing on arbitrary argument vectors
# Seed corpora: corpus/<target without fuzz_>/; inputs that once failed: regressions/<...>/ (both
# replayed by the normal test suite: tests/network/network_io_corpus_test.cpp,
# tests/app/cli_options_corpus_test.cpp).
foreach(target fuzz_network_reader fuzz_cli_options)
  add_executable(${target} ${target}.cpp)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_network_reader PRIVATE qrl_network)
# Only the parsing layer of src/app: qrl-stiffness's option table (stiffness_options.cpp and the
# shared option_groups.cpp), cli_numbers.cpp, the output-name checks (output_paths.cpp, with the atomic writer, child-process
# and plot-folder pieces its signal handler calls, and the rank query by which only rank 0 writes:
# parallel/ranks.cpp, here without MPI, as .ci/run builds it) and validate() of the lattice
# (qrl_geometry), not all of qrl_app with the solvers behind it.
target_sources(fuzz_cli_options PRIVATE
  ${PROJECT_SOURCE_DIR}/src/app/stiffness_options.cpp ${PROJECT_SOURCE_DIR}/src/app/option_groups.cpp
  ${PROJECT_SOURCE_DIR}/src/app/cli_numbers.cpp ${PROJECT_SOURCE_DIR}/src/app/output_paths.cpp
  ${PROJECT_SOURCE_DIR}/src/app/atomic_file.cpp ${PROJECT_SOURCE_DIR}/src/app/child_process.cpp
  ${PROJECT_SOURCE_DIR}/src/app/gnuplot.cpp ${PROJECT_SOURCE_DIR}/src/parallel/ranks.cpp)
target_link_libraries(fuzz_cli_options PRIVATE qrl_geometry CLI11::CLI11)
add_custom_target(fuzz DEPENDS fuzz_network_reader fuzz_cli_options)
