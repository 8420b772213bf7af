# Installation of qrl and its CMake / pkg-config package. Included at the end of the top-level
# CMakeLists.txt, so every target it names already exists.
#
#   cmake --install <build> --prefix <prefix>                          everything
#   cmake --install <build> --prefix <prefix> --component Development  headers, libraries, package
#   cmake --install <build> --prefix <prefix> --component Runtime      the command-line tools
#
# Installed:
#   include/qrl/*.hpp                          the public API
#   <libdir>/libqrl_<stage>.a                  one static library per stage
#   <libdir>/cmake/qrl/qrlConfig.cmake, qrlConfigVersion.cmake, qrlTargets*.cmake
#       find_package(qrl CONFIG) -> target qrl::qrl (links every stage and the dependencies)
#   <libdir>/pkgconfig/qrl.pc                  pkg-config --cflags --libs qrl
#   bin/qrl-*                                  the tools (Runtime)
#   share/doc/qrl/examples/                    the homogenization example and the package consumer
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(QRL_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/qrl" CACHE STRING
    "Where qrlConfig.cmake is installed, relative to the prefix")

# CHOLMOD: its absolute library paths from this machine must not end up in the exported package;
# qrlConfig.cmake finds the libraries again (find_library) and provides them as qrl::CHOLMOD.
if(TARGET qrl_cholmod)
  foreach(property INTERFACE_LINK_LIBRARIES INTERFACE_INCLUDE_DIRECTORIES)
    get_target_property(values qrl_cholmod ${property})
    if(values)
      set(build_only "")
      foreach(value IN LISTS values)
        list(APPEND build_only "$<BUILD_INTERFACE:${value}>")
      endforeach()
      if(property STREQUAL "INTERFACE_LINK_LIBRARIES")
        list(APPEND build_only "$<INSTALL_INTERFACE:qrl::CHOLMOD>")
      endif()
      set_property(TARGET qrl_cholmod PROPERTY ${property} "${build_only}")
    endif()
  endforeach()
endif()

# The stage libraries that exist (a stage without sources is skipped by qrl_stage), in link order.
# Not qrl_app: the tools' application layer (and CLI11, nlohmann_json with it) stays in the build.
set(qrl_install_targets "")
foreach(stage studies io stiffness elasticity mechanics export network geometry linalg parallel)
  if(TARGET qrl_${stage})
    list(APPEND qrl_install_targets qrl_${stage})
  endif()
endforeach()

# The PETSc module, where the library was built with it (loaded from here by installed programs).
if(TARGET qrl_petsc)
  install(TARGETS qrl_petsc LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/qrl COMPONENT Development)
  install(TARGETS qrl_petsc LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/qrl COMPONENT Runtime)
endif()

install(TARGETS ${qrl_install_targets} qrl_cholmod qrl
  EXPORT qrlTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/qrl
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT Development
  FILES_MATCHING PATTERN "*.hpp")
install(EXPORT qrlTargets
  NAMESPACE qrl::
  DESTINATION ${QRL_INSTALL_CMAKEDIR} COMPONENT Development)

# Hints for finding CHOLMOD again: the folders it was found in here (searched after the usual
# places, so a consumer's CMAKE_PREFIX_PATH or CHOLMOD_ROOT wins).
set(QRL_CHOLMOD_HINTS "")
foreach(library ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
  get_filename_component(folder "${library}" DIRECTORY)
  list(APPEND QRL_CHOLMOD_HINTS "${folder}")
endforeach()
list(REMOVE_DUPLICATES QRL_CHOLMOD_HINTS)

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/qrlConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/qrlConfig.cmake
  INSTALL_DESTINATION ${QRL_INSTALL_CMAKEDIR})
# 0.x: a minor version may break the API, so only the same major.minor is compatible.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/qrlConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/qrlConfig.cmake ${PROJECT_BINARY_DIR}/cmake/qrlConfigVersion.cmake
  DESTINATION ${QRL_INSTALL_CMAKEDIR} COMPONENT Development)

# pkg-config. The libraries are static, so Libs carries every dependency (not Libs.private): a
# plain `pkg-config --libs qrl` links. The prefix is relative to the .pc file (relocatable).
set(QRL_PKGCONFIG_DIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
file(RELATIVE_PATH QRL_PC_TO_PREFIX "/prefix/${QRL_PKGCONFIG_DIR}" "/prefix")
string(REGEX REPLACE "/$" "" QRL_PC_TO_PREFIX "${QRL_PC_TO_PREFIX}")
set(QRL_PC_LIBS "")
foreach(target ${qrl_install_targets})
  string(APPEND QRL_PC_LIBS " -l${target}")
endforeach()
# Dependencies without a .pc file on Debian 12: Ceres, CHOLMOD; plus OpenMP and threads.
function(qrl_pc_library out library_file name)
  get_filename_component(folder "${library_file}" DIRECTORY)
  set(flags "")
  if(folder AND NOT folder IN_LIST CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES)
    set(flags "-L${folder} ")
  endif()
  set(${out} "${${out}} ${flags}-l${name}" PARENT_SCOPE)
endfunction()
if(TARGET Ceres::ceres)
  get_target_property(ceres_location Ceres::ceres IMPORTED_LOCATION_RELEASE)
  if(NOT ceres_location)
    get_target_property(ceres_location Ceres::ceres LOCATION)
  endif()
  qrl_pc_library(QRL_PC_LIBS "${ceres_location}" ceres)
endif()
qrl_pc_library(QRL_PC_LIBS "${CHOLMOD_LIBRARY}" cholmod)
qrl_pc_library(QRL_PC_LIBS "${SUITESPARSECONFIG_LIBRARY}" suitesparseconfig)
string(APPEND QRL_PC_LIBS " ${OpenMP_CXX_FLAGS}")
if(CMAKE_USE_PTHREADS_INIT)
  string(APPEND QRL_PC_LIBS " -pthread")
endif()
string(STRIP "${QRL_PC_LIBS}" QRL_PC_LIBS)
# MPI (issue 17) has a .pc file on Debian (mpi-cxx: the alternative of the MPI installed):
# required, where qrl was built with it. (PETSc is in the module, not linked.)
set(QRL_PC_REQUIRES "eigen3 fmt")
if(QRL_WITH_MPI)
  string(APPEND QRL_PC_REQUIRES " mpi-cxx")
endif()
foreach(library ${CMAKE_DL_LIBS})  # dlopen of the PETSc module
  string(APPEND QRL_PC_LIBS " -l${library}")
endforeach()
configure_file(${CMAKE_CURRENT_LIST_DIR}/qrl.pc.in ${PROJECT_BINARY_DIR}/cmake/qrl.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/cmake/qrl.pc DESTINATION ${QRL_PKGCONFIG_DIR} COMPONENT Development)

# The command-line tools (tools/<name>.cpp -> <name with dashes>, as in CMakeLists.txt).
file(GLOB qrl_tool_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
foreach(src ${qrl_tool_sources})
  get_filename_component(base ${src} NAME_WE)
  string(REPLACE "_" "-" exe ${base})
  if(TARGET ${exe})
    install(TARGETS ${exe} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
  endif()
endforeach()

# Examples: built here against the in-tree qrl::qrl, installed as sources (with the package
# consumer of tests/package) for users to copy.
option(QRL_BUILD_EXAMPLES "Build the example programs in examples/" ON)
if(QRL_BUILD_EXAMPLES AND EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/examples ${PROJECT_BINARY_DIR}/examples)
endif()
install(FILES ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt ${PROJECT_SOURCE_DIR}/examples/homogenization_example.cpp
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/homogenization COMPONENT Development OPTIONAL)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tests/package/
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples/package_consumer COMPONENT Development
  FILES_MATCHING PATTERN "CMakeLists.txt" PATTERN "*.cpp" PATTERN "*.hpp")
