// Turned volumes on the GL renderers (issue 20, item 3): gl2d, gl3d and glray march in the volume's frame as the
// CPU raycaster does (tests/cpu/orientation_test.cpp holds the same checks for it). For each renderer:
//  - twins: the same voxels stored axis-aligned, turned a quarter about z, and mirrored (determinant -1, which
//    turns the view's basis left-handed) render the same image from one world camera, shaded by a fixed light;
//  - a constant medium in an obliquely turned box against the chord closed form (support/turned_volume.h);
//  - a ball at a known voxel of an obliquely turned volume lands where its world position projects.
// Needs a GL 4.5 context; skipped (not passed) without one.

#include <volren/gl/renderer.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "support/gl_context_test.h"
#include "support/image_checks.h"
#include "support/turned_volume.h"

#include <volren/core/generators.h>
#include <volren/core/scene.h>

namespace volren {
namespace {

using test::max_abs_difference;
using test::render_gl;

struct RendererCase {
    const char* renderer;
    Classification classification;
    double twin_tolerance;  ///< reasons at the table below
};

void PrintTo(const RendererCase& c, std::ostream* out) {
    *out << c.renderer;
}

class GlOrientation : public test::GlContextTest, public ::testing::WithParamInterface<RendererCase> {};

Scene anatomy_scene(const RendererCase& c, std::shared_ptr<const Volume> volume) {
    Scene scene;
    scene.renderer = *parse_renderer_kind(c.renderer);
    scene.classification = c.classification;
    scene.volume = std::move(volume);
    scene.transfer_function.points = {
        {0.0, {0.2, 0.3, 0.9}, 0.0}, {60.0, {0.9, 0.6, 0.3}, 0.05}, {150.0, {1.0, 0.9, 0.8}, 0.6}};
    PhongShading shading;
    shading.headlight = false;
    shading.light_direction = glm::normalize(glm::dvec3(0.6, -0.3, 0.75));
    scene.shading = shading;
    scene.sampling.step = 0.5;
    scene.sampling.early_termination = 1.0;
    scene.image = {96, 80, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{35.0, 25.0, 1.2};
    return scene;
}

TEST_P(GlOrientation, TwinsRenderTheSameAnatomyAsTheAxisAlignedVolume) {
    const RendererCase& c = GetParam();
    const auto aligned =
        std::make_shared<const Volume>(test::anatomy({20, 16, 12}, {1.0, 1.25, 0.8}, {3.0, -2.0, 5.0}));
    const Scene scene = anatomy_scene(c, aligned);
    const Image expected = render_gl(scene, *context_);
    for (const auto& [twin_name, twin] : {std::pair{"quarter_turned", test::quarter_turned_twin(*aligned)},
                                          std::pair{"mirrored", test::mirrored_twin(*aligned)}}) {
        Scene turned = scene;
        turned.volume = std::make_shared<const Volume>(twin);
        const Image image = render_gl(turned, *context_);
        const double difference = max_abs_difference(expected, image);
        std::printf("%s %s: max difference %.6f\n", c.renderer, twin_name, difference);
        EXPECT_LE(difference, c.twin_tolerance)
            << twin_name << ": "
            << test::write_comparison_images(std::string("gl_orientation_") + c.renderer + "_" + twin_name, expected,
                                             image);
    }
    // The check can fail: the quarter-turned voxels with their direction dropped render a different image.
    Volume dropped = test::quarter_turned_twin(*aligned);
    dropped.set_direction(glm::dmat3(1.0));
    Scene wrong = scene;
    wrong.volume = std::make_shared<const Volume>(std::move(dropped));
    EXPECT_GT(max_abs_difference(expected, render_gl(wrong, *context_)), 0.05);
}

TEST_P(GlOrientation, ConstantMediumInATurnedBoxMeetsTheChordClosedForm) {
    const RendererCase& c = GetParam();
    constexpr double alpha_per_unit = 0.05;
    const glm::dvec3 colour(0.9, 0.6, 0.3);
    const glm::dmat3 r = test::rotation({1.0, 2.0, 3.0}, 37.0);
    GeneratorOptions options;
    options.dims = {25, 21, 17};
    options.spacing = {1.0, 1.2, 0.8};
    Volume volume = generate("constant", options);
    volume.set_origin({-4.0, 6.0, 2.5});
    volume.set_direction(r);
    const glm::dvec3 extent = glm::dvec3(24.0, 24.0, 12.8);
    const glm::dvec3 centre = volume.origin() + r * (0.5 * extent);
    Scene scene;
    scene.renderer = *parse_renderer_kind(c.renderer);
    scene.classification = c.classification;
    scene.volume = std::make_shared<const Volume>(std::move(volume));
    scene.transfer_function.points = {{0.0, colour, alpha_per_unit}};
    scene.sampling.step = 0.5;
    scene.sampling.early_termination = 1.0;
    scene.image = {64, 64, {0.0, 0.0, 0.0}};
    Camera perspective = test::orthographic_camera(centre + glm::dvec3(-30.0, 10.0, 50.0), centre, 42.0);
    perspective.projection = Projection::perspective;
    perspective.fov_y = 40.0;
    for (const Camera& camera :
         {test::orthographic_camera(centre + glm::dvec3(5.0, -60.0, 20.0), centre, 42.0, {0.0, 0.0, 1.0}),
          perspective}) {
        scene.camera = camera;
        const Image image = render_gl(scene, *context_);
        const double sigma = -std::log(1.0 - alpha_per_unit);
        int covered = 0, over = 0;
        double sum = 0.0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const double chord =
                    test::turned_chord(test::pixel_ray(camera, 64, 64, x, y), scene.volume->origin(), r, extent);
                const double opacity = 1.0 - std::exp(-sigma * chord);
                double error = 0.0;
                for (int k = 0; k < 3; ++k)
                    error = std::max(error, std::abs(double(image.at(x, y)[k]) - colour[k] * opacity));
                covered += chord > 0.0;
                sum += chord > 0.0 ? error : 0.0;
                over += error > 0.002;
            }
        std::printf("%s: %d covered, mean error %.6f, %d pixels beyond 0.002\n", c.renderer, covered,
                    covered ? sum / covered : 0.0, over);
        EXPECT_GT(covered, 64 * 64 / 8);
        // As gl_slab_path_gl_test's thresholds for the axis-aligned box (their reasons there): away from the
        // silhouette float rounding (mean far below 0.002), the rim's pixels allowed 1% of the image.
        EXPECT_LT(sum / covered, 4e-4);
        EXPECT_LE(over, 64 * 64 / 100);
    }
}

TEST_P(GlOrientation, ABallAtAKnownVoxelLandsWhereItsWorldPositionProjects) {
    const RendererCase& c = GetParam();
    Scene scene = test::turned_ball_scene();
    scene.renderer = *parse_renderer_kind(c.renderer);
    scene.classification = c.classification;
    test::expect_ball_lands_where_it_projects(scene, [&](const Scene& s) { return render_gl(s, *context_); });
}

// Twin tolerance: the twins sample the same world points (gl3d's slices are anchored in the world, gl2d's stack
// lies on the voxel layers), so only the rounding of frame and texture coordinates differs: measured on llvmpipe
// below 1e-5 for all three (before gl3d anchored its slices in the world, 0.036: the slice phase moved with the
// storage order). 2e-4 stays far below a wrong turn's 0.05 and more.
INSTANTIATE_TEST_SUITE_P(Gl, GlOrientation,
                         ::testing::Values(RendererCase{"gl2d", Classification::post, 2e-4},
                                           RendererCase{"gl3d", Classification::post, 2e-4},
                                           RendererCase{"glray", Classification::post, 2e-4}),
                         [](const auto& info) { return std::string(info.param.renderer); });

}  // namespace
}  // namespace volren
