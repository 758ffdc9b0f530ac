add_executable(morpheus-sim main.cpp)
target_compile_options(morpheus-sim PRIVATE ${MORPHEUS_WARNINGS})
target_link_libraries(morpheus-sim PRIVATE morpheus CLI11::CLI11 fmt::fmt)
target_compile_definitions(morpheus-sim PRIVATE MORPHEUS_PLOT_ENVELOPE="${PROJECT_SOURCE_DIR}/tools/plot_envelope")
