find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<stage>/<unit>_test.cpp is its own executable, linked to its stage's library (so a
# unit can be built and tested while other stages are in progress); tests/slow/ link everything.
# Tests under tests/slow/ carry the label "slow" (excluded by the README's default command with
# `-LE slow`); all others carry "fast".
file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${test_sources})
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(stage ${dir} NAME)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  if(TARGET qrl_${stage})
    target_link_libraries(${name} PRIVATE qrl_${stage} GTest::gtest_main)
  elseif(TARGET qrl_tool_${stage})  # tests/tools/<tool>/: the tool's own report code
    target_link_libraries(${name} PRIVATE qrl_tool_${stage} GTest::gtest_main)
  else()
    target_link_libraries(${name} PRIVATE qrl::qrl GTest::gtest_main)
  endif()
  target_compile_definitions(${name} PRIVATE
    QRL_SOURCE_DIR="${PROJECT_SOURCE_DIR}" QRL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # tests/cli/ run the built tools (QRL_BINARY_DIR "/qrl-stiffness", ...), and check their option
  # tables against the fuzzed copy (tests/fuzz/cli_options_check.hpp), which needs the app layer.
  if(stage STREQUAL "cli")
    target_link_libraries(${name} PRIVATE qrl_app)
    # (homogenization-example is defined later, by cmake/install.cmake; its test skips without it.)
    add_dependencies(${name} qrl-stiffness qrl-sweep qrl-convergence qrl-calibrate qrl-extreme qrl-bench
                     qrl-bench-lattice qrl-fracture qrl-strength)
  endif()
  if(stage STREQUAL "slow")
    set(label slow)
  else()
    set(label fast)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endforeach()

# The exporters' test checks the exported coefficients against the energies of mechanics (an
# oracle above the export layer).
if(TARGET export_test)
  target_link_libraries(export_test PRIVATE qrl_mechanics)
endif()
# linalg's block CG test sets the OpenMP thread count itself (one and two threads, the same bits).
if(TARGET block_cg_test)
  target_link_libraries(block_cg_test PRIVATE OpenMP::OpenMP_CXX)
endif()

# The independent network checker (tools/check_network.py) tests itself against hand-made lattices.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME check_network_selftest
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_network.py --self-test)
  set_tests_properties(check_network_selftest PROPERTIES LABELS fast)
  # The layers: no include upward, and docs/layers.gp (the README's picture) drawn from this tree.
  add_test(NAME layers_check
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/layers.py --check
                   --compare ${PROJECT_SOURCE_DIR}/docs/layers.gp)
  set_tests_properties(layers_check PROPERTIES LABELS fast)
  # No function over 80 lines in src, tools and python (the brief: a function reads as one step).
  add_test(NAME function_lengths_check
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/function_lengths.py --check --limit 80)
  set_tests_properties(function_lengths_check PROPERTIES LABELS fast)
endif()

# Issue 17: studies spread over MPI ranks give the serial outputs bit for bit (P = 1, 2, 3, ranks
# beyond the cores with --oversubscribe); ~20 s. mpirun refuses root unless told; CI runs as root.
if(QRL_WITH_MPI AND Python3_Interpreter_FOUND)
  add_test(NAME ranks_identical
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/studies/ranks_identical_test.py
                   ${PROJECT_BINARY_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(ranks_identical PROPERTIES LABELS "fast;mpi"
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()

# ---- The distributed solver (issue 17), only where qrl was built with PETSc ----
# Run on 1, 2 and 3 ranks (label mpi: `ctest -L mpi`). Its own main() starts MPI, so it is not one
# of the globbed *_test.cpp executables above. One OpenMP thread per rank: three ranks share two
# cores here. mpirun refuses to run as root without the two OMPI_ALLOW variables (containers).
if(TARGET qrl_petsc)
  add_executable(distributed_stiffness_mpi stiffness/distributed_stiffness_mpi.cpp)
  target_include_directories(distributed_stiffness_mpi PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(distributed_stiffness_mpi PRIVATE qrl_stiffness GTest::gtest)
  add_dependencies(distributed_stiffness_mpi qrl_petsc)
  foreach(ranks 1 2 3)
    add_test(NAME distributed_stiffness_mpi_${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                     $<TARGET_FILE:distributed_stiffness_mpi>)
    set_tests_properties(distributed_stiffness_mpi_${ranks} PROPERTIES
      LABELS "fast;mpi" TIMEOUT 300
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1")
  endforeach()
  # Issue 25: qrl-stiffness --solver petsc under valgrind's memcheck with the PETSC_OPTIONS that
  # used to corrupt the heap, on one and two ranks (~25 s of CPU, the runs at once). Not in the
  # sanitizer builds: valgrind cannot run a program built with AddressSanitizer. tools/setup.sh
  # installs valgrind.
  find_program(VALGRIND_EXECUTABLE valgrind)
  if(NOT QRL_SANITIZE AND VALGRIND_EXECUTABLE AND Python3_Interpreter_FOUND)
    add_test(NAME petsc_valgrind
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/stiffness/petsc_valgrind_test.py
                     ${PROJECT_BINARY_DIR} ${MPIEXEC_EXECUTABLE} ${VALGRIND_EXECUTABLE}
                     ${CMAKE_CURRENT_SOURCE_DIR}/sanitizers/petsc_valgrind.supp)
    set_tests_properties(petsc_valgrind PROPERTIES LABELS "fast;mpi" TIMEOUT 300)
  elseif(NOT QRL_SANITIZE)
    message(STATUS "qrl: valgrind not found, the test petsc_valgrind is skipped (tools/setup.sh installs it)")
  endif()
endif()
