#pragma once
// Test support for turned volumes (a direction matrix that is not the identity, issue 20): the same anatomy
// stored axis-aligned and turned, a constant medium in a turned box with its closed form, and the pixel a world
// point projects to. Everything here is written out independently of Volume::to_frame and CameraRays: rotations
// from Rodrigues' formula, the box's chord by clipping the ray in the box's own axes (support/chord_length.h),
// and projection from the camera convention of include/volren/core/camera.h.

#include <cmath>
#include <memory>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec3.hpp>

#include <gtest/gtest.h>

#include <volren/core/camera.h>
#include <volren/core/image.h>
#include <volren/core/scene.h>
#include <volren/core/volume.h>

#include "support/chord_length.h"
#include "support/pixel_ray.h"

namespace volren::test {

/// The rotation by angle_degrees about axis (Rodrigues): column a is where world axis a turns to.
inline glm::dmat3 rotation(glm::dvec3 axis, double angle_degrees) {
    axis = glm::normalize(axis);
    const double c = std::cos(glm::radians(angle_degrees)), s = std::sin(glm::radians(angle_degrees));
    glm::dmat3 r;
    for (int column = 0; column < 3; ++column) {
        glm::dvec3 e(0.0);
        e[column] = 1.0;
        r[column] = e * c + glm::cross(axis, e) * s + axis * glm::dot(axis, e) * (1.0 - c);
    }
    return r;
}

/// An asymmetric smooth test volume, axis-aligned: a ball of high values off the centre and a ramp, so that a
/// mirrored or turned image differs from the right one everywhere.
inline Volume anatomy(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin) {
    Volume volume(dims, ScalarType::float32, spacing, origin);
    const glm::dvec3 extent = glm::dvec3(dims - 1) * spacing;
    const glm::dvec3 ball = origin + extent * glm::dvec3(0.3, 0.6, 0.45);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                const glm::dvec3 p = volume.frame_position(i, j, k);
                const double r = glm::length(p - ball) / (0.3 * extent.x);
                volume.set_value(i, j, k, 200.0 * std::exp(-r * r) + 40.0 * (p.x - origin.x) / extent.x);
            }
    return volume;
}

/// The same voxels turned a quarter about world +z: its axis i runs along world +y, j along world -x, k along +z,
/// and every voxel keeps its world position (twin(i', j', k) = source(nx-1-j', i', k)).
inline Volume quarter_turned_twin(const Volume& source) {
    const glm::ivec3 d = source.dims();
    const glm::dvec3 s = source.spacing();
    Volume twin({d.y, d.x, d.z}, source.type(), {s.y, s.x, s.z},
                source.origin() + glm::dvec3((d.x - 1) * s.x, 0.0, 0.0));
    twin.set_direction(glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1)));
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.x; ++j)
            for (int i = 0; i < d.y; ++i)
                twin.set_value(i, j, k, source.value(d.x - 1 - j, i, k));
    return twin;
}

/// The same voxels stored mirrored: axis i runs along world -x (a direction with determinant -1).
inline Volume mirrored_twin(const Volume& source) {
    const glm::ivec3 d = source.dims();
    Volume twin(d, source.type(), source.spacing(),
                source.origin() + glm::dvec3((d.x - 1) * source.spacing().x, 0.0, 0.0));
    twin.set_direction(glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1)));
    for (int k = 0; k < d.z; ++k)
        for (int j = 0; j < d.y; ++j)
            for (int i = 0; i < d.x; ++i)
                twin.set_value(i, j, k, source.value(d.x - 1 - i, j, k));
    return twin;
}

/// Length of a world ray inside the turned box origin + R * [0, extent]: the ray in the box's axes (R^T, R
/// orthonormal), clipped there.
inline double turned_chord(const PixelRay& ray, glm::dvec3 origin, const glm::dmat3& r, glm::dvec3 extent) {
    const glm::dmat3 to_box = glm::transpose(r);
    return chord_length(to_box * (ray.origin - origin), to_box * ray.direction, glm::dvec3(0.0), extent);
}

/// The continuous pixel coordinates (x right, y down, centres at +0.5) where a world point projects.
inline glm::dvec2 projected_pixel(const Camera& camera, int width, int height, glm::dvec3 point) {
    const glm::dvec3 forward = glm::normalize(camera.look_at - camera.position);
    const glm::dvec3 right_unit = glm::normalize(glm::cross(forward, camera.up));
    const glm::dvec3 up_unit = glm::cross(right_unit, forward);
    const bool perspective = camera.projection == Projection::perspective;
    const double view_height = perspective ? 2.0 * std::tan(glm::radians(camera.fov_y) / 2.0) : camera.height;
    const double aspect = double(width) / height;
    const glm::dvec3 d = point - camera.position;
    double u = glm::dot(d, right_unit), v = glm::dot(d, up_unit);
    if (perspective) {
        const double depth = glm::dot(d, forward);
        u /= depth;
        v /= depth;
    }
    return {(u / (view_height * aspect) + 0.5) * width, (0.5 - v / view_height) * height};
}

/// A Gaussian ball of values (0..255) centred on voxel (8, 17, 6) of a 30 x 26 x 22 volume turned 118 degrees about
/// (-2, 1, 0.5), and where the test places that voxel in the world: origin + R (ijk * spacing), written out here
/// rather than taken from Volume::world_position.
struct TurnedBall {
    Volume volume;
    glm::dvec3 ball_world;
};
inline TurnedBall turned_ball() {
    const glm::dmat3 r = rotation({-2.0, 1.0, 0.5}, 118.0);
    const glm::dvec3 origin(10.0, -20.0, 30.0), spacing(0.9, 1.1, 1.3);
    const glm::ivec3 dims(30, 26, 22), ball_voxel(8, 17, 6);
    Volume volume(dims, ScalarType::float32, spacing, origin);
    const glm::dvec3 ball = volume.frame_position(ball_voxel.x, ball_voxel.y, ball_voxel.z);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i) {
                const double d = glm::length(volume.frame_position(i, j, k) - ball) / 2.5;
                volume.set_value(i, j, k, 255.0 * std::exp(-d * d));
            }
    volume.set_direction(r);
    return {std::move(volume), origin + r * (glm::dvec3(ball_voxel) * spacing)};
}

/// The ball's scene: opacity rising with the value, black background, 80 x 64.
inline Scene turned_ball_scene() {
    TurnedBall turned = turned_ball();
    Scene scene;
    scene.volume = std::make_shared<const Volume>(std::move(turned.volume));
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 0.0}, {255.0, {1, 1, 1}, 0.5}};
    scene.image = {80, 64, {0.0, 0.0, 0.0}};
    return scene;
}

inline glm::dvec2 alpha_centroid(const Image& image);

/// From three orbit views, the ball's alpha-weighted centroid in the image of render(scene) against its world
/// position projected by the test's own camera convention. A ball projects symmetrically about its centre
/// (orthographic), so the centroid is its projection up to the pixel sampling of the blob (a tenth of a pixel);
/// a misplaced ball is whole pixels off: 0.25 px.
template <class Render>
void expect_ball_lands_where_it_projects(Scene scene, Render&& render) {
    const glm::dvec3 ball_world = turned_ball().ball_world;
    for (const double azimuth : {0.0, 70.0, 200.0}) {
        scene.camera = OrbitView{azimuth, 30.0, 1.0};
        const glm::dvec2 expected =
            projected_pixel(resolve_camera(scene), scene.image.width, scene.image.height, ball_world);
        const glm::dvec2 found = alpha_centroid(render(scene));
        EXPECT_NEAR(found.x, expected.x, 0.25) << "azimuth " << azimuth;
        EXPECT_NEAR(found.y, expected.y, 0.25) << "azimuth " << azimuth;
    }
}

/// The alpha-weighted centroid of an image's pixels, in the same pixel coordinates.
inline glm::dvec2 alpha_centroid(const Image& image) {
    glm::dvec2 sum(0.0);
    double weight = 0.0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const double a = image.at(x, y).a;
            sum += a * glm::dvec2(x + 0.5, y + 0.5);
            weight += a;
        }
    return weight > 0.0 ? sum / weight : glm::dvec2(-1.0);
}

}  // namespace volren::test
