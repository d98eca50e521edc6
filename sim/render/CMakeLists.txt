# trail::render: the OSMesa renderer (terrain, meshes, sky, shade and shadow
# maps) and the meshes it draws (assimp). Knows nothing of sensors, physics
# or the loop.
add_library(trail_render src/gl_context.cpp src/ground_textures.cpp src/mesa_fence_guard.cpp src/mesh_layer.cpp
                         src/mesh_library.cpp src/renderer.cpp
                         src/shaders.cpp src/shadows.cpp src/sky.cpp src/terrain.cpp)
add_library(trail::render ALIAS trail_render)
trail_target_defaults(trail_render)
target_include_directories(trail_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(trail_render PUBLIC trail::specs trail::worlds trail::common opencv_core
                      PRIVATE PkgConfig::OSMESA assimp::assimp opencv_imgproc ${CMAKE_DL_LIBS})
# Where the built-in meshes live (overridable at run time by TRAILBED_ASSETS).
target_compile_definitions(trail_render PRIVATE TRAIL_BUILTIN_MESH_DIR="${PROJECT_SOURCE_DIR}/assets/meshes")
