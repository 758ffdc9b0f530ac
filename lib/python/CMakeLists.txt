# The Python module morpheus_sim (docs/python.md), built for Debian's /usr/bin/python3 into
# build/python/ (PYTHONPATH=build/python). `python3` on PATH may be another interpreter (pyenv)
# without numpy or the development headers: the system interpreter is pinned.
find_program(MORPHEUS_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
set(Python3_EXECUTABLE ${MORPHEUS_SYSTEM_PYTHON} CACHE FILEPATH "The Python the module is built for" FORCE)
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(morpheus_sim MODULE morpheus_sim.cpp)
target_compile_options(morpheus_sim PRIVATE ${MORPHEUS_WARNINGS})
target_link_libraries(morpheus_sim PRIVATE morpheus fmt::fmt)
set_target_properties(morpheus_sim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
