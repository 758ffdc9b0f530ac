# The command-line front end: main.cpp dispatches to one file per command (commands.hpp).
add_executable(morpheus-sim main.cpp cli.cpp batch_common.cpp run_command.cpp validate_command.cpp batch_command.cpp
                            merge_command.cpp envelope_command.cpp px4_command.cpp)
target_compile_options(morpheus-sim PRIVATE ${MORPHEUS_WARNINGS})
target_link_libraries(morpheus-sim PRIVATE morpheus CLI11::CLI11 fmt::fmt)
set_source_files_properties(envelope_command.cpp PROPERTIES
  COMPILE_DEFINITIONS MORPHEUS_PLOT_ENVELOPE="${PROJECT_SOURCE_DIR}/tools/plot_envelope")
