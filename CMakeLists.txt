cmake_minimum_required(VERSION 3.18)
project(morpheus-sim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MORPHEUS_BUILD_TESTS "Build the test suite" ON)
option(MORPHEUS_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(MORPHEUS_BUILD_PYTHON "Build the Python module morpheus_sim (lib/python, pybind11)" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode arkode nvecserial)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(assimp REQUIRED)
find_package(fcl REQUIRED)

set(MORPHEUS_WARNINGS -Wall -Wextra -Wpedantic)

add_subdirectory(lib)
if(MORPHEUS_BUILD_PYTHON)
  set_target_properties(morpheus PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the module
  add_subdirectory(lib/python)  # build/python/morpheus_sim*.so (docs/python.md)
endif()
add_subdirectory(app)
add_subdirectory(tools/examples)  # custom controllers through the stepping API (docs/python.md)

if(MORPHEUS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MORPHEUS_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)  # build/tests/bench/morpheus_bench (Google Benchmark; not run by ctest)
endif()
