# Bring-your-own-controller examples over the stepping API (lib/morpheus/sim/run.hpp; docs/python.md).
add_executable(pd_hover pd_hover.cpp)
target_compile_options(pd_hover PRIVATE ${MORPHEUS_WARNINGS})
target_link_libraries(pd_hover PRIVATE morpheus)
