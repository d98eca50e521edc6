# Helpers shared by every folder of trailbed.

# Compile options every target of ours gets: C++20, many warnings, and
# -Werror when TRAIL_WERROR is on.
function(trail_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wconversion -Wno-sign-conversion)
  if(TRAIL_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# trail_add_test(NAME SOURCES... [LIBS libs...] [LABELS labels...])
# One GoogleTest executable registered with CTest, test by test.
function(trail_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  # crash_stack.cpp: a crash's stack in the test's output (it has no tests).
  add_executable(${name} ${ARG_SOURCES} ${PROJECT_SOURCE_DIR}/tests/crash_stack.cpp)
  set_target_properties(${name} PROPERTIES ENABLE_EXPORTS ON)
  trail_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    TRAIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRAIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  # Tests are read from the sources (TEST(...) macros), so their properties,
  # a list of labels among them, are set here directly.
  gtest_add_tests(TARGET ${name} SOURCES ${ARG_SOURCES} TEST_LIST tests)
  # A test that cannot run here (GTEST_SKIP: data it needs is absent) is
  # reported as skipped, not as passed.
  set_tests_properties(${tests} PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
                       SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endfunction()

# Fails the configure step when trail::tracker links a target of sim/ or
# worlds/, and when any file under tracker/ includes their headers.
function(trail_check_tracker_isolation)
  get_target_property(libs trail_tracker LINK_LIBRARIES)
  get_target_property(ilibs trail_tracker INTERFACE_LINK_LIBRARIES)
  foreach(lib IN LISTS libs ilibs)
    if(lib MATCHES "trail_(sim|worlds)|trail::(sim|worlds)")
      message(FATAL_ERROR "trail::tracker links ${lib}: the tracker must not "
                          "use sim/ or worlds/ (DESIGN.md, module rules)")
    endif()
  endforeach()
  get_target_property(dirs trail_tracker INCLUDE_DIRECTORIES)
  foreach(dir IN LISTS dirs)
    if(dir MATCHES "/(sim|worlds)(/|$)")
      message(FATAL_ERROR "trail::tracker has include directory ${dir}")
    endif()
  endforeach()
  file(GLOB_RECURSE files "${PROJECT_SOURCE_DIR}/tracker/*.hpp"
       "${PROJECT_SOURCE_DIR}/tracker/*.cpp")
  foreach(f IN LISTS files)
    file(STRINGS "${f}" bad REGEX "#[ \t]*include[ \t]*[<\"][^>\"]*(trail/(sim|worlds)/|sim/|worlds/)")
    if(bad)
      message(FATAL_ERROR "${f} includes sim/ or worlds/ code: ${bad}")
    endif()
  endforeach()
endfunction()
