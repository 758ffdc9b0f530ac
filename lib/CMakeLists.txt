add_library(morpheus
  morpheus/io/yaml_reader.cpp
  morpheus/model/vehicle.cpp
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
  morpheus/scenario/wind_yaml.cpp
  morpheus/sim/simulation.cpp
  morpheus/sim/metrics.cpp
  morpheus/sim/summary_world.cpp
  morpheus/sim/wind_summary.cpp
  morpheus/io/output.cpp
  morpheus/control/controller.cpp
  morpheus/control/allocation.cpp
  morpheus/control/trajectory.cpp
  morpheus/world/mesh.cpp
  morpheus/world/world.cpp
  morpheus/world/world_clearance.cpp
  morpheus/world/world_patch.cpp
)
target_include_directories(morpheus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(morpheus PRIVATE ${MORPHEUS_WARNINGS})
target_compile_definitions(morpheus PUBLIC MORPHEUS_VERSION="${PROJECT_VERSION}")
target_link_libraries(morpheus
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE yaml-cpp assimp::assimp fcl SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial fmt::fmt nlohmann_json::nlohmann_json)
