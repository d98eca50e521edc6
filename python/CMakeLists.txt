# `import trailbed` (pybind11 from Debian, the system python3): the closed
# loop stepped from Python. Built as build/python/trailbed*.so, importable
# with PYTHONPATH=build/python.
pybind11_add_module(trailbed_python trailbed_module.cpp)
set_target_properties(trailbed_python PROPERTIES OUTPUT_NAME trailbed LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
trail_target_defaults(trailbed_python)
target_link_libraries(trailbed_python PRIVATE trail::loop trail::scenario)
