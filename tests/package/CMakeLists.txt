# A program outside qrl that uses an installed qrl, as a user's project would:
#   cmake -S tests/package -B build-consumer -DCMAKE_PREFIX_PATH=<qrl install prefix>
#   cmake --build build-consumer && build-consumer/qrl-package-consumer
# (tests/io/package_install_test.cpp does exactly this against a fresh install of the build.)
cmake_minimum_required(VERSION 3.25)
project(qrl_package_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(qrl CONFIG REQUIRED)

add_executable(qrl-package-consumer main.cpp)
target_link_libraries(qrl-package-consumer PRIVATE qrl::qrl)
