#include "camera_controller.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace volren::viewer {

namespace {
constexpr double max_elevation = 89.9;  // at 90 the view direction is parallel to up: a degenerate camera

// Rodrigues' rotation of v by angle (radians) about the unit axis.
glm::dvec3 rotate(const glm::dvec3& v, double angle, const glm::dvec3& axis) {
    const double c = std::cos(angle), s = std::sin(angle);
    return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
}
}  // namespace

CameraController::CameraController(const Scene& scene) : initial_(scene.camera), volume_(scene.volume) {
    reset();
}

void CameraController::reset() {
    orbit_form_ = std::holds_alternative<OrbitView>(initial_);
    if (orbit_form_) orbit_view_ = std::get<OrbitView>(initial_);
    else explicit_ = std::get<Camera>(initial_);
}

void CameraController::to_explicit() {
    if (!orbit_form_) return;
    explicit_ = orbit_camera(orbit_view_, *volume_);
    orbit_form_ = false;
}

void CameraController::orbit(double azimuth_degrees, double elevation_degrees) {
    if (orbit_form_) {
        orbit_view_.azimuth = std::fmod(orbit_view_.azimuth + azimuth_degrees, 360.0);
        orbit_view_.elevation = std::clamp(orbit_view_.elevation + elevation_degrees, -max_elevation, max_elevation);
        return;
    }
    // About the target: azimuth turns about the camera's up axis, elevation about its right axis, stopping short
    // of the up axis so the camera never becomes degenerate.
    const glm::dvec3 up = glm::normalize(explicit_.up);
    glm::dvec3 offset = explicit_.position - explicit_.look_at;
    offset = rotate(offset, glm::radians(azimuth_degrees), up);
    const double distance = glm::length(offset);
    const double current = glm::degrees(std::asin(std::clamp(glm::dot(offset / distance, up), -1.0, 1.0)));
    const double target = std::clamp(current + elevation_degrees, -max_elevation, max_elevation);
    const glm::dvec3 right = glm::normalize(glm::cross(offset, up));
    offset = rotate(offset, glm::radians(target - current), right);
    explicit_.position = explicit_.look_at + offset;
}

void CameraController::zoom(double factor) {
    if (!(factor > 0.0) || !std::isfinite(factor)) return;
    if (orbit_form_) {
        orbit_view_.zoom = std::clamp(orbit_view_.zoom * factor, 1e-3, 1e3);
        return;
    }
    if (explicit_.projection == Projection::orthographic) {
        explicit_.height = std::clamp(explicit_.height / factor, 1e-6, 1e9);
    } else {
        const glm::dvec3 offset = explicit_.position - explicit_.look_at;
        explicit_.position = explicit_.look_at + offset / factor;
    }
}

void CameraController::pan(double right_fraction, double up_fraction) {
    to_explicit();
    const glm::dvec3 forward = glm::normalize(explicit_.look_at - explicit_.position);
    const glm::dvec3 right = glm::normalize(glm::cross(forward, explicit_.up));
    const glm::dvec3 up = glm::cross(right, forward);
    const double view_height =
        explicit_.projection == Projection::orthographic
            ? explicit_.height
            : 2.0 * glm::length(explicit_.look_at - explicit_.position) * std::tan(glm::radians(explicit_.fov_y) / 2.0);
    // Dragging moves the volume with the mouse: the camera moves the other way.
    const glm::dvec3 shift = (-right_fraction * right - up_fraction * up) * view_height;
    explicit_.position += shift;
    explicit_.look_at += shift;
}

Camera CameraController::camera() const {
    return orbit_form_ ? orbit_camera(orbit_view_, *volume_) : explicit_;
}

CameraSetting CameraController::setting() const {
    if (orbit_form_) return orbit_view_;
    return explicit_;
}

}  // namespace volren::viewer
