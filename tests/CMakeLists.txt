add_executable(morpheus_tests
  test_yaml_reader.cpp
  test_dynamics.cpp
  test_actuators.cpp
  test_integration.cpp
  test_cli.cpp
  test_allocation.cpp
  test_control.cpp
  test_inverted.cpp
  test_nvector_ops.cpp
  test_actuator_flow.cpp
  test_output.cpp
  test_camera.cpp
  test_world_cli.cpp
  test_world.cpp
  test_contact.cpp
  test_trajectory.cpp
  test_trajectory_cli.cpp
  test_flights.cpp
  test_wind.cpp
)
target_compile_options(morpheus_tests PRIVATE ${MORPHEUS_WARNINGS})
target_link_libraries(morpheus_tests PRIVATE morpheus GTest::gtest_main yaml-cpp fcl)
target_compile_definitions(morpheus_tests PRIVATE
  MORPHEUS_SIM_EXE="$<TARGET_FILE:morpheus-sim>"
  MORPHEUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(morpheus_tests morpheus-sim)
include(GoogleTest)
gtest_discover_tests(morpheus_tests DISCOVERY_TIMEOUT 60)

# Heap-allocation check of the per-tick path (interposes malloc; not with sanitizers, which do too).
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  # Each executable links alloc_counter.cpp (malloc/calloc/realloc interposed and counted).
  function(morpheus_noalloc_test name)
    add_executable(${name} ${ARGN} alloc_counter.cpp)
    target_compile_options(${name} PRIVATE ${MORPHEUS_WARNINGS})
    target_link_libraries(${name} PRIVATE morpheus GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE MORPHEUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endfunction()
  morpheus_noalloc_test(morpheus_noalloc_tests test_no_alloc.cpp)
  morpheus_noalloc_test(morpheus_world_noalloc_tests test_world_noalloc.cpp)
  # Contact ticks: tests/test_contact.cpp with its allocation checks compiled in.
  morpheus_noalloc_test(morpheus_contact_noalloc_tests test_contact.cpp)
  target_compile_definitions(morpheus_contact_noalloc_tests PRIVATE MORPHEUS_COUNT_ALLOCATIONS)
  morpheus_noalloc_test(morpheus_traj_noalloc_tests test_trajectory_noalloc.cpp)
endif()

# The library's folders are layers: no include reaches up (tests/check_layers.py).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME LibraryLayers COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py)

# tools/plot on every shipped scenario (Debian's python3 with python3-numpy and -matplotlib: the
# python3 first on PATH may be another installation without them).
find_program(MORPHEUS_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME PlotFigures COMMAND ${MORPHEUS_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot.py
  $<TARGET_FILE:morpheus-sim> ${PROJECT_SOURCE_DIR})

# The committed meshes are exactly what tools/make_meshes.py makes (byte for byte), and each is
# closed (or open only at its documented ends), consistently oriented and to size (docs/meshes.md).
add_test(NAME MeshesReproducible
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/make_meshes.py --check)
