cmake_minimum_required(VERSION 3.25)
project(qrl VERSION 0.1.0 LANGUAGES CXX)

# qrl: effective elastic stiffness of quasi-random lattices and periodic spring networks.
# The library is built as one static library per layer, with one direction of flow (geometry ->
# network -> mechanics -> stiffness -> studies -> io; linalg, the matrices and solvers, parallel,
# the MPI ranks, and elasticity, the moduli of a C, beside them: each needs only common), and
# exported as the single target qrl::qrl.
# The command-line tools add an application layer on top (src/app, qrl_app: option parsing,
# output-file checks, main(), plots, reports), which is neither installed nor part of qrl::qrl, so
# that the installed library does not depend on CLI11.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(QRL_BUILD_TESTS "Build the GoogleTest suite" ON)
# The Python module `qrl` (python/): built when pybind11 and the Python headers are found, else
# skipped with a message. Also skipped in the sanitizer and fuzz builds: a module instrumented with
# -fsanitize cannot be loaded by an uninstrumented python3 unless the runtime is preloaded.
option(QRL_BUILD_PYTHON "Build the Python module qrl (python/, needs pybind11)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

# Hardening builds (.ci/run). QRL_SANITIZE=address,undefined (or ON for that) builds everything with
# those sanitizers; UBSan findings abort instead of printing and going on. QRL_FUZZ=ON (clang only)
# instruments everything for libFuzzer's coverage feedback and adds the targets in tests/fuzz (build
# them with `--target fuzz`; with QRL_SANITIZE set, as .ci/run does, they also check memory and UB).
set(QRL_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (empty: none)")
option(QRL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(QRL_SANITIZE)
  if(QRL_SANITIZE STREQUAL "ON")
    set(QRL_SANITIZE address,undefined CACHE STRING "Sanitizers for every target" FORCE)
  endif()
  add_compile_options(-fsanitize=${QRL_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${QRL_SANITIZE})
endif()
if(QRL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "QRL_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Ceres REQUIRED)

# Beyond one machine (issue 17), both optional and found when installed (tools/setup.sh installs
# them): MPI spreads a study's independent solves over ranks (parallel/ranks, studies/indexed_runs);
# PETSc solves one lattice across ranks (--solver petsc, the module qrl_petsc below). Without
# them every tool works on one process as before, and --solver petsc is refused with a message.
option(QRL_MPI "Use MPI when it is found" ON)
option(QRL_PETSC "Use PETSc when it is found (needs MPI)" ON)
set(QRL_WITH_MPI OFF)
set(QRL_WITH_PETSC OFF)
if(QRL_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    set(QRL_WITH_MPI ON)
  endif()
endif()
if(QRL_WITH_MPI AND QRL_PETSC)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(PETSC QUIET IMPORTED_TARGET GLOBAL petsc)
    if(PETSC_FOUND)
      set(QRL_WITH_PETSC ON)
    endif()
  endif()
endif()
message(STATUS "qrl: MPI ${QRL_WITH_MPI}, PETSc ${QRL_WITH_PETSC}")

# CHOLMOD has no CMake package on Debian 12: find it directly.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(qrl_cholmod INTERFACE)
target_include_directories(qrl_cholmod INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(qrl_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

# One static library per stage; sources are globbed so a new unit is a new file, nothing more.
function(qrl_stage name)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)
    message(WARNING "stage ${name} has no sources yet")
    return()
  endif()
  add_library(qrl_${name} STATIC ${sources})
  target_include_directories(qrl_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(qrl_${name} PUBLIC Eigen3::Eigen ${ARGN})
endfunction()

qrl_stage(geometry)
qrl_stage(network qrl_geometry)
if(TARGET qrl_network)
  target_link_libraries(qrl_network PRIVATE OpenMP::OpenMP_CXX)
endif()
# The exporters (LAMMPS, extended XYZ, VTK) need the network alone.
qrl_stage(export qrl_network fmt::fmt)
# linalg (the block Hessian, block CG, preconditioners, CHOLMOD) depends on common alone, so
# mechanics assembles straight into its block matrix; so does parallel (the MPI ranks of a run).
qrl_stage(linalg)
if(TARGET qrl_linalg)
  target_link_libraries(qrl_linalg PRIVATE qrl_cholmod OpenMP::OpenMP_CXX)
endif()
qrl_stage(parallel)
if(TARGET qrl_parallel AND QRL_WITH_MPI)
  target_link_libraries(qrl_parallel PRIVATE MPI::MPI_CXX)
  target_compile_definitions(qrl_parallel PRIVATE QRL_HAVE_MPI)
endif()
qrl_stage(mechanics qrl_network qrl_linalg)
if(TARGET qrl_mechanics)
  target_link_libraries(qrl_mechanics PRIVATE OpenMP::OpenMP_CXX)
endif()
qrl_stage(elasticity)
qrl_stage(stiffness qrl_mechanics qrl_linalg qrl_parallel qrl_elasticity Threads::Threads)
if(TARGET qrl_stiffness)
  target_link_libraries(qrl_stiffness PRIVATE qrl_cholmod Ceres::ceres OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
endif()
# The PETSc solver is a module of its own (qrl_petsc.so), loaded by qrl_stiffness with dlopen on the
# first --solver petsc: linked into the library, PETSc's ~100 shared libraries cost every start of
# every tool ~80 ms and 25 MB, and the dynamic loader alone then needs more than 128 MiB of address
# space. The module carries its own copy of the stage libraries it uses (their symbols hidden in
# it, --exclude-libs), and exports only its two entry points.
if(QRL_WITH_PETSC AND TARGET qrl_stiffness)
  add_library(qrl_petsc MODULE ${PROJECT_SOURCE_DIR}/src/stiffness/petsc_module/petsc_stiffness.cpp)
  set_target_properties(qrl_petsc PROPERTIES PREFIX "")
  target_include_directories(qrl_petsc PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(qrl_petsc PRIVATE qrl_stiffness PkgConfig::PETSC MPI::MPI_CXX OpenMP::OpenMP_CXX)
  target_link_options(qrl_petsc PRIVATE -Wl,--exclude-libs,ALL)
  include(GNUInstallDirs)
  target_compile_definitions(qrl_stiffness PRIVATE
    QRL_PETSC_MODULE="$<TARGET_FILE:qrl_petsc>"
    QRL_PETSC_MODULE_INSTALLED="${CMAKE_INSTALL_FULL_LIBDIR}/qrl/qrl_petsc.so")
endif()
qrl_stage(studies qrl_stiffness fmt::fmt Threads::Threads)
if(TARGET qrl_studies)
  target_link_libraries(qrl_studies PRIVATE qrl_cholmod OpenMP::OpenMP_CXX ${CMAKE_DL_LIBS})
endif()
# io: the network file of a run (read and checked) and the fracture outputs; the study tables
# live beside their studies.
qrl_stage(io qrl_stiffness qrl_export fmt::fmt)

add_library(qrl INTERFACE)
target_link_libraries(qrl INTERFACE qrl_geometry qrl_network qrl_export qrl_mechanics qrl_linalg qrl_parallel qrl_elasticity qrl_stiffness qrl_studies qrl_io)
add_library(qrl::qrl ALIAS qrl)

# The application layer of the tools (and of the tests and fuzz targets that check it).
qrl_stage(app qrl::qrl CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)

# Command-line tools: tools/<name>.cpp -> executable <name> (underscores become dashes); a tool's
# own report code (its tables, plots, JSON) lives beside it in tools/<name>/, built as the library
# qrl_tool_<name> that its tests link too (tests/tools/<name>/).
file(GLOB tool_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
foreach(src ${tool_sources})
  get_filename_component(base ${src} NAME_WE)
  string(REPLACE "_" "-" exe ${base})
  add_executable(${exe} ${src})
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tools)
  file(GLOB own_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/${base}/*.cpp)
  if(own_sources)
    add_library(qrl_tool_${base} STATIC ${own_sources})
    target_include_directories(qrl_tool_${base} PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tools)
    target_link_libraries(qrl_tool_${base} PUBLIC qrl_app)
    target_link_libraries(${exe} PRIVATE qrl_tool_${base})
  endif()
  target_link_libraries(${exe} PRIVATE qrl_app)
  if(TARGET qrl_petsc)
    add_dependencies(${exe} qrl_petsc)  # loaded at run time by --solver petsc
  endif()
endforeach()

if(QRL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QRL_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(QRL_BUILD_PYTHON)
  if(QRL_SANITIZE OR QRL_FUZZ)
    message(STATUS "qrl Python module: skipped in the sanitizer / fuzz build (QRL_SANITIZE, QRL_FUZZ)")
  else()
    add_subdirectory(python)
  endif()
endif()

# Installation and the exported CMake / pkg-config package.
include(cmake/install.cmake OPTIONAL)
