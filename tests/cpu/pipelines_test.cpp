// The classification pipelines, transfer function types, filters and sampling options of the CPU raycaster:
// known answers first, then properties that must hold between configurations.

#include <volren/cpu/raycaster.h>

#include <cmath>
#include <cstring>
#include <iostream>
#include <string>

#include <gtest/gtest.h>

#include "support/image_checks.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>

namespace volren {
namespace {

using test::finite_unit;
using test::max_abs_difference;
using test::rmse;

const Classification all_classifications[] = {Classification::pre, Classification::pre_grey, Classification::post,
                                              Classification::preintegrated};
const Filter all_filters[] = {Filter::nearest, Filter::trilinear, Filter::tricubic_bspline, Filter::catmull_rom};

std::shared_ptr<const Volume> make_volume(const char* name, glm::ivec3 dims, ScalarType type = ScalarType::uint8) {
    GeneratorOptions options;
    options.dims = dims;
    options.type = type;
    return std::make_shared<const Volume>(generate(name, options));
}

Camera front_camera(const Volume& volume) {
    return orbit_camera(OrbitView{25.0, 20.0, 1.1}, volume.bounds_min(), volume.bounds_max());
}

bool identical(const Image& a, const Image& b) {
    return a.pixels().size() == b.pixels().size() &&
           std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(glm::vec4)) == 0;
}

// ---- Known answers: a constant volume renders the closed form in every pipeline ------------------------------

TEST(Pipelines, ConstantVolumeMatchesTheClosedFormInEveryPipelineAndFilter) {
    // Orthographic rays along -z through 19 voxels of a constant volume: every pixel is c*(1-T) + bg*T with
    // T = (1-alpha)^(19/d) whatever the pipeline, filter or jitter (interpolating a constant is exact, and the
    // segments of a ray add up to its chord).
    const glm::dvec3 colour(0.9, 0.5, 0.1), background(0.2, 0.4, 0.9);
    const double alpha = 0.07, unit = 2.0, chord = 19.0;
    Scene scene;
    GeneratorOptions options;
    options.dims = {12, 10, 20};
    options.value = 100.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, colour, alpha}, {255.0, colour, alpha}};
    scene.transfer_function.opacity_unit_distance = unit;
    scene.sampling = {0.37, 1.0, true, false};
    scene.image = {8, 6, background};
    Camera camera;
    camera.position = {5.5, 4.5, 60.0};
    camera.look_at = {5.5, 4.5, 0.0};
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 4.0;
    scene.camera = camera;
    const double transmittance = std::pow(1.0 - alpha, chord / unit);
    for (Classification classification : all_classifications)
        for (Filter filter : all_filters)
            for (bool jitter : {false, true}) {
                scene.classification = classification;
                scene.filter = filter;
                scene.sampling.jitter = jitter;
                const Image image = render_cpu(scene);
                const glm::dvec3 expected_colour =
                    classification == Classification::pre_grey
                        ? glm::dvec3(0.2126 * colour.r + 0.7152 * colour.g + 0.0722 * colour.b)
                        : colour;
                const glm::dvec3 expected = expected_colour * (1.0 - transmittance) + background * transmittance;
                for (const glm::vec4& pixel : image.pixels())
                    for (int c = 0; c < 3; ++c)
                        ASSERT_NEAR(pixel[c], expected[c], 2e-5)
                            << to_string(classification) << " " << to_string(filter) << " jitter " << jitter;
            }
}

// ---- Empty-space skipping and early termination ---------------------------------------------------------------

struct Configuration {
    Classification classification;
    const char* function;  // "1d", "isovalue", "regions", "2d"
};

Scene engine_scene(const Configuration& configuration, Filter filter, bool shaded) {
    Scene scene;
    scene.volume = make_volume("engine_like", {64, 64, 28});
    const std::string function = configuration.function;
    if (function == "1d") {
        scene.transfer_function.points = {
            {0, {0, 0, 0}, 0}, {70, {0.8, 0.5, 0.3}, 0.0}, {110, {0.8, 0.5, 0.3}, 0.2}, {200, {0.7, 0.8, 1.0}, 0.9}};
    } else if (function == "isovalue") {
        scene.transfer_function_2d =
            IsovalueContours{{{105.0, {0.9, 0.6, 0.4}, 0.6, 1.5}, {200.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
    } else if (function == "regions") {
        scene.transfer_function_2d = RegionBoundaries{{{0.0, {0, 0, 0}, 0.0},
                                                       {60.0, {0, 0, 0}, 0.0},
                                                       {110.0, {0.9, 0.6, 0.4}, 0.5},
                                                       {220.0, {0.7, 0.8, 1.0}, 1.0}}};
    } else {
        Widget2D housing{Widget2D::Shape::triangle, {90.0, 130.0}, {0.0, 60.0}, {0.9, 0.6, 0.4}, 0.5};
        Widget2D liner{Widget2D::Shape::rectangle, {180.0, 255.0}, {0.0, 200.0}, {0.7, 0.8, 1.0}, 0.9};
        scene.transfer_function_2d = Widgets2D{{housing, liner}};
    }
    scene.classification = configuration.classification;
    scene.filter = filter;
    if (shaded) scene.shading = PhongShading{};
    scene.image = {48, 40, {0.05, 0.05, 0.1}};
    scene.camera = front_camera(*scene.volume);
    return scene;
}

const Configuration configurations[] = {
    {Classification::post, "1d"},     {Classification::post, "isovalue"},    {Classification::post, "regions"},
    {Classification::post, "2d"},     {Classification::pre, "1d"},           {Classification::pre, "isovalue"},
    {Classification::pre, "regions"}, {Classification::pre, "2d"},           {Classification::pre_grey, "1d"},
    {Classification::pre_grey, "2d"}, {Classification::preintegrated, "1d"},
};

TEST(EmptySpaceSkipping, LeavesTheImageBitIdentical) {
    for (const Configuration& configuration : configurations)
        for (Filter filter : all_filters)
            for (bool jitter : {false, true}) {
                Scene scene = engine_scene(configuration, filter, true);
                scene.sampling.jitter = jitter;
                scene.sampling.empty_space_skipping = false;
                RenderStats plain_stats, skipping_stats;
                const Image plain = render_cpu(scene, {}, &plain_stats);
                scene.sampling.empty_space_skipping = true;
                const Image skipping = render_cpu(scene, {}, &skipping_stats);
                const std::string what = std::string(to_string(configuration.classification)) + " " +
                                         configuration.function + " " + std::string(to_string(filter)) +
                                         (jitter ? " jitter" : "");
                EXPECT_TRUE(identical(plain, skipping)) << what << ": max diff " << max_abs_difference(plain, skipping);
                EXPECT_GT(skipping_stats.samples_skipped, 0u) << what;
                EXPECT_EQ(plain_stats.samples_skipped, 0u) << what;
                EXPECT_LT(skipping_stats.samples, plain_stats.samples) << what;
                EXPECT_TRUE(finite_unit(skipping)) << what;
            }
}

TEST(EarlyTermination, StaysWithinTheThresholdOfTheFullIntegral) {
    // A ray stopped at opacity A leaves out at most (1 - A) of the light behind it, so the image is within
    // 1 - threshold of the full integral: 0.01 at the default 0.99 (measured on the bundled scenes: 0.009-0.010),
    // and within 1/255 for a threshold of 1 - 1/255.
    for (const Configuration& configuration : configurations) {
        Scene scene = engine_scene(configuration, Filter::trilinear, true);
        scene.sampling.early_termination = 1.0;
        RenderStats full_stats, cut_stats;
        const Image full = render_cpu(scene, {}, &full_stats);
        for (double threshold : {0.99, 1.0 - 1.0 / 255.0}) {
            scene.sampling.early_termination = threshold;
            const Image cut = render_cpu(scene, {}, &cut_stats);
            EXPECT_LE(max_abs_difference(full, cut), 1.0 - threshold + 1e-6)
                << to_string(configuration.classification) << " threshold " << threshold;
            EXPECT_LT(cut_stats.samples + cut_stats.samples_skipped, full_stats.samples + full_stats.samples_skipped);
            EXPECT_GT(cut_stats.rays_terminated_early, 0u);
        }
        EXPECT_EQ(full_stats.rays_terminated_early, 0u);
    }
}

// ---- Pre-integration and convergence --------------------------------------------------------------------------

Scene spike_scene(Classification classification, double step) {
    // A ramp along x (0..255) seen along x, with a one-value-wide opacity spike: a step of one voxel jumps over
    // it with point sampling; pre-integration integrates it.
    Scene scene;
    scene.volume = make_volume("ramp", {64, 8, 8}, ScalarType::float32);
    scene.transfer_function.points = {{0, {1, 1, 1}, 0.0},
                                      {100.0, {1, 1, 1}, 0.0},
                                      {100.5, {1.0, 0.3, 0.1}, 0.8},
                                      {101.0, {1, 1, 1}, 0.0},
                                      {255, {1, 1, 1}, 0.0}};
    scene.classification = classification;
    scene.sampling = {step, 1.0, true, false};
    scene.image = {9, 7, {0, 0, 0}};
    Camera camera;
    camera.position = {-30.0, 3.5, 3.5};
    camera.look_at = {0.0, 3.5, 3.5};
    camera.up = {0.0, 0.0, 1.0};
    camera.height = 6.0;
    scene.camera = camera;
    return scene;
}

TEST(Preintegration, BeatsPostClassificationOnANarrowSpike) {
    // Samples at whole voxels see ramp values 97.1 and 101.2 on either side of the spike at 100.5: point sampling
    // misses it entirely, the pre-integrated segment between them contains it.
    Scene reference_scene = spike_scene(Classification::post, 1.0 / 64.0);
    const Image reference = render_cpu(reference_scene);
    const Image post = render_cpu(spike_scene(Classification::post, 1.0));
    const Image preintegrated = render_cpu(spike_scene(Classification::preintegrated, 1.0));
    const double post_error = rmse(post, reference), preintegrated_error = rmse(preintegrated, reference);
    RecordProperty("post_rmse", std::to_string(post_error));
    RecordProperty("preintegrated_rmse", std::to_string(preintegrated_error));
    EXPECT_LT(preintegrated_error, 0.5 * post_error)
        << "post " << post_error << " preintegrated " << preintegrated_error;
    EXPECT_GT(reference.at(4, 3).a, 0.1f) << "the converged image must see the spike";
}

// Issue 14, at the default table size (256 entries, one value apart on this ramp): a one-value-wide spike placed
// anywhere between entries, pre-integrated at step 1 voxel, against the brute-force integral of the transfer
// function along each pixel's ray, computed here in double by the midpoint rule from the ramp's closed form
// s(x) = 255 x / 63 (trilinear reconstruction of a linear ramp is exact) over the ray's chord (clipped here).
// Rays at 75 degrees to the ramp change the scalar by ~1 value per step, so nearest-entry look-ups quantise a
// segment's span by up to its whole length (they erred 0.2 here); the target is 0.005.
TEST(Preintegration, MeetsTheBruteForceIntegralOnSpikesAnywhereBetweenEntries) {
    double worst = 0.0;
    for (double offset : {0.0, 0.13, 0.37, 0.5, 0.81}) {
        Scene scene = spike_scene(Classification::preintegrated, 1.0);
        scene.volume = make_volume("ramp", {64, 8, 64}, ScalarType::float32);
        for (TransferFunctionPoint& point : scene.transfer_function.points)
            if (point.value > 99.0 && point.value < 102.0) point.value += offset;
        const double angle = 75.0 * std::acos(-1.0) / 180.0;
        const glm::dvec3 direction(std::cos(angle), 0.0, std::sin(angle)), centre(31.5, 3.5, 31.5);
        Camera camera;
        camera.position = centre - 100.0 * direction;
        camera.look_at = centre;
        camera.up = {0.0, 1.0, 0.0};
        camera.height = 6.0;
        scene.camera = camera;
        scene.image = {24, 7, {0, 0, 0}};
        const Image image = render_cpu(scene);
        const CameraRays rays(camera, scene.image.width, scene.image.height);
        for (int y = 1; y + 1 < image.height(); ++y)
            for (int x = 0; x < image.width(); ++x) {
                const Ray ray = rays.pixel_ray(x, y);
                double t0 = 0.0, t1 = 1e300;  // the chord through [0,63] x [0,7] x [0,63]
                const glm::dvec3 hi(63.0, 7.0, 63.0);
                for (int axis = 0; axis < 3; ++axis) {
                    if (ray.direction[axis] == 0.0) continue;
                    double a = (0.0 - ray.origin[axis]) / ray.direction[axis];
                    double b = (hi[axis] - ray.origin[axis]) / ray.direction[axis];
                    t0 = std::max(t0, std::min(a, b));
                    t1 = std::min(t1, std::max(a, b));
                }
                if (!(t1 > t0)) continue;
                const int steps = 20000;
                const double dt = (t1 - t0) / steps;
                double transmittance = 1.0;
                glm::dvec3 colour(0.0);
                for (int i = 0; i < steps; ++i) {
                    const double px = ray.origin.x + ray.direction.x * (t0 + (i + 0.5) * dt);
                    const glm::dvec4 sample = scene.transfer_function.evaluate(255.0 * px / 63.0);
                    const double attenuation = std::pow(1.0 - sample.a, dt);
                    colour += transmittance * glm::dvec3(sample) * (1.0 - attenuation);
                    transmittance *= attenuation;
                }
                for (int c = 0; c < 3; ++c) {
                    const double error = std::abs(image.at(x, y)[c] - colour[c]);
                    worst = std::max(worst, error);
                    ASSERT_LE(error, 0.005) << "spike offset " << offset << " pixel " << x << "," << y << " channel "
                                            << c << ": " << image.at(x, y)[c] << " for " << colour[c];
                }
            }
    }
    RecordProperty("max_abs_error", std::to_string(worst));
    std::cout << "pre-integrated at step 1 against the brute-force integral: max abs error " << worst << "\n";
}

TEST(Convergence, PostClassifiedErrorFallsAsTheStepShrinks) {
    Scene scene;
    scene.volume = make_volume("marschner_lobb", {41, 41, 41});
    scene.transfer_function.points = {
        {0, {1, 1, 1}, 0.0}, {110, {1, 1, 1}, 0.0}, {128, {1.0, 0.8, 0.6}, 0.6}, {150, {1, 1, 1}, 0.0}};
    scene.shading = PhongShading{};
    scene.image = {40, 40, {0, 0, 0}};
    scene.camera = OrbitView{20.0, 30.0, 1.0};
    scene.sampling = {1.0 / 64.0, 1.0, true, false};
    const Image reference = render_cpu(scene);
    double previous = 1e9;
    for (double step : {2.0, 1.0, 0.5, 0.25, 0.125}) {
        scene.sampling.step = step;
        const double error = rmse(render_cpu(scene), reference);
        RecordProperty("rmse_step_" + std::to_string(step), std::to_string(error));
        EXPECT_LT(error, previous) << "step " << step;
        previous = error;
    }
    EXPECT_LT(previous, 0.01);
}

// ---- Stability -------------------------------------------------------------------------------------------------

TEST(Stability, ExtremeStepsAndOpacitiesStayFinite) {
    for (Classification classification : all_classifications)
        for (double step : {1e-4, 50.0})
            for (double alpha : {0.0, 1.0}) {
                Scene scene;
                scene.volume = make_volume("sphere", {9, 9, 9});
                scene.transfer_function.points = {{0, {1, 0.5, 0.2}, alpha}, {255, {0.2, 0.5, 1}, alpha}};
                scene.classification = classification;
                scene.shading = PhongShading{};
                scene.sampling.step = step;
                scene.image = {12, 10, {0.3, 0.3, 0.3}};
                scene.camera = OrbitView{30.0, 30.0, 1.0};
                const Image image = render_cpu(scene);
                const std::string what = std::string(to_string(classification)) + " step " + std::to_string(step) +
                                         " alpha " + std::to_string(alpha);
                EXPECT_TRUE(finite_unit(image)) << what;
                if (alpha == 0.0) {
                    for (const glm::vec4& pixel : image.pixels()) {
                        ASSERT_EQ(pixel, glm::vec4(0.3f, 0.3f, 0.3f, 0.0f));
                    }
                }
                if (alpha == 1.0) {
                    EXPECT_EQ(image.at(6, 5).a, 1.0f) << what;  // the centre ray hits
                }
            }
}

TEST(Stability, ConstantVolumeUnderPhongAndGradientTransferFunctions) {
    // Zero gradients everywhere: Phong, isovalue contours and region boundaries must stay finite; an isovalue
    // contour exactly at the constant value is fully opaque-per-unit there (alpha_v), elsewhere zero.
    Scene scene;
    GeneratorOptions options;
    options.dims = {8, 8, 8};
    options.value = 50.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.shading = PhongShading{};
    scene.image = {10, 10, {0.1, 0.2, 0.3}};
    scene.camera = OrbitView{10.0, 10.0, 1.0};
    for (Classification classification : {Classification::pre, Classification::pre_grey, Classification::post}) {
        scene.classification = classification;
        scene.transfer_function_2d = IsovalueContours{{{50.0, {1, 1, 1}, 0.5, 1.0}}};
        const Image on_value = render_cpu(scene);
        EXPECT_TRUE(finite_unit(on_value)) << "isovalue at the value";
        EXPECT_GT(on_value.at(5, 5).a, 0.5f);
        scene.transfer_function_2d = IsovalueContours{{{60.0, {1, 1, 1}, 0.5, 1.0}}};
        const Image off_value = render_cpu(scene);
        EXPECT_EQ(off_value.at(5, 5).a, 0.0f);
        scene.transfer_function_2d = RegionBoundaries{{{0.0, {1, 0, 0}, 0.2}, {100.0, {0, 1, 0}, 0.9}}};
        const Image regions = render_cpu(scene);
        EXPECT_TRUE(finite_unit(regions)) << "region boundaries";
        EXPECT_EQ(regions.at(5, 5).a, 0.0f) << "no gradient, no boundary";
        scene.transfer_function_2d.reset();
        scene.transfer_function.points = {{0, {1, 1, 1}, 0.3}};
        EXPECT_TRUE(finite_unit(render_cpu(scene))) << "phong on zero gradients";
    }
}

TEST(Configuration, UnsupportedCombinationsAreErrors) {
    Scene scene = engine_scene({Classification::preintegrated, "2d"}, Filter::trilinear, false);
    EXPECT_THROW(CpuRaycaster{scene}, Error);
}

}  // namespace
}  // namespace volren
