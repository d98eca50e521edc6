# `import trailbed` (pybind11 from Debian, the system python3): the closed
# loop stepped from Python. Built as build/python/trailbed*.so, importable
# with PYTHONPATH=build/python.
pybind11_add_module(trailbed_python trailbed_module.cpp)
set_target_properties(trailbed_python PROPERTIES OUTPUT_NAME trailbed LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
trail_target_defaults(trailbed_python)
target_link_libraries(trailbed_python PRIVATE trail::loop trail::scenario)

# The bridge that runs a Python robot software in the bed's own loop: a
# plugin (trail/robot/plugin.hpp) embedding the interpreter; the loader
# finds it beside the trailbed command (build/python, or lib/trailbed when
# installed).
execute_process(COMMAND ${Python_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_config_var('INSTSONAME'))"
                OUTPUT_VARIABLE trail_libpython OUTPUT_STRIP_TRAILING_WHITESPACE)
add_library(trailbed_python_bridge MODULE bridge.cpp)
set_target_properties(trailbed_python_bridge PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden)
trail_target_defaults(trailbed_python_bridge)
target_compile_definitions(trailbed_python_bridge PRIVATE TRAILBED_LIBPYTHON="${trail_libpython}")
target_include_directories(trailbed_python_bridge PRIVATE ${PROJECT_SOURCE_DIR}/robot/include
                           ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(trailbed_python_bridge PRIVATE pybind11::embed opencv_core Eigen3::Eigen ${CMAKE_DL_LIBS})
# Never unloaded: the interpreter it starts outlives any one run.
target_link_options(trailbed_python_bridge PRIVATE -Wl,-z,nodelete)
install(TARGETS trailbed_python_bridge LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/trailbed)
