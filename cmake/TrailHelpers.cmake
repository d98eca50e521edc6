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
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 14)
    # GCC 12-13 warn falsely on std::string's operator+ once it is inlined
    # deep enough (GCC bug 105651), which a unity batch makes likely.
    target_compile_options(${target} PRIVATE -Wno-restrict)
  endif()
  if(TRAIL_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # In a unity batch each source is #included, so GCC takes a class in it
    # (a pimpl's Impl) that holds a type from the file's anonymous namespace
    # for a header's: a false alarm there.
    target_compile_options(${target} PRIVATE -Wno-subobject-linkage)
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
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} trail::common GTest::gtest_main)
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
