# The example programs. Built inside qrl's own build (added by cmake/install.cmake, against the
# in-tree qrl::qrl), or on their own against an installed qrl:
#   cmake -S <this folder> -B build -DCMAKE_PREFIX_PATH=<qrl prefix> && cmake --build build
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  cmake_minimum_required(VERSION 3.25)
  project(qrl_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(qrl CONFIG REQUIRED)
endif()

add_executable(homogenization-example homogenization_example.cpp)
target_link_libraries(homogenization-example PRIVATE qrl::qrl)
