#pragma once
// Small OpenGL helpers shared by the renderer's layers (internal to sim/).

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Core>

namespace trail::render::gl {

/// Compiles and links a vertex + fragment shader; throws std::runtime_error
/// with the driver's log on failure.
GLuint Link(const char* vertex_source, const char* fragment_source, const char* defines = "");

/// Defines of a shader variant with the sun's shadow maps: bit 0 the map of
/// the world's casters (SUN_SHADOW), bit 1 the robot's (ROBOT_SHADOW);
/// ANY_SHADOW with either. Shaders splice @SHADOW_VS@ / @SHADOW_FS@.
const char* ShadowDefines(int variant);

/// Gribb-Hartmann frustum test of an axis-aligned box against view_proj:
/// false when the box lies wholly outside one of the six planes.
bool BoxInFrustum(const Eigen::Matrix4f& view_proj, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi);

}  // namespace trail::render::gl
