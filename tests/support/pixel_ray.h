#pragma once
// Test support: cameras, and pixel (x, y)'s ray written out from the camera convention of include/volren/core/camera.h,
// independent of the renderers' CameraRays, for the closed-form checks.

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec3.hpp>

#include <volren/core/camera.h>

namespace volren::test {

/// Pixel (x, y)'s ray (y from the top), as the camera convention of include/volren/core/camera.h states it: pixel
/// centres on a view plane at unit distance (perspective) or of camera.height (orthographic).
struct PixelRay {
    glm::dvec3 origin, direction;
};
inline PixelRay pixel_ray(const Camera& camera, int width, int height, int x, int y) {
    const glm::dvec3 forward = glm::normalize(camera.look_at - camera.position);
    const glm::dvec3 right_unit = glm::normalize(glm::cross(forward, camera.up));
    const glm::dvec3 up_unit = glm::cross(right_unit, forward);
    const bool perspective = camera.projection == Projection::perspective;
    const double view_height = perspective ? 2.0 * std::tan(glm::radians(camera.fov_y) / 2.0) : camera.height;
    const glm::dvec3 offset = ((x + 0.5) / width - 0.5) * view_height * double(width) / height * right_unit -
                              ((y + 0.5) / height - 0.5) * view_height * up_unit;
    if (perspective) return {camera.position, glm::normalize(forward + offset)};
    return {camera.position + offset, forward};
}

/// An orthographic camera at position looking at look_at, the image camera.height world units tall.
inline Camera orthographic_camera(glm::dvec3 position, glm::dvec3 look_at, double height,
                                  glm::dvec3 up = {0.0, 1.0, 0.0}) {
    Camera camera;
    camera.position = position;
    camera.look_at = look_at;
    camera.up = up;
    camera.height = height;
    return camera;
}

}  // namespace volren::test
