add_library(morpheus
  morpheus/yaml_reader.cpp
  morpheus/vehicle.cpp
  morpheus/dynamics.cpp
  morpheus/actuator_flow.cpp
  morpheus/nvector_ops.cpp
  morpheus/integrator.cpp
  morpheus/scenario.cpp
  morpheus/simulation.cpp
  morpheus/output.cpp
  morpheus/controller.cpp
  morpheus/allocation.cpp
  morpheus/trajectory.cpp
)
target_include_directories(morpheus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(morpheus PRIVATE ${MORPHEUS_WARNINGS})
target_compile_definitions(morpheus PUBLIC MORPHEUS_VERSION="${PROJECT_VERSION}")
target_link_libraries(morpheus
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE yaml-cpp SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial fmt::fmt nlohmann_json::nlohmann_json)
