# The program that makes the built-in meshes. Its output is committed in
# assets/meshes (regenerate with `cmake --build build --target assets`); a
# test checks that it still writes exactly those bytes.
add_executable(trailbed-assets generator/generate_assets.cpp)
trail_target_defaults(trailbed-assets)
target_link_libraries(trailbed-assets PRIVATE trail::worlds)

add_custom_target(assets
  COMMAND trailbed-assets ${CMAKE_CURRENT_SOURCE_DIR}/meshes
  COMMENT "Regenerating assets/meshes")
