# The Python module `qrl`: the package python/qrl (pure Python) around the compiled extension
# qrl._qrl (qrl_module.cpp, pybind11). Both land in <build>/python/qrl, so that
#   PYTHONPATH=<build>/python python3 -c "import qrl"
# works without installing. Every missing piece (Python headers, pybind11) turns the module off
# with a message instead of failing the configuration: the library and tools do not need it.
#
# The interpreter is CMake's FindPython3 choice; pass -DPython3_EXECUTABLE=... to pick another
# (tools/setup.sh passes Debian's /usr/bin/python3, which sees python3-numpy; a pyenv python3 first
# on PATH would not). The module is built for that interpreter's ABI.
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
  message(STATUS "qrl Python module: off (no Python 3 interpreter with its headers; install python3-dev)")
  return()
endif()
# Python3_FOUND makes pybind11 use FindPython3's result (pybind11NewTools) instead of its own search.
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "qrl Python module: off (pybind11 not found; install pybind11-dev)")
  return()
endif()
message(STATUS "qrl Python module: on, for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")

set(QRL_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/qrl)
pybind11_add_module(qrl_python MODULE qrl_module.cpp arrays.cpp network_bindings.cpp
                    stiffness_bindings.cpp cross_check_bindings.cpp study_bindings.cpp
                    fracture_bindings.cpp memory_bindings.cpp)
set_target_properties(qrl_python PROPERTIES
  OUTPUT_NAME _qrl
  LIBRARY_OUTPUT_DIRECTORY ${QRL_PYTHON_PACKAGE_DIR})
target_link_libraries(qrl_python PRIVATE qrl::qrl)
# The package's Python files, copied next to the extension whenever they change.
file(GLOB qrl_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/qrl/*.py)
set(qrl_python_copies "")
foreach(src ${qrl_python_sources})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${QRL_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy ${src} ${QRL_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${src} VERBATIM)
  list(APPEND qrl_python_copies ${QRL_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(qrl_python_files ALL DEPENDS ${qrl_python_copies})
add_dependencies(qrl_python qrl_python_files)

# Installed below CMAKE_INSTALL_PREFIX where that interpreter looks for packages of this prefix:
# its sysconfig platlib, relative to the prefix. Debian's default scheme (posix_local) puts its
# own "local/" in front, which the prefix /usr/local already says: Debian's python3 then finds the
# package in /usr/local/lib/python3.X/dist-packages without PYTHONPATH.
execute_process(COMMAND ${Python3_EXECUTABLE} -c
  "import os, sysconfig; s = sysconfig.get_default_scheme() if hasattr(sysconfig, 'get_default_scheme') else ''; p = sysconfig.get_path('platlib', vars={'base': '/P', 'platbase': '/P'}); print(os.path.relpath(p, '/P/local' if s == 'posix_local' else '/P'))"
  OUTPUT_VARIABLE qrl_python_site_relative OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE qrl_python_site_rc)
if(NOT qrl_python_site_rc EQUAL 0 OR qrl_python_site_relative STREQUAL "" OR qrl_python_site_relative MATCHES "^\\.\\.")
  set(qrl_python_site_relative lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(QRL_PYTHON_INSTALL_DIR ${qrl_python_site_relative} CACHE STRING
    "Where the Python package qrl is installed (relative: below CMAKE_INSTALL_PREFIX)")
install(TARGETS qrl_python LIBRARY DESTINATION ${QRL_PYTHON_INSTALL_DIR}/qrl COMPONENT Python)
install(FILES ${qrl_python_sources} DESTINATION ${QRL_PYTHON_INSTALL_DIR}/qrl COMPONENT Python)

# tests/python: pytest, run by the same interpreter, registered only where it has numpy and
# pytest (the module itself needs numpy at import time, not at build time).
if(QRL_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest"
                  RESULT_VARIABLE qrl_python_test_deps OUTPUT_QUIET ERROR_QUIET)
  if(qrl_python_test_deps EQUAL 0)
    # One ctest per file (python_basic, python_studies, ...), so that ctest -j runs them side by side.
    foreach(part basic studies ase threads)
      add_test(NAME python_${part}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                       ${PROJECT_SOURCE_DIR}/tests/python/test_${part}.py)
      set_tests_properties(python_${part} PROPERTIES LABELS fast
        ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;QRL_BINARY_DIR=${PROJECT_BINARY_DIR}")
    endforeach()
  else()
    message(STATUS "qrl Python module: tests/python not registered (${Python3_EXECUTABLE} lacks numpy or pytest)")
  endif()
endif()
