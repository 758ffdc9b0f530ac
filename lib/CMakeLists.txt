add_library(morpheus
  morpheus/io/yaml_reader.cpp
  morpheus/link/mavlink.cpp
  morpheus/model/vehicle.cpp
  morpheus/model/vehicle_px4.cpp
  morpheus/model/dynamics.cpp
  morpheus/model/contact.cpp
  morpheus/model/actuator_flow.cpp
  morpheus/model/camera.cpp
  morpheus/model/aero.cpp
  morpheus/model/wind.cpp
  morpheus/integrate/nvector_ops.cpp
  morpheus/integrate/integrator.cpp
  morpheus/scenario/scenario.cpp
  morpheus/scenario/trajectory_yaml.cpp
  morpheus/scenario/world_yaml.cpp
  morpheus/scenario/sweep_yaml.cpp
  morpheus/scenario/export_yaml.cpp
  morpheus/export/recorder.cpp
  morpheus/export/shapes.cpp
  morpheus/export/gltf_scene.cpp
  morpheus/export/manifest.cpp
  morpheus/export/tinygltf_impl.cpp
  morpheus/scenario/envelope_input.cpp
  morpheus/scenario/wind_yaml.cpp
  morpheus/scenario/sensors_yaml.cpp
  morpheus/sensors/sensors.cpp
  morpheus/sim/sensors_sim.cpp
  morpheus/sim/simulation.cpp
  morpheus/sim/run.cpp
  morpheus/sim/px4_messages.cpp
  morpheus/sim/px4_link.cpp
  morpheus/sim/metrics.cpp
  morpheus/sim/summary_world.cpp
  morpheus/batch/sweep_expand.cpp
  morpheus/batch/batch.cpp
  morpheus/batch/batch_io.cpp
  morpheus/batch/batch_report.cpp
  morpheus/batch/json_fields.cpp
  morpheus/sim/wind_summary.cpp
  morpheus/io/output.cpp
  morpheus/control/controller.cpp
  morpheus/control/allocation.cpp
  morpheus/control/seam.cpp
  morpheus/control/envelope.cpp
  morpheus/control/envelope_report.cpp
  morpheus/control/fault_allocation.cpp
  morpheus/model/faults.cpp
  morpheus/scenario/faults_yaml.cpp
  morpheus/sim/faults_sim.cpp
  morpheus/control/trajectory.cpp
  morpheus/control/surface_field.cpp
  morpheus/world/mesh.cpp
  morpheus/world/mesh_guard.cpp
  morpheus/world/obj_check.cpp
  morpheus/world/ply_check.cpp
  morpheus/world/world.cpp
  morpheus/world/world_clearance.cpp
  morpheus/world/world_patch.cpp
  morpheus/world/world_sweep.cpp
)
target_include_directories(morpheus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# Unity batches (MORPHEUS_UNITY_BUILD): the sources share their headers' parse and template
# instantiations, so their names at namespace scope (anonymous namespaces included) must be
# unique across lib/. tinygltf's implementation TU defines macros for what it includes: alone.
if(MORPHEUS_UNITY_BUILD)
  set_target_properties(morpheus PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  # g++ warns of a class whose member's type is in an anonymous namespace when the class is not
  # in the main file; in a batch no source is the main file (one TU either way: no ODR issue).
  target_compile_options(morpheus PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
  set_source_files_properties(morpheus/export/tinygltf_impl.cpp morpheus/integrate/nvector_ops.cpp
    PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
target_compile_options(morpheus PRIVATE ${MORPHEUS_WARNINGS})
target_compile_definitions(morpheus PUBLIC MORPHEUS_VERSION="${PROJECT_VERSION}")
target_link_libraries(morpheus
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE yaml-cpp assimp::assimp fcl SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial fmt::fmt nlohmann_json::nlohmann_json)
# The trajectory export: the vehicle part meshes' default folder (output.export_meshes).
set_source_files_properties(morpheus/scenario/export_yaml.cpp PROPERTIES
  COMPILE_DEFINITIONS MORPHEUS_MESH_DIR="${PROJECT_SOURCE_DIR}/meshes")
