// The slicing renderers' slabs measured along each pixel's own ray (issue 14, item 4): a constant medium seen
// through gl3d and gl2d under perspective cameras outside and inside the volume and oblique orthographic views,
// against the closed form c * (1 - exp(-sigma * chord)) over black, the chord computed here from the pixel's ray and
// the volume's box (support/chord_length.h), not by the renderer. Needs a GL 4.5 context; skipped without one.

#include <volren/gl/renderer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/pixel_ray.h"
#include "support/gl_context_test.h"
#include "support/image_checks.h"

#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>

namespace volren {
namespace {

using test::pixel_ray;
using test::PixelRay;
using test::render_gl;

class GlSlabPathTest : public test::GlContextTest {};

// A constant medium in an anisotropic box [0, 32] x [0, 33.6] x [0, 19.2] (33 x 29 x 25 voxels, spacing 1, 1.2,
// 0.8): colour c, opacity 0.05 per unit length, no shading, black background.
constexpr double alpha_per_unit = 0.05;
const glm::dvec3 colour(0.9, 0.6, 0.3);

Scene constant_box(const Camera& camera, int size) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {33, 29, 25};
    options.spacing = {1.0, 1.2, 0.8};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, colour, alpha_per_unit}};
    scene.transfer_function.opacity_unit_distance = 1.0;
    scene.sampling.step = 0.5;  // gl3d: slices 0.4 world units apart
    scene.sampling.early_termination = 1.0;
    scene.image = {size, size, {0.0, 0.0, 0.0}};
    scene.camera = camera;
    return scene;
}

/// Whether gl2d's stack along axis (a quad at every voxel layer) meets the ray inside the box: a ray between two
/// layers all through the box (a camera inside, looking along them) crosses none, and gl2d draws nothing for it.
bool crosses_a_layer(const PixelRay& ray, const Volume& volume, int axis) {
    const glm::dvec3 lo = volume.bounds_min(), hi = volume.bounds_max();
    for (int layer = 0; layer < volume.dims()[axis]; ++layer) {
        const double plane = lo[axis] + layer * volume.spacing()[axis];
        if (ray.direction[axis] == 0.0) continue;
        const double t = (plane - ray.origin[axis]) / ray.direction[axis];
        const glm::dvec3 p = ray.origin + t * ray.direction;
        bool inside = t > 0.0;
        for (int a = 0; a < 3; ++a)
            inside = inside && (a == axis || (p[a] >= lo[a] && p[a] <= hi[a]));
        if (inside) return true;
    }
    return false;
}

/// The closed form per pixel: c * (1 - exp(-sigma * chord)) over black, opacity the same 1 - exp(-sigma * chord);
/// for gl2d 0 where the ray crosses no voxel layer of the stack (the axis of the view's largest component).
Image closed_form(const Scene& scene) {
    const bool stack_2d = scene.renderer == RendererKind::gl2d;
    const double sigma = -std::log(1.0 - alpha_per_unit);  // per unit length (opacity_unit_distance 1)
    const Camera camera = std::get<Camera>(scene.camera);
    const glm::dvec3 lo = scene.volume->bounds_min(), hi = scene.volume->bounds_max();
    Image image(scene.image.width, scene.image.height);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const PixelRay ray = pixel_ray(camera, image.width(), image.height(), x, y);
            const glm::dvec3 forward = glm::normalize(camera.look_at - camera.position);
            int axis = 0;
            for (int a = 1; a < 3; ++a)
                if (std::abs(forward[a]) > std::abs(forward[axis])) axis = a;
            const bool drawn = !stack_2d || crosses_a_layer(ray, *scene.volume, axis);
            const double chord = drawn ? test::chord_length(ray.origin, ray.direction, lo, hi) : 0.0;
            const double opacity = 1.0 - std::exp(-sigma * chord);
            image.at(x, y) = glm::vec4(glm::vec3(colour * opacity), float(opacity));
        }
    return image;
}

struct PathError {
    double max_error = 0.0;   ///< the largest |pixel - closed form| of any colour channel
    double mean_error = 0.0;  ///< over the pixels whose chord is positive
    int covered = 0;          ///< pixels whose ray meets the box
    int over_tolerance = 0;   ///< covered pixels off by more than the test's tolerance
};

/// The image against the closed form, channel by channel; tolerance only counts the pixels beyond it.
PathError against(const Image& expected, const Image& image, double tolerance) {
    PathError result;
    double sum = 0.0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            double error = 0.0;
            for (int c = 0; c < 3; ++c)
                error = std::max(error, double(std::abs(image.at(x, y)[c] - expected.at(x, y)[c])));
            result.max_error = std::max(result.max_error, error);
            if (expected.at(x, y).a > 0.0f || image.at(x, y).a > 0.0f) {
                ++result.covered;
                sum += error;
            }
            result.over_tolerance += error > tolerance;
        }
    result.mean_error = result.covered ? sum / result.covered : 0.0;
    return result;
}

Camera perspective_camera(glm::dvec3 position, glm::dvec3 look_at, double fov_y) {
    Camera camera;
    camera.projection = Projection::perspective;
    camera.position = position;
    camera.look_at = look_at;
    camera.up = {0.0, 0.0, 1.0};
    camera.fov_y = fov_y;
    return camera;
}

struct SlabCase {
    const char* name;
    const char* renderer;
    Camera camera;
    double max_error;             ///< the largest error allowed, with its reason in the table below
    double pixels_over_fraction;  ///< the fraction of pixels allowed beyond max_error (silhouette pixels)
    Classification classification = Classification::post;
};

void PrintTo(const SlabCase& c, std::ostream* out) {
    *out << c.name;
}

class SlabPath : public GlSlabPathTest, public ::testing::WithParamInterface<SlabCase> {};

TEST_P(SlabPath, ConstantMediumMeetsTheChordClosedForm) {
    const SlabCase& c = GetParam();
    Scene scene = constant_box(c.camera, 96);
    scene.renderer = *parse_renderer_kind(c.renderer);
    scene.classification = c.classification;
    GlFrameStats stats;
    const Image image = render_gl(scene, *context_, &stats);
    const Image expected = closed_form(scene);
    const PathError error = against(expected, image, c.max_error);
    std::printf("%s: max error %.5f, mean %.6f over %d covered pixels, %d beyond %.4f, %d slices\n", c.name,
                error.max_error, error.mean_error, error.covered, error.over_tolerance, c.max_error,
                stats.slices_drawn);
    RecordProperty("max_error", std::to_string(error.max_error));
    EXPECT_EQ(stats.non_finite_channels, 0);
    EXPECT_GT(error.covered, 96 * 96 / 10) << "the view must see the box";
    EXPECT_LE(error.over_tolerance, int(c.pixels_over_fraction * 96 * 96));
    EXPECT_LT(error.mean_error, 0.2 * c.max_error) << "away from the silhouette the slabs must be exact";
    if (HasFailure()) std::printf("%s\n", test::write_comparison_images(c.name, expected, image, 16.0f).c_str());
}

const glm::dvec3 centre(16.0, 16.8, 9.6);
Camera oblique_orthographic() {
    return test::orthographic_camera(centre + 80.0 * glm::normalize(glm::dvec3(-0.8, -0.45, 0.55)), centre, 50.0,
                                     {0.0, 0.0, 1.0});
}

// Thresholds. Each fragment's slab is measured along its own ray and cut at the box faces and at the ray's start, so
// the slabs along a ray add up to its chord: away from the silhouette the error is float rounding (measured
// mean <= 5e-5, llvmpipe 2026-12-18; before the per-fragment length, mean 0.0053 / 0.099 / 0.0031 for gl3d outside /
// inside / orthographic and 0.033 / 0.19 / 0.014 for gl2d). Pixels beyond 0.002 are the silhouette's rim: gl3d rays
// through a box corner shorter than a slab cross no slice plane (up to one slab, 1 - exp(-sigma * 0.4 / cos), is
// lost; measured 29 and 25 of 9216 pixels, up to 0.015), allowed 1%; gl2d's quads cover the box's faces exactly, and
// only where the rasteriser and the shader's box test decide an edge differently is a pixel off (measured 1 and 5
// pixels, up to 0.043), allowed 0.2%. gl2d draws nothing for a ray that crosses no voxel layer (closed_form expects
// 0 there: 659 of 9216 pixels with the camera inside, a fov of 100 degrees and the stack 43 degrees off the view).
// Pre-integrated gl3d lengthens its slabs by the same ratio, but still cuts them at the box and starts them along the
// central view, not the ray, and adds no lead from a camera inside (its lookup is being reworked separately):
// measured max 0.022 / mean 0.0035 outside, 0.013 / 0.0041 inside, allowed 0.03 (mean below 0.006).
const SlabCase slab_cases[] = {
    {"gl3d_perspective_outside", "gl3d", perspective_camera(centre + glm::dvec3(-40, -52, 30), centre, 40.0), 0.002,
     0.01},
    {"gl3d_perspective_inside", "gl3d", perspective_camera({20.0, 12.0, 8.0}, {5.0, 30.0, 14.0}, 100.0), 0.002, 0.01},
    {"gl3d_oblique_orthographic", "gl3d", oblique_orthographic(), 0.002, 0.01},
    {"gl2d_perspective_outside", "gl2d", perspective_camera(centre + glm::dvec3(-40, -52, 30), centre, 40.0), 0.002,
     0.002},
    {"gl2d_perspective_inside", "gl2d", perspective_camera({20.0, 12.0, 8.0}, {5.0, 30.0, 14.0}, 100.0), 0.002, 0.002},
    {"gl2d_oblique_orthographic", "gl2d", oblique_orthographic(), 0.002, 0.002},
    {"gl3d_preintegrated_perspective_outside", "gl3d",
     perspective_camera(centre + glm::dvec3(-40, -52, 30), centre, 40.0), 0.03, 0.01, Classification::preintegrated},
    {"gl3d_preintegrated_perspective_inside", "gl3d", perspective_camera({20.0, 12.0, 8.0}, {5.0, 30.0, 14.0}, 100.0),
     0.03, 0.01, Classification::preintegrated},
};
INSTANTIATE_TEST_SUITE_P(Slicing, SlabPath, ::testing::ValuesIn(slab_cases),
                         [](const auto& info) { return std::string(info.param.name); });

// The closed form above, checked on the CPU raycaster (exact for a constant medium up to float rounding: its lattice
// ends with the partial segment at the exit), so that a fault in the test's rays or chords cannot pass as the GL's.
TEST(SlabPathClosedForm, CpuRaycasterMeetsIt) {
    for (const SlabCase& c : {slab_cases[0], slab_cases[1], slab_cases[2]}) {
        Scene scene = constant_box(c.camera, 48);
        const PathError error = against(closed_form(scene), render_cpu(scene), 1e-4);
        EXPECT_LT(error.max_error, 1e-4) << c.name;  // float rays and float compositing, chords of up to 50
    }
}

}  // namespace
}  // namespace volren
