#include <volren/core/camera.h>

#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <volren/core/error.h>

namespace volren {

Camera orbit_camera(const OrbitView& view, const glm::dvec3& bounds_min, const glm::dvec3& bounds_max) {
    const glm::dvec3 centre = 0.5 * (bounds_min + bounds_max);
    // A volume flat on some axis still gets a usable view: never a zero radius.
    const double radius = std::max(0.5 * glm::length(bounds_max - bounds_min), 1e-6);
    const double azimuth = glm::radians(view.azimuth);
    const double elevation = glm::radians(view.elevation);
    const glm::dvec3 towards_camera(std::cos(elevation) * std::sin(azimuth), -std::cos(elevation) * std::cos(azimuth),
                                    std::sin(elevation));
    // Up is +z, tilted with the elevation so that it never becomes parallel to the view direction (at +-90).
    const glm::dvec3 up(-std::sin(elevation) * std::sin(azimuth), std::sin(elevation) * std::cos(azimuth),
                        std::cos(elevation));
    Camera camera;
    camera.projection = view.projection;
    camera.look_at = centre;
    camera.up = up;
    camera.fov_y = view.fov_y;
    if (view.projection == Projection::orthographic) {
        camera.position = centre + towards_camera * (3.0 * radius);
        camera.height = 2.0 * radius / view.zoom;
    } else {
        // Distance at which the bounding sphere fills the vertical field of view; zoom narrows the field.
        const double half_fov = glm::radians(view.fov_y) * 0.5;
        camera.position = centre + towards_camera * (radius / std::sin(half_fov));
        camera.fov_y = glm::degrees(2.0 * std::atan(std::tan(half_fov) / view.zoom));
    }
    return camera;
}

Camera orbit_camera(const OrbitView& view, const VolumeGrid& volume) {
    if (volume.axis_aligned()) return orbit_camera(view, volume.bounds_min(), volume.bounds_max());
    const glm::dvec3 half_diagonal = 0.5 * (volume.bounds_max() - volume.bounds_min());
    const glm::dvec3 centre = volume.world_centre();
    return orbit_camera(view, centre - half_diagonal, centre + half_diagonal);  // same centre and sphere
}

CameraRays::CameraRays(const Camera& camera, int width, int height) : projection_(camera.projection) {
    if (width <= 0 || height <= 0)
        throw Error("image size must be positive, got " + std::to_string(width) + "x" + std::to_string(height));
    const glm::dvec3 view = camera.look_at - camera.position;
    const double distance = glm::length(view);
    if (!(distance > 0.0) || !std::isfinite(distance)) throw Error("camera.position must differ from camera.look_at");
    forward_ = view / distance;
    const glm::dvec3 side = glm::cross(forward_, camera.up);
    if (!(glm::length(side) > 1e-12 * glm::length(camera.up)) || !std::isfinite(glm::length(side)))
        throw Error("camera.up must not be parallel to the view direction");
    const glm::dvec3 right_unit = glm::normalize(side);
    const glm::dvec3 up_unit = glm::cross(right_unit, forward_);
    const double aspect = static_cast<double>(width) / height;
    double view_height = 0.0;
    if (projection_ == Projection::orthographic) {
        if (!(camera.height > 0.0) || !std::isfinite(camera.height)) throw Error("camera.height must be positive");
        view_height = camera.height;
        position_ = camera.position;
    } else {
        if (!(camera.fov_y > 0.0 && camera.fov_y < 180.0)) throw Error("camera.fov_y must be in (0, 180) degrees");
        // The view plane at unit distance: rays are then position + (forward + offsets), normalised.
        view_height = 2.0 * std::tan(glm::radians(camera.fov_y) * 0.5);
        position_ = camera.position;
    }
    right_ = right_unit * (view_height * aspect);
    down_ = -up_unit * view_height;
    inverse_width_ = 1.0 / width;
    inverse_height_ = 1.0 / height;
}

CameraRays CameraRays::in_frame_of(const VolumeGrid& volume) const {
    if (volume.axis_aligned()) return *this;
    CameraRays turned = *this;
    turned.position_ = volume.to_frame(position_);
    turned.forward_ = volume.to_frame_direction(forward_);
    turned.right_ = volume.to_frame_direction(right_);
    turned.down_ = volume.to_frame_direction(down_);
    return turned;
}

Ray CameraRays::ray(double pixel_x, double pixel_y) const {
    const double u = pixel_x * inverse_width_ - 0.5;
    const double v = pixel_y * inverse_height_ - 0.5;
    const glm::dvec3 offset = u * right_ + v * down_;
    if (projection_ == Projection::orthographic) return Ray{position_ + offset, forward_};
    return Ray{position_, glm::normalize(forward_ + offset)};
}

}  // namespace volren
