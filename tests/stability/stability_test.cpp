// The numerical stability suite: every renderer and pipeline, on each hard case, produces finite pixels with every
// channel in [0,1], and meets the closed form where one is known (constant volumes: c(1-T) + bg T,
// T = (1-alpha)^(L/d), L the ray's chord computed here independently by Liang-Barsky clipping).
//
// Renderers: the CPU raycaster with pre, pre_grey, post and preintegrated classification; gl2d (post), gl3d and
// glray (post, preintegrated) when a GL 4.5 context exists (otherwise those configurations are skipped, reported
// once). glray marches the CPU's lattice and is held to the CPU's closed-form bounds.

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/image_checks.h"

#include <volren/error.h>
#include <volren/generators.h>
#include <volren/raycaster.h>
#if VOLREN_WITH_GL
#include <volren/gl_context.h>
#include <volren/gl_renderer.h>
#endif

namespace volren {
namespace {

struct Configuration {
    std::string renderer;
    Classification classification;
    std::string name() const { return renderer + "/" + std::string(to_string(classification)); }
};

const std::vector<Configuration>& configurations() {
    static const std::vector<Configuration> all = {
        {"cpu", Classification::pre},  {"cpu", Classification::pre_grey}, {"cpu", Classification::post},
        {"cpu", Classification::preintegrated}, {"gl2d", Classification::post}, {"gl3d", Classification::post},
        {"gl3d", Classification::preintegrated}, {"glray", Classification::post},
        {"glray", Classification::preintegrated}};
    return all;
}

#if VOLREN_WITH_GL
GlContext* gl_context() {
    static std::unique_ptr<GlContext> context = [] {
        try {
            return create_gl_context();
        } catch (const Error& e) {
            std::printf("stability: GL configurations skipped: %s\n", e.what());
            return std::unique_ptr<GlContext>();
        }
    }();
    return context.get();
}
#endif

/// Renders with a configuration; nullopt when the configuration is not available here (no GL context) or does
/// not support the scene (a 2D transfer function on gl2d or preintegrated).
std::optional<Image> render_with(Scene scene, const Configuration& configuration) {
    scene.renderer = configuration.renderer;
    scene.classification = configuration.classification;
    if (scene.transfer_function_2d &&
        (configuration.renderer == "gl2d" || configuration.classification == Classification::preintegrated))
        return std::nullopt;
    if (configuration.renderer == "cpu") return render_cpu(scene);
#if VOLREN_WITH_GL
    GlContext* context = gl_context();
    if (!context) return std::nullopt;
    GlRenderer renderer(scene, *context);
    return renderer.render(resolve_camera(scene), scene.image);
#else
    return std::nullopt;
#endif
}

using test::chord_length;
using test::finite_unit;

/// Largest deviation from the constant-volume closed form over the image.
double closed_form_error(const Scene& scene, const Image& image, glm::dvec3 colour, double alpha) {
    const CameraRays rays(resolve_camera(scene), scene.image.width, scene.image.height);
    double worst = 0.0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const Ray ray = rays.pixel_ray(x, y);
            const double chord =
                chord_length(ray.origin, ray.direction, scene.volume->bounds_min(), scene.volume->bounds_max());
            const double transmittance =
                alpha >= 1.0 ? (chord > 0.0 ? 0.0 : 1.0)
                             : std::pow(1.0 - alpha, chord / scene.transfer_function.opacity_unit_distance);
            const glm::dvec3 expected = colour * (1.0 - transmittance) + scene.image.background * transmittance;
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(image.at(x, y)[c] - expected[c]));
        }
    return worst;
}

Scene constant_scene(glm::ivec3 dims, glm::dvec3 spacing, glm::dvec3 origin, double alpha,
                     glm::dvec3 colour = {0.9, 0.5, 0.1}) {
    Scene scene;
    GeneratorOptions options;
    options.dims = dims;
    options.spacing = spacing;
    options.origin = origin;
    options.value = 100.0;
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, colour, alpha}, {255.0, colour, alpha}};
    scene.sampling.early_termination = 1.0;
    scene.image = {16, 12, {0.2, 0.4, 0.9}};
    return scene;
}

Camera ortho(glm::dvec3 position, glm::dvec3 look_at, glm::dvec3 up, double height) {
    Camera camera;
    camera.position = position;
    camera.look_at = look_at;
    camera.up = up;
    camera.height = height;
    return camera;
}

Camera perspective(glm::dvec3 position, glm::dvec3 look_at, glm::dvec3 up, double fov_y) {
    Camera camera;
    camera.projection = Projection::perspective;
    camera.position = position;
    camera.look_at = look_at;
    camera.up = up;
    camera.fov_y = fov_y;
    return camera;
}

/// Every configuration renders the scene finite and in [0,1]; CPU pipelines also meet the closed form within
/// cpu_bound when one is given, GL ones within gl_bound (one slice's opacity, as slices need not start at a face).
void check_all(const std::string& what, const Scene& scene, std::optional<double> cpu_bound = std::nullopt,
               std::optional<double> gl_bound = std::nullopt, glm::dvec3 colour = {0.9, 0.5, 0.1},
               double alpha = 0.05) {
    for (const Configuration& configuration : configurations()) {
        std::optional<Image> image;
        try {
            image = render_with(scene, configuration);
        } catch (const Error& e) {
            ADD_FAILURE() << what << " " << configuration.name() << ": " << e.what();
            continue;
        }
        if (!image) continue;
        EXPECT_TRUE(finite_unit(*image)) << what << " " << configuration.name();
        const bool cpu = configuration.renderer == "cpu";
        // glray marches the CPU's lattice: it is held to the CPU's bound, not the slicers'.
        const std::optional<double> bound = cpu || configuration.renderer == "glray" ? cpu_bound : gl_bound;
        if (bound) {
            // pre_grey composites the luminance of the colour.
            const glm::dvec3 expected_colour =
                configuration.classification == Classification::pre_grey && cpu
                    ? glm::dvec3(0.2126 * colour.r + 0.7152 * colour.g + 0.0722 * colour.b)
                    : colour;
            EXPECT_LE(closed_form_error(scene, *image, expected_colour, alpha), *bound)
                << what << " " << configuration.name();
        }
    }
}

// ---- Geometry -------------------------------------------------------------------------------------------------

TEST(Stability, RaysExactlyParallelToAndOnFaces) {
    // 8 x 8 pixels of an 8-wide orthographic view centred on x = 3.5: the pixel centres sit exactly on x = 0 and
    // x = 7 (the faces) and every integer in between; rays along -z.
    Scene scene = constant_scene({8, 8, 8}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.image = {8, 8, {0.2, 0.4, 0.9}};
    scene.camera = ortho({3.5, 3.5, 50.0}, {3.5, 3.5, 0.0}, {0, 1, 0}, 8.0);
    // GL rasterisation's fill rule leaves out pixel centres lying exactly on the right and top edges of a slice
    // (a sliver of zero width), where the closed box of the CPU includes them: GL is checked for finiteness only.
    check_all("parallel to faces", scene, 1e-4);
}

TEST(Stability, RaysGrazingAnEdgeAndACorner) {
    // A 45-degree view in the xy plane whose middle pixel column passes exactly through the edge x = y = 0 line's
    // neighbourhood, and a view down the body diagonal through two corners.
    Scene scene = constant_scene({8, 8, 8}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.camera = ortho({-20.0, -20.0, 3.5}, {0.0, 0.0, 3.5}, {0, 0, 1}, 12.0);
    check_all("grazing an edge", scene, 1e-4);
    scene.camera = ortho({-20.0, -20.0, -20.0}, {0.0, 0.0, 0.0}, {0, 0, 1}, 16.0);
    check_all("through a corner", scene, 1e-4);
}

TEST(Stability, CameraOnAFaceAndInsideTheVolume) {
    Scene scene = constant_scene({9, 9, 9}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.camera = perspective({4.0, 0.0, 4.0}, {4.0, 8.0, 4.0}, {0, 0, 1}, 60.0);
    check_all("camera on a face", scene, 1e-4);
    scene.camera = perspective({4.0, 3.0, 4.5}, {8.0, 8.0, 4.5}, {0, 0, 1}, 90.0);
    check_all("camera inside", scene, 1e-4);
    scene.camera = ortho({4.0, 4.0, 4.0}, {4.0, 4.0, 0.0}, {0, 1, 0}, 6.0);
    check_all("orthographic plane inside", scene, 1e-4);
}

TEST(Stability, ViewsAtExactAnglesAndEitherSideOfTheStackSwitch) {
    Scene scene = constant_scene({10, 8, 6}, {1, 1, 1}, {0, 0, 0}, 0.05);
    for (double azimuth : {0.0, 45.0, 90.0, 44.999, 45.001, 180.0, 270.0})
        for (double elevation : {0.0, 45.0, 90.0, -90.0}) {
            scene.camera = OrbitView{azimuth, elevation, 1.0};
            check_all("azimuth " + std::to_string(azimuth) + " elevation " + std::to_string(elevation), scene, 1e-4);
        }
}

// ---- Dims, spacing, origin ---------------------------------------------------------------------------------

TEST(Stability, DegenerateDims) {
    for (glm::ivec3 dims : {glm::ivec3(1, 1, 1), glm::ivec3(1, 9, 9), glm::ivec3(2, 2, 2), glm::ivec3(9, 9, 1),
                            glm::ivec3(9, 1, 9)}) {
        Scene scene = constant_scene(dims, {1, 1, 1}, {0, 0, 0}, 0.3);
        scene.camera = OrbitView{30.0, 20.0, 1.0};
        check_all("dims " + std::to_string(dims.x) + "x" + std::to_string(dims.y) + "x" + std::to_string(dims.z),
                  scene, 1e-4, std::nullopt, {0.9, 0.5, 0.1}, 0.3);
    }
}

TEST(Stability, ExtremeSpacingAndAFarOrigin) {
    Scene scene = constant_scene({12, 10, 8}, {0.01, 1.0, 10.0}, {0, 0, 0}, 0.05);
    scene.transfer_function.opacity_unit_distance = 5.0;
    scene.sampling.step = 10.0;  // in units of the 0.01 spacing: 0.1 world units
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    check_all("spacing 0.01 x 1 x 10", scene, 1e-4);
    Scene far = constant_scene({10, 10, 10}, {1, 1, 1}, {1e6, -1e6, 1e6}, 0.05);
    far.camera = OrbitView{30.0, 20.0, 1.0};
    check_all("origin 1e6", far, 1e-4);
}

// ---- Values ---------------------------------------------------------------------------------------------------

TEST(Stability, ValueRanges) {
    // uint16 data using only 0..3.
    Scene scene;
    auto small = std::make_shared<Volume>(glm::ivec3(8, 8, 8), ScalarType::uint16);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) small->set_value(i, j, k, (i + j + k) % 4);
    scene.volume = small;
    scene.transfer_function.points = {{0, {0, 0, 0}, 0}, {2, {1, 0.5, 0}, 0.3}, {3, {1, 1, 1}, 0.9}};
    scene.shading = PhongShading{};
    scene.image = {16, 12, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    check_all("uint16 0..3", scene);
    // float32 spanning 1e-30..1e30, with NaN and Inf voxels.
    auto wide = std::make_shared<Volume>(glm::ivec3(8, 8, 8), ScalarType::float32);
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i) {
                double v = std::pow(10.0, -30.0 + 60.0 * i / 7.0);
                if (j == 3 && k == 3) v = std::numeric_limits<double>::quiet_NaN();
                if (j == 5 && k == 2) v = std::numeric_limits<double>::infinity();
                if (j == 1 && k == 6) v = -std::numeric_limits<double>::infinity();
                wide->set_value(i, j, k, v);
            }
    scene.volume = wide;
    scene.transfer_function.points = {{0, {0, 0, 1}, 0.1}, {1e29, {1, 0, 0}, 0.5}, {1e30, {1, 1, 1}, 1.0}};
    check_all("float 1e-30..1e30 with NaN/Inf", scene);
}

// ---- Sampling and transfer functions ---------------------------------------------------------------------------

TEST(Stability, ExtremeStepsAndOpacityUnitDistances) {
    Scene scene = constant_scene({5, 5, 5}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.image = {6, 5, {0.2, 0.4, 0.9}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    for (double step : {1e-4, 1e-2, 100.0}) {
        scene.sampling.step = step;
        // A step of 100 voxels leaves one (shortened) segment per ray: still the exact chord.
        check_all("step " + std::to_string(step), scene, 1e-4);
    }
    scene.sampling.step = 0.5;
    for (double unit : {1e-6, 1e6}) {
        scene.transfer_function.opacity_unit_distance = unit;
        check_all("opacity_unit_distance " + std::to_string(unit), scene, 1e-4);
    }
}

TEST(Stability, OpacityExactlyZeroAndOne) {
    for (double alpha : {0.0, 1.0}) {
        Scene scene = constant_scene({6, 6, 6}, {1, 1, 1}, {0, 0, 0}, alpha);
        scene.camera = OrbitView{30.0, 20.0, 1.0};
        scene.shading = PhongShading{};
        // Shading changes the colour: only the opacity (background weight) has a closed form; alpha 0 leaves
        // exactly the background, which the bound 0 would check if shading were off, so check it unshaded too.
        check_all("alpha " + std::to_string(alpha) + " shaded", scene);
        scene.shading.reset();
        check_all("alpha " + std::to_string(alpha), scene, 1e-4, alpha == 0.0 ? std::optional<double>(1e-6) : std::nullopt,
                  {0.9, 0.5, 0.1}, alpha);
    }
}

TEST(Stability, StepPointsAndPointsOutsideTheDataRange) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {16, 16, 16};
    scene.volume = std::make_shared<const Volume>(generate("sphere", options));
    scene.transfer_function.points = {{-1000, {1, 0, 0}, 0.0}, {128, {1, 0, 0}, 0.0}, {128, {1, 1, 1}, 0.7},
                                      {5000, {0, 0, 1}, 1.0}};
    scene.shading = PhongShading{};
    scene.image = {16, 12, {0.1, 0.1, 0.1}};
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    check_all("step at 128, points outside", scene);
    scene.transfer_function.points = {{300, {1, 1, 1}, 0.5}, {400, {1, 1, 1}, 0.9}};  // entirely above the data
    check_all("all points above the data", scene);
}

TEST(Stability, ZeroGradientsAndPreintegrationEdgeCases) {
    // A constant volume: zero gradients everywhere, and every pre-integrated segment has front == back.
    Scene scene = constant_scene({8, 8, 8}, {1, 1, 1}, {0, 0, 0}, 0.05);
    scene.camera = OrbitView{30.0, 20.0, 1.0};
    check_all("front == back", scene, 1e-4);
    scene.shading = PhongShading{};
    check_all("phong on zero gradients", scene);
    scene.transfer_function_2d = IsovalueContours{{{100.0, {1, 1, 1}, 0.5, 1.0}}};
    check_all("isovalue contour at the value with zero gradients", scene);
    scene.transfer_function_2d = RegionBoundaries{{{0.0, {1, 0, 0}, 0.2}, {200.0, {0, 1, 0}, 0.9}}};
    check_all("region boundaries with zero gradients", scene);
    // A transfer function spike one table entry wide on a ramp.
    Scene spike;
    GeneratorOptions options;
    options.dims = {32, 8, 8};
    options.type = ScalarType::float32;
    spike.volume = std::make_shared<const Volume>(generate("ramp", options));
    spike.transfer_function.points = {{0, {1, 1, 1}, 0}, {127.5, {1, 1, 1}, 0}, {127.51, {1, 0.2, 0.1}, 1.0},
                                      {127.52, {1, 1, 1}, 0}};
    spike.preintegration.resolution = 64;
    spike.image = {12, 8, {0, 0, 0}};
    spike.camera = OrbitView{90.0, 0.0, 1.0};
    check_all("one-entry spike", spike);
}

// ---- Accumulation -----------------------------------------------------------------------------------------------

TEST(Stability, TenThousandFaintSamplesMatchTheClosedForm) {
    // 10,000 samples of opacity 1e-4 each: 1 - (1 - 1e-4)^10000 = 0.632139. The CPU composites in float;
    // its accumulated error over 10,000 samples is stated by this bound, 1e-5.
    Scene scene;
    GeneratorOptions options;
    options.dims = {2, 2, 1001};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 1e-4}};
    scene.transfer_function.opacity_unit_distance = 0.1;
    scene.sampling = {0.1, 1.0, true, false};
    scene.image = {1, 1, {0, 0, 0}};
    scene.camera = ortho({0.5, 0.5, 5000.0}, {0.5, 0.5, 0.0}, {0, 1, 0}, 0.5);
    const double expected = 1.0 - std::pow(1.0 - 1e-4, 10000.0);
    for (Classification classification : {Classification::pre, Classification::post, Classification::preintegrated}) {
        scene.classification = classification;
        RenderStats stats;
        const Image image = render_cpu(scene, {}, &stats);
        EXPECT_EQ(stats.samples, 10000u) << to_string(classification);
        EXPECT_NEAR(image.at(0, 0).r, expected, 1e-5) << to_string(classification);
        EXPECT_NEAR(image.at(0, 0).a, expected, 1e-5) << to_string(classification);
        RecordProperty(std::string("cpu_error_") + std::string(to_string(classification)),
                       std::to_string(std::abs(image.at(0, 0).r - expected)));
    }
#if VOLREN_WITH_GL
    if (GlContext* context = gl_context()) {
        // The GL 8-bit framebuffer on the same case: measured and reported (docs/gl-backend.md), not bounded.
        scene.renderer = "gl3d";
        scene.classification = Classification::post;
        for (auto format : {GlOptions::Framebuffer::rgba8, GlOptions::Framebuffer::rgba32f}) {
            scene.gl.framebuffer = format;
            GlRenderer renderer(scene, *context);
            const Image image = renderer.render(resolve_camera(scene), scene.image);
            const double error = std::abs(image.at(0, 0).r - expected);
            std::printf("accumulation: gl3d %s error %.6f\n", std::string(to_string(format)).c_str(), error);
            RecordProperty(std::string("gl3d_error_") + std::string(to_string(format)), std::to_string(error));
            EXPECT_TRUE(finite_unit(image));
        }
        // glray composites in the shader, in float like the CPU: held to the CPU's bound, with the same samples.
        scene.renderer = "glray";
        scene.gl.framebuffer = GlOptions::Framebuffer::rgba32f;
        for (Classification classification : {Classification::post, Classification::preintegrated}) {
            scene.classification = classification;
            GlRenderer renderer(scene, *context);
            RenderStats stats;
            const Image image = renderer.render(resolve_camera(scene), scene.image, &stats);
            EXPECT_EQ(stats.samples, 10000u) << "glray " << to_string(classification);
            EXPECT_NEAR(image.at(0, 0).r, expected, 1e-5) << "glray " << to_string(classification);
            EXPECT_NEAR(image.at(0, 0).a, expected, 1e-5) << "glray " << to_string(classification);
        }
    }
#endif
}

} // namespace
} // namespace volren
