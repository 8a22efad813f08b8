#include <volren/core/camera.h>

#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <volren/core/error.h>

namespace volren {
namespace {

void expect_near(glm::dvec3 a, glm::dvec3 b, double tolerance = 1e-12) {
    EXPECT_NEAR(a.x, b.x, tolerance);
    EXPECT_NEAR(a.y, b.y, tolerance);
    EXPECT_NEAR(a.z, b.z, tolerance);
}

TEST(CameraRays, OrthographicPixelCentresSpanTheViewHeight) {
    Camera camera;
    camera.projection = Projection::orthographic;
    camera.position = {0.0, 0.0, 10.0};
    camera.look_at = {0.0, 0.0, 0.0};
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 4.0;
    const CameraRays rays(camera, 8, 4);  // width = 8 world units
    const Ray top_left = rays.pixel_ray(0, 0);
    expect_near(top_left.direction, {0.0, 0.0, -1.0});
    expect_near(top_left.origin, {-4.0 + 0.5, 2.0 - 0.5, 10.0});
    const Ray bottom_right = rays.pixel_ray(7, 3);
    expect_near(bottom_right.origin, {4.0 - 0.5, -2.0 + 0.5, 10.0});
    expect_near(rays.ray(4.0, 2.0).origin, {0.0, 0.0, 10.0});
}

TEST(CameraRays, PerspectiveRaysFanOutByTheFieldOfView) {
    Camera camera;
    camera.projection = Projection::perspective;
    camera.position = {0.0, 0.0, 5.0};
    camera.look_at = {0.0, 0.0, 0.0};
    camera.up = {0.0, 1.0, 0.0};
    camera.fov_y = 90.0;
    const CameraRays rays(camera, 2, 2);
    const Ray top = rays.ray(1.0, 0.0);  // the top edge's middle: 45 degrees up
    expect_near(top.origin, camera.position);
    expect_near(top.direction, glm::normalize(glm::dvec3(0.0, 1.0, -1.0)));
    expect_near(rays.ray(1.0, 1.0).direction, {0.0, 0.0, -1.0});
    EXPECT_NEAR(glm::length(rays.pixel_ray(0, 1).direction), 1.0, 1e-12);
}

TEST(CameraRays, RejectsDegenerateCameras) {
    Camera camera;
    camera.position = camera.look_at;
    EXPECT_THROW(CameraRays(camera, 4, 4), Error);
    camera = Camera{};
    camera.up = camera.look_at - camera.position;
    EXPECT_THROW(CameraRays(camera, 4, 4), Error);
    camera = Camera{};
    camera.height = 0.0;
    EXPECT_THROW(CameraRays(camera, 4, 4), Error);
    EXPECT_THROW(CameraRays(Camera{}, 0, 4), Error);
}

TEST(OrbitCamera, FrontViewLooksAlongPlusYWithZUp) {
    const Camera camera = orbit_camera(OrbitView{0.0, 0.0, 1.0}, {0, 0, 0}, {2, 2, 2});
    const CameraRays rays(camera, 10, 10);
    expect_near(rays.view_direction(), {0.0, 1.0, 0.0});
    // Pixel rays to the right have larger x, rays lower in the image have smaller z.
    EXPECT_GT(rays.pixel_ray(9, 5).origin.x, rays.pixel_ray(0, 5).origin.x);
    EXPECT_LT(rays.pixel_ray(5, 9).origin.z, rays.pixel_ray(5, 0).origin.z);
    EXPECT_NEAR(camera.height, 2.0 * std::sqrt(3.0), 1e-12);  // the bounding sphere's diameter
}

TEST(OrbitCamera, ZoomAndElevationExtremes) {
    const Camera top = orbit_camera(OrbitView{30.0, 90.0, 2.0}, {0, 0, 0}, {1, 1, 1});
    const CameraRays rays(top, 4, 4);  // up stays valid straight overhead
    expect_near(rays.view_direction(), {0.0, 0.0, -1.0});
    EXPECT_NEAR(top.height, std::sqrt(3.0) / 2.0, 1e-12);
    OrbitView perspective{0.0, 0.0, 1.0, Projection::perspective, 30.0};
    const Camera camera = orbit_camera(perspective, {0, 0, 0}, {1, 1, 1});
    // The bounding sphere exactly fills the vertical field of view.
    const double distance = glm::length(camera.position - camera.look_at);
    EXPECT_NEAR(std::asin(std::sqrt(3.0) / 2.0 / distance) * 2.0, glm::radians(30.0), 1e-12);
}

}  // namespace
}  // namespace volren
