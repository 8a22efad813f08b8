// Turned volumes on the CPU raycaster (issue 20, item 3): a volume whose direction matrix is not the identity
// renders where its voxels are in the world. Three independent checks:
//  - twins: the same voxels stored axis-aligned, turned a quarter about z, and mirrored (determinant -1) render
//    the same image from the same world camera, shaded by a fixed light and a headlight, with shadows;
//  - a constant medium in an obliquely turned box against the closed form c (1 - exp(-sigma chord)), the chord
//    clipped in the box's own axes from a hand-written rotation (support/turned_volume.h);
//  - a ball at a known voxel of an obliquely turned volume lands where the test projects its world position.

#include <volren/cpu/raycaster.h>

#include <cmath>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "support/image_checks.h"
#include "support/turned_volume.h"

#include <volren/core/generators.h>
#include <volren/core/scene.h>

namespace volren {
namespace {

using test::max_abs_difference;

Scene anatomy_scene(std::shared_ptr<const Volume> volume) {
    Scene scene;
    scene.volume = std::move(volume);
    scene.transfer_function.points = {
        {0.0, {0.2, 0.3, 0.9}, 0.0}, {60.0, {0.9, 0.6, 0.3}, 0.05}, {150.0, {1.0, 0.9, 0.8}, 0.6}};
    scene.sampling.step = 0.5;
    scene.sampling.early_termination = 1.0;  // a threshold crossed one sample apart would be a rounding flip
    scene.image = {96, 80, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{35.0, 25.0, 1.2};
    return scene;
}

struct TwinCase {
    const char* name;
    Classification classification;
    bool shaded;
    bool headlight;
    bool shadows;
};

class TurnedTwins : public ::testing::TestWithParam<TwinCase> {};

// The twins differ only in how the frame coordinates of a sample are rounded (about 1e-7 of a voxel for these
// sizes), so 2e-4 per channel is far above that and far below what a wrong turn gives: an unturned light, a
// mirrored image or a misplaced volume each moves whole features, differences of 0.1 and more.
constexpr double twin_tolerance = 2e-4;

TEST_P(TurnedTwins, RenderTheSameAnatomyAsTheAxisAlignedVolume) {
    const TwinCase& c = GetParam();
    const auto aligned =
        std::make_shared<const Volume>(test::anatomy({20, 16, 12}, {1.0, 1.25, 0.8}, {3.0, -2.0, 5.0}));
    Scene scene = anatomy_scene(aligned);
    scene.classification = c.classification;
    if (c.shaded) {
        PhongShading shading;
        shading.headlight = c.headlight;
        shading.light_direction = glm::normalize(glm::dvec3(0.6, -0.3, 0.75));
        scene.shading = shading;
    }
    if (c.shadows) scene.shadows = Shadows{};
    const Image expected = render_cpu(scene);
    for (const auto& [twin_name, twin] : {std::pair{"quarter_turned", test::quarter_turned_twin(*aligned)},
                                          std::pair{"mirrored", test::mirrored_twin(*aligned)}}) {
        Scene turned = scene;
        turned.volume = std::make_shared<const Volume>(twin);
        const Image image = render_cpu(turned);
        const double difference = max_abs_difference(expected, image);
        EXPECT_LE(difference, twin_tolerance)
            << c.name << " " << twin_name << ": "
            << test::write_comparison_images(std::string("orientation_") + c.name + "_" + twin_name, expected, image);
    }
    // The check can fail: the quarter-turned voxels with their direction dropped (what the readers did before)
    // render a different image.
    Volume dropped = test::quarter_turned_twin(*aligned);
    dropped.set_direction(glm::dmat3(1.0));
    Scene wrong = scene;
    wrong.volume = std::make_shared<const Volume>(std::move(dropped));
    EXPECT_GT(max_abs_difference(expected, render_cpu(wrong)), 0.05) << c.name;
}

INSTANTIATE_TEST_SUITE_P(Cpu, TurnedTwins,
                         ::testing::Values(TwinCase{"post_unshaded", Classification::post, false, true, false},
                                           TwinCase{"post_fixed_light", Classification::post, true, false, false},
                                           TwinCase{"post_headlight", Classification::post, true, true, false},
                                           TwinCase{"pre_fixed_light", Classification::pre, true, false, false},
                                           TwinCase{"preintegrated_fixed_light", Classification::preintegrated, true,
                                                    false, false},
                                           TwinCase{"post_shadows", Classification::post, true, false, true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(TurnedVolume, TwinsKeepEveryVoxelsWorldPosition) {
    const Volume aligned = test::anatomy({20, 16, 12}, {1.0, 1.25, 0.8}, {3.0, -2.0, 5.0});
    const Volume quarter = test::quarter_turned_twin(aligned), mirrored = test::mirrored_twin(aligned);
    for (const glm::ivec3 v : {glm::ivec3(0, 0, 0), glm::ivec3(2, 3, 4), glm::ivec3(19, 15, 11)}) {
        const glm::dvec3 world = aligned.world_position(v.x, v.y, v.z);
        // The twins' index of that voxel, from their construction.
        EXPECT_NEAR(glm::length(quarter.world_position(v.y, 19 - v.x, v.z) - world), 0.0, 1e-12);
        EXPECT_NEAR(glm::length(mirrored.world_position(19 - v.x, v.y, v.z) - world), 0.0, 1e-12);
        EXPECT_EQ(quarter.value(v.y, 19 - v.x, v.z), aligned.value(v.x, v.y, v.z));
    }
}

// A constant medium in a box turned 37 degrees about (1, 2, 3): colour c, 0.05 opacity per unit length.
constexpr double alpha_per_unit = 0.05;
const glm::dvec3 colour(0.9, 0.6, 0.3);

Scene turned_constant_box(const glm::dmat3& r, glm::dvec3 origin, const Camera& camera) {
    GeneratorOptions options;
    options.dims = {25, 21, 17};
    options.spacing = {1.0, 1.2, 0.8};
    Volume volume = generate("constant", options);
    volume.set_origin(origin);
    volume.set_direction(r);
    Scene scene;
    scene.volume = std::make_shared<const Volume>(std::move(volume));
    scene.transfer_function.points = {{0.0, colour, alpha_per_unit}};
    scene.sampling.step = 0.5;
    scene.sampling.early_termination = 1.0;
    scene.image = {64, 64, {0.0, 0.0, 0.0}};
    scene.camera = camera;
    return scene;
}

/// The largest channel error against c (1 - exp(-sigma chord)), the chord from the test's own rotation.
double closed_form_error(const Scene& scene, const Image& image, const glm::dmat3& r, int* covered) {
    const double sigma = -std::log(1.0 - alpha_per_unit);
    const Camera camera = std::get<Camera>(scene.camera);
    const glm::dvec3 extent = glm::dvec3(scene.volume->dims() - 1) * scene.volume->spacing();
    double worst = 0.0;
    *covered = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const test::PixelRay ray = test::pixel_ray(camera, image.width(), image.height(), x, y);
            const double chord = test::turned_chord(ray, scene.volume->origin(), r, extent);
            *covered += chord > 0.0;
            const double opacity = 1.0 - std::exp(-sigma * chord);
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, std::abs(double(image.at(x, y)[c]) - colour[c] * opacity));
            worst = std::max(worst, std::abs(double(image.at(x, y).a) - opacity));
        }
    return worst;
}

TEST(TurnedVolume, ConstantMediumMeetsTheChordClosedForm) {
    const glm::dmat3 r = test::rotation({1.0, 2.0, 3.0}, 37.0);
    const glm::dvec3 origin(-4.0, 6.0, 2.5);
    const glm::dvec3 centre = origin + r * (0.5 * glm::dvec3(24.0, 24.0, 12.8));
    for (const Camera& camera :
         {test::orthographic_camera(centre + glm::dvec3(5.0, -60.0, 20.0), centre, 42.0, {0.0, 0.0, 1.0}), [&] {
              Camera c = test::orthographic_camera(centre + glm::dvec3(-30.0, 10.0, 50.0), centre, 42.0);
              c.projection = Projection::perspective;
              c.fov_y = 40.0;
              return c;
          }()}) {
        const Scene scene = turned_constant_box(r, origin, camera);
        const Image image = render_cpu(scene);
        int covered = 0;
        // Post-classification of a constant medium is exact for any chord (opacity correction, partial end
        // segments shortened): only float accumulation error remains, about 1e-6 per sample over ~80 samples.
        EXPECT_LE(closed_form_error(scene, image, r, &covered), 1e-4);
        EXPECT_GT(covered, 64 * 64 / 8);  // the box covers a good part of the image
    }
}

TEST(TurnedVolume, ABallAtAKnownVoxelLandsWhereItsWorldPositionProjects) {
    test::expect_ball_lands_where_it_projects(test::turned_ball_scene(),
                                              [](const Scene& scene) { return render_cpu(scene); });
}

}  // namespace
}  // namespace volren
