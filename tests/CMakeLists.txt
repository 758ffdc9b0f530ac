# Test code is compiled at -O1 in the optimised build types: the library under test keeps the
# build's -O3, and -O1 costs the test sources a third less compile time.
set(MORPHEUS_TEST_OPTIONS ${MORPHEUS_WARNINGS} $<$<OR:$<CONFIG:Release>,$<CONFIG:RelWithDebInfo>>:-O1>)

add_executable(morpheus_tests
  test_yaml_reader.cpp
  test_dynamics.cpp
  test_actuators.cpp
  test_integration.cpp
  test_cli.cpp
  test_allocation.cpp
  test_envelope.cpp
  test_control.cpp
  test_inverted.cpp
  test_seam.cpp
  test_nvector_ops.cpp
  test_actuator_flow.cpp
  test_output.cpp
  test_camera.cpp
  test_world_cli.cpp
  test_world.cpp
  test_world_composition.cpp
  test_world_property.cpp
  test_contact.cpp
  test_trajectory.cpp
  test_surface_field.cpp
  test_trajectory_cli.cpp
  test_flights.cpp
  test_batch.cpp
  test_batch_cli.cpp
  test_mesh_load.cpp
  test_batch_harden.cpp
  test_faults.cpp
  test_wind.cpp
  test_docs.cpp
  test_input_mistakes.cpp
)
target_compile_options(morpheus_tests PRIVATE ${MORPHEUS_TEST_OPTIONS})
# Unity batches like the library's (MORPHEUS_UNITY_BUILD): each file's names are in a namespace of
# its own (namespace test_NAME), so that eight files share one parse of gtest, Eigen and the
# library's headers.
if(MORPHEUS_UNITY_BUILD)
  set_target_properties(morpheus_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  # As for the library: a TEST_F's fixture in a file's anonymous namespace is not in the main file.
  target_compile_options(morpheus_tests PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
endif()
target_link_libraries(morpheus_tests PRIVATE morpheus GTest::gtest_main yaml-cpp fcl)
target_compile_definitions(morpheus_tests PRIVATE
  MORPHEUS_SIM_EXE="$<TARGET_FILE:morpheus-sim>"
  MORPHEUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(morpheus_tests morpheus-sim)
include(GoogleTest)
gtest_discover_tests(morpheus_tests DISCOVERY_TIMEOUT 60)

# The sensors (docs/sensors.md), in their own executable: the statistics tests run a few seconds.
add_executable(morpheus_sensor_tests test_sensors.cpp)
target_compile_options(morpheus_sensor_tests PRIVATE ${MORPHEUS_TEST_OPTIONS})
target_link_libraries(morpheus_sensor_tests PRIVATE morpheus GTest::gtest_main)
target_compile_definitions(morpheus_sensor_tests PRIVATE
  MORPHEUS_SIM_EXE="$<TARGET_FILE:morpheus-sim>"
  MORPHEUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(morpheus_sensor_tests morpheus-sim)
gtest_discover_tests(morpheus_sensor_tests DISCOVERY_TIMEOUT 60)

# Heap-allocation check of the per-tick path (interposes malloc; not with sanitizers, which do too).
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  # Each executable links alloc_counter.cpp (malloc/calloc/realloc interposed and counted).
  function(morpheus_noalloc_test name)
    add_executable(${name} ${ARGN} alloc_counter.cpp)
    target_compile_options(${name} PRIVATE ${MORPHEUS_TEST_OPTIONS})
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
  morpheus_noalloc_test(morpheus_px4_noalloc_tests test_px4_noalloc.cpp)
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

# Bring your own controller (docs/python.md): the C++ example holds the hover with its own PD law,
# as a wrench through our allocator (from 0.5 m off and rolled 0.3 rad) and as rotor speeds (from
# 0.3 m below the setpoint): each must end within 1 cm of it.
add_test(NAME ExamplePdHoverWrench COMMAND pd_hover ${PROJECT_SOURCE_DIR}/scenarios/hover.yaml "" wrench
         "initial_state.position=[0.3,-0.3,0.7]" "initial_state.rpy=[0.3,0,0]")
add_test(NAME ExamplePdHoverActuators COMMAND pd_hover ${PROJECT_SOURCE_DIR}/scenarios/hover.yaml "" actuators
         "initial_state.position=[0,0,0.7]")
# An estimator in the loop (docs/sensors.md): the helix flown on an IMU + motion-capture estimate
# stays within the derived bound of the true-state flight, and the estimate within its own bound.
add_test(NAME ExampleEstimatorLoop COMMAND estimator_loop ${PROJECT_SOURCE_DIR}/tools/examples/estimator_helix.yaml)

# The Python module (lib/python; tests/python/test_*.py with Debian's pytest).
if(MORPHEUS_BUILD_PYTHON)
  add_test(NAME PythonModule
           COMMAND ${MORPHEUS_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(PythonModule PROPERTIES LABELS "python"
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MORPHEUS_SIM=$<TARGET_FILE:morpheus-sim>;MORPHEUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # The README's sweep example, small: 4 runs of 1 s, the figure into the build tree.
  add_test(NAME ExampleSweepGain
           COMMAND ${MORPHEUS_SYSTEM_PYTHON} ${PROJECT_SOURCE_DIR}/tools/examples/sweep_gain.py --runs 4 --duration 1
                   --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_gain_example.png)
  set_tests_properties(ExampleSweepGain PROPERTIES LABELS "python" ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python")
endif()
# Batches (docs/batch.md): the JUnit report is valid against tests/junit.xsd (xmllint), and every
# shipped scenario, run as one batch with two jobs, matches the committed baseline
# (tests/baseline/scenarios.json; regenerate it as docs/batch.md "Baselines" says). Both start
# several processes: label cluster.
add_test(NAME BatchJunitSchema COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/junit_schema.sh $<TARGET_FILE:morpheus-sim> ${PROJECT_SOURCE_DIR})
add_test(NAME BatchScenariosBaseline
         COMMAND $<TARGET_FILE:morpheus-sim> batch ${PROJECT_SOURCE_DIR}/scenarios --jobs 2 --quiet
                 --baseline ${PROJECT_SOURCE_DIR}/tests/baseline/scenarios.json --out ${CMAKE_CURRENT_BINARY_DIR}/batch_scenarios)
set_tests_properties(BatchJunitSchema BatchScenariosBaseline PROPERTIES LABELS "cluster")
# The trajectory export (docs/export.md): every shipped scenario's flight.glb passes the Khronos
# glTF-Validator (node, tools/gltf) with 0 errors; re-imported with assimp, node poses equal the CSV.
add_test(NAME ExportValidates COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_export_validate.sh
  $<TARGET_FILE:morpheus-sim> ${PROJECT_SOURCE_DIR})
set_tests_properties(ExportValidates PROPERTIES LABELS "browser")
add_executable(morpheus_export_tests test_export.cpp)
target_compile_options(morpheus_export_tests PRIVATE ${MORPHEUS_TEST_OPTIONS})
target_link_libraries(morpheus_export_tests PRIVATE morpheus GTest::gtest_main assimp::assimp nlohmann_json::nlohmann_json)
target_compile_definitions(morpheus_export_tests PRIVATE MORPHEUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(morpheus_export_tests DISCOVERY_TIMEOUT 60)

# tools/view, the viewer's local server (tests/view/, Debian's pytest; no npm build needed: the
# tests serve a stand-in bundle): Host check, hidden files, %00, Range and streaming, --port, idle
# timeout and the connection bound, the run's own meshes.
add_test(NAME ViewServer
         COMMAND ${MORPHEUS_SYSTEM_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/view)
set_tests_properties(ViewServer PROPERTIES LABELS "python" TIMEOUT 300
  ENVIRONMENT "MORPHEUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# Sharded batches under GNU parallel and a private Slurm (tests/cluster/, docs/cluster.md).
add_subdirectory(cluster)
# The browser viewer (tools/viewer, tools/view, tools/render_frames; docs/viewer.md): node and the
# npm packages from tools/setup.sh (npm ci in tools/viewer), Debian's chromium. ViewerBundle
# rebuilds the bundle from the sources first; the two browser tests share one Chromium at a time.
find_program(MORPHEUS_NODE node)
if(NOT MORPHEUS_NODE)
  set(MORPHEUS_NODE "node-not-found-install-nodejs-20")
endif()
add_test(NAME ViewerBundle COMMAND ${MORPHEUS_NODE} ${PROJECT_SOURCE_DIR}/tools/viewer/build.mjs)
foreach(viewer_test Replay FirstPerson RunMeshes)
  string(REGEX REPLACE "([a-z])([A-Z])" "\\1_\\2" viewer_file "${viewer_test}")
  string(TOLOWER "${viewer_file}" viewer_file)
  add_test(NAME Viewer${viewer_test}
           COMMAND ${MORPHEUS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/test_${viewer_file}.mjs
                   --sim $<TARGET_FILE:morpheus-sim> --repo ${PROJECT_SOURCE_DIR}
                   --out ${CMAKE_CURRENT_BINARY_DIR}/viewer_${viewer_file})
  set_tests_properties(Viewer${viewer_test} PROPERTIES LABELS "browser" FIXTURES_REQUIRED viewer_bundle
                       RESOURCE_LOCK chromium TIMEOUT 300)
endforeach()
set_tests_properties(ViewerBundle PROPERTIES LABELS "browser" FIXTURES_SETUP viewer_bundle)

# `tools/render_frames --help` prints its usage and options and exits 0 (no browser needed).
add_test(NAME RenderFramesHelp COMMAND ${MORPHEUS_NODE} ${PROJECT_SOURCE_DIR}/tools/render_frames --help)
set_tests_properties(RenderFramesHelp PROPERTIES PASS_REGULAR_EXPRESSION "usage: tools/render_frames RUN_DIR --out DIR.*--times T,")

# The world's randomised property test at length (tests/test_world_property.cpp): 2000 cases of
# each kind instead of the suite's 120. Label `slow`; configure with -DMORPHEUS_SLOW_TESTS=ON.
option(MORPHEUS_SLOW_TESTS "Register the slow tests (label slow)" OFF)
if(MORPHEUS_SLOW_TESTS)
  add_test(NAME WorldPropertySlow COMMAND morpheus_tests --gtest_filter=WorldProperty.*)
  set_tests_properties(WorldPropertySlow PROPERTIES LABELS "slow" ENVIRONMENT "MORPHEUS_PROPERTY_CASES=2000"
                       TIMEOUT 3600)
endif()

# The MAVLink 2 codec (lib/morpheus/link, docs/px4.md) against node-mavlink (tools/mavlink, npm ci
# by tools/setup.sh --tests): every message type, both directions, 3000 random messages each.
add_executable(mavlink_tool link/mavlink_tool.cpp)
target_compile_options(mavlink_tool PRIVATE ${MORPHEUS_TEST_OPTIONS})
target_link_libraries(mavlink_tool PRIVATE morpheus)
add_test(NAME MavlinkCodecNode
         COMMAND ${MORPHEUS_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/link/test_codec.mjs --tool $<TARGET_FILE:mavlink_tool>
                 --repo ${PROJECT_SOURCE_DIR} --cases 3000)
set_tests_properties(MavlinkCodecNode PROPERTIES LABELS "node" TIMEOUT 300)

# The PX4 link (sim/px4_link.hpp, `morpheus-sim px4`; docs/px4.md): parser, frames and units, the
# closed loop through a socket (tests/link/px4_peer.hpp), timeout, disconnect, real time, CLI.
add_executable(morpheus_px4_tests test_px4_link.cpp)
target_compile_options(morpheus_px4_tests PRIVATE ${MORPHEUS_TEST_OPTIONS})
target_link_libraries(morpheus_px4_tests PRIVATE morpheus GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(morpheus_px4_tests PRIVATE
  MORPHEUS_SIM_EXE="$<TARGET_FILE:morpheus-sim>"
  MORPHEUS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(morpheus_px4_tests morpheus-sim)
gtest_discover_tests(morpheus_px4_tests DISCOVERY_TIMEOUT 60)
# The same test autopilot as a program (tools/px4_throughput.py).
add_executable(px4_test_autopilot link/px4_test_autopilot.cpp)
target_compile_options(px4_test_autopilot PRIVATE ${MORPHEUS_TEST_OPTIONS})
target_link_libraries(px4_test_autopilot PRIVATE morpheus)
