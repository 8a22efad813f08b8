// glray, the GPU raycaster, against the CPU raycaster (same lattice, tables, shading and compositing, so the two
// must agree to float rounding and texture filtering) and known answers. Needs a GL 4.5 context (EGL or OSMesa):
// without one every test is skipped, which ctest reports as skipped (SKIP_REGULAR_EXPRESSION), not passed.

#include <volren/gl/renderer.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "support/gl_context_test.h"
#include "support/image_checks.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>

namespace volren {
namespace {

using test::finite_unit;
using test::rmse;

using test::context_or_skip;
using test::max_abs_difference;

class GlRayTest : public test::GlContextTest {};

Image render_glray(const Scene& scene, GlContext& context, RenderStats* stats = nullptr,
                   GlFrameStats* gl_stats = nullptr) {
    GlRenderer renderer(scene, context);
    RenderStats frame;
    Image image = renderer.render(resolve_camera(scene), scene.image, {}, &frame);
    if (gl_stats) *gl_stats = frame.gl.value();
    if (stats) *stats = std::move(frame);
    return image;
}

Scene engine_scene() {
    Scene scene;
    GeneratorOptions options;
    options.dims = {96, 96, 42};
    scene.volume = std::make_shared<const Volume>(generate("engine_like", options));
    scene.transfer_function.points = {{0, {0, 0, 0}, 0},
                                      {60, {0.8, 0.5, 0.3}, 0.0},
                                      {100, {0.9, 0.6, 0.4}, 0.05},
                                      {150, {0.9, 0.6, 0.4}, 0.05},
                                      {200, {0.7, 0.8, 1.0}, 0.8}};
    scene.shading = PhongShading{};
    scene.image = {128, 128, {0.05, 0.05, 0.08}};
    scene.camera = OrbitView{30.0, 25.0, 1.2};
    scene.renderer = RendererKind::glray;
    return scene;
}

struct AgreementCase {
    const char* name;
    void (*configure)(Scene&);
    double max_rmse;  // float images, all channels; measured on llvmpipe with headroom (see below)
    double max_abs;
};

// What remains between glray and the CPU, and why: the GPU computes the ray lattice in float where the CPU uses
// double (a sample may move by ~1e-6 voxel, and a ray whose chord is close to a whole number of steps may take one
// sample more or less), and the texture unit's trilinear weights and the Sigg-Hadwiger B-spline's folded weights
// round differently from the CPU's arithmetic; both move a sample's value by a fraction of a table entry, so a
// few samples land on the neighbouring entry. The tables themselves are the CPU's, entry for entry. Measured
// (llvmpipe, rgba32f, 2026-12-13, printed by this test, the same under EGL and OSMesa): RMSE 1e-6 .. 4.3e-5 and
// largest channel error 0.0003 .. 0.0055 (edge pixels whose surface crossing moves by one table entry). Limits:
// RMSE 5e-4, over 10x the largest seen, and a largest error of 0.05 (a regression, a wrong normal, a shifted
// camera or lost samples, moves many pixels by more).
const AgreementCase agreement_cases[] = {
    {"post_1d_trilinear", [](Scene&) {}, 5e-4, 0.05},
    {"post_1d_perspective",
     [](Scene& s) {
         s.camera = OrbitView{-50.0, 40.0, 1.4, Projection::perspective, 35.0};
     },
     5e-4, 0.05},
    {"post_1d_nearest_unshaded",
     [](Scene& s) {
         s.filter = Filter::nearest;
         s.shading.reset();
     },
     5e-4, 0.05},
    {"post_1d_tricubic_bspline", [](Scene& s) { s.filter = Filter::tricubic_bspline; }, 5e-4, 0.05},
    {"post_isovalue_contours",
     [](Scene& s) {
         s.transfer_function_2d =
             IsovalueContours{{{60.0, {0.9, 0.6, 0.4}, 0.35, 1.5}, {170.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
     },
     5e-4, 0.05},
    {"post_region_boundaries",
     [](Scene& s) {
         s.transfer_function_2d = RegionBoundaries{
             {{60.0, {0.9, 0.6, 0.4}, 0.0}, {130.0, {0.9, 0.6, 0.4}, 0.4}, {200.0, {0.7, 0.8, 1.0}, 1.0}}};
     },
     5e-4, 0.05},
    {"preintegrated_1d", [](Scene& s) { s.classification = Classification::preintegrated; }, 5e-4, 0.05},
    {"preintegrated_bspline_step_2",
     [](Scene& s) {
         s.classification = Classification::preintegrated;
         s.filter = Filter::tricubic_bspline;
         s.sampling.step = 2.0;
     },
     5e-4, 0.05},
    {"post_jitter_early_termination",
     [](Scene& s) {
         s.sampling.jitter = true;
         s.sampling.early_termination = 0.9;
     },
     5e-4, 0.05},
};

class CpuAgreement : public ::testing::TestWithParam<std::tuple<AgreementCase, GlContextKind>> {};

TEST_P(CpuAgreement, GlrayImageAndSampleCountMatchTheCpu) {
    const auto& [c, kind] = GetParam();
    std::string reason;
    const auto context = context_or_skip(kind, reason);
    if (!context) GTEST_SKIP() << "no " << to_string(kind) << " context: " << reason;
    Scene scene = engine_scene();
    c.configure(scene);
    RenderStats cpu_stats, gl_stats;
    const Image cpu = render_cpu(scene, {}, &cpu_stats);
    GlFrameStats gl_details;
    const Image gl = render_glray(scene, *context, &gl_stats, &gl_details);
    EXPECT_TRUE(finite_unit(gl));
    const double error = rmse(cpu, gl), worst = max_abs_difference(cpu, gl);
    RecordProperty("rmse", std::to_string(error));
    RecordProperty("max_abs", std::to_string(worst));
    std::printf("%s on %s: RMSE %.6f, max %.4f against the CPU; samples %llu (CPU %llu), skipped %llu; %s\n", c.name,
                gl_details.context.c_str(), error, worst, static_cast<unsigned long long>(gl_stats.samples),
                static_cast<unsigned long long>(cpu_stats.samples),
                static_cast<unsigned long long>(gl_stats.samples_skipped), gl_details.variant.c_str());
    EXPECT_LE(error, c.max_rmse);
    EXPECT_LE(worst, c.max_abs);
    // The same lattice and the same macrocell leaps: the same rays, and the same samples taken and skipped up to
    // the few rays whose float chord rounds to one step more or less (0.1%).
    EXPECT_EQ(gl_stats.rays, cpu_stats.rays);
    EXPECT_NEAR(double(gl_stats.samples), double(cpu_stats.samples), 1e-3 * double(cpu_stats.samples));
    EXPECT_NEAR(double(gl_stats.samples_skipped), double(cpu_stats.samples_skipped),
                1e-3 * double(cpu_stats.samples_skipped));
    EXPECT_NEAR(double(gl_stats.rays_terminated_early), double(cpu_stats.rays_terminated_early),
                1e-2 * double(cpu_stats.rays) + 1.0);
}

INSTANTIATE_TEST_SUITE_P(Cases, CpuAgreement,
                         ::testing::Combine(::testing::ValuesIn(agreement_cases),
                                            ::testing::Values(GlContextKind::egl, GlContextKind::osmesa)),
                         [](const auto& info) {
                             return std::string(std::get<0>(info.param).name) + "_" +
                                    std::string(to_string(std::get<1>(info.param)));
                         });

TEST_F(GlRayTest, CameraInsideTheVolumeMatchesTheCpu) {
    // A perspective camera inside the engine block, looking across it: rays start at the eye (t_enter = 0).
    Scene scene = engine_scene();
    const glm::dvec3 lo = scene.volume->bounds_min(), hi = scene.volume->bounds_max();
    Camera camera;
    camera.projection = Projection::perspective;
    camera.position = lo + (hi - lo) * glm::dvec3(0.3, 0.35, 0.5);
    camera.look_at = lo + (hi - lo) * glm::dvec3(0.8, 0.7, 0.45);
    camera.up = {0, 0, 1};
    camera.fov_y = 70.0;
    scene.camera = camera;
    RenderStats cpu_stats, gl_stats;
    const Image cpu = render_cpu(scene, {}, &cpu_stats);
    const Image gl = render_glray(scene, *context_, &gl_stats);
    EXPECT_TRUE(finite_unit(gl));
    EXPECT_EQ(gl_stats.rays, std::uint64_t(scene.image.width) * scene.image.height) << "every ray starts inside";
    const double error = rmse(cpu, gl);
    std::printf("camera inside: RMSE %.6f, max %.4f\n", error, max_abs_difference(cpu, gl));
    EXPECT_LE(error, 1e-3);
    // Not empty: the interior is visible.
    double coverage = 0.0;
    for (const glm::vec4& pixel : gl.pixels())
        coverage += pixel.a;
    EXPECT_GT(coverage / double(gl.pixels().size()), 0.05);
}

TEST_F(GlRayTest, EmptySpaceSkippingLeavesTheImageUnchanged) {
    // Skipped samples are exactly those the table makes transparent: the image is bit-identical, the work less.
    for (Classification classification : {Classification::post, Classification::preintegrated}) {
        Scene scene = engine_scene();
        scene.classification = classification;
        RenderStats on, off;
        scene.sampling.empty_space_skipping = true;
        const Image skipping = render_glray(scene, *context_, &on);
        scene.sampling.empty_space_skipping = false;
        const Image full = render_glray(scene, *context_, &off);
        EXPECT_EQ(max_abs_difference(skipping, full), 0.0) << to_string(classification);
        EXPECT_GT(on.samples_skipped, 0u);
        EXPECT_EQ(off.samples_skipped, 0u);
        EXPECT_LT(double(on.samples), 0.7 * double(off.samples)) << to_string(classification);
        std::printf("%s: skipping takes %llu samples and skips %llu; without, %llu samples\n",
                    std::string(to_string(classification)).c_str(), static_cast<unsigned long long>(on.samples),
                    static_cast<unsigned long long>(on.samples_skipped), static_cast<unsigned long long>(off.samples));
    }
    // A 2D function: the macrocells then also bound the gradient magnitude.
    Scene scene = engine_scene();
    scene.transfer_function_2d = IsovalueContours{{{170.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
    RenderStats on;
    const Image skipping = render_glray(scene, *context_, &on);
    scene.sampling.empty_space_skipping = false;
    EXPECT_EQ(max_abs_difference(skipping, render_glray(scene, *context_)), 0.0);
    EXPECT_GT(on.samples_skipped, 0u);
}

TEST_F(GlRayTest, EarlyTerminationReducesWorkAndBarelyChangesTheImage) {
    Scene scene = engine_scene();
    scene.transfer_function.points.back().alpha = 1.0;  // opaque metal: most rays saturate
    RenderStats on, off;
    scene.sampling.early_termination = 0.95;
    const Image terminated = render_glray(scene, *context_, &on);
    scene.sampling.early_termination = 1.0;  // off
    const Image full = render_glray(scene, *context_, &off);
    EXPECT_GT(on.rays_terminated_early, 0u);
    EXPECT_EQ(off.rays_terminated_early, 0u);
    EXPECT_LT(double(on.samples), 0.9 * double(off.samples));
    // What is left out is behind 95% opacity: at most 5% of a pixel's colour.
    EXPECT_LE(max_abs_difference(terminated, full), 0.05 + 1e-6);
}

TEST_F(GlRayTest, ANewTransferFunctionReclassifiesTheMacrocells) {
    // A renderer given a new function renders what a new renderer for it renders, bit for bit: the tables are
    // rebuilt and the macrocells re-classified (here more of them become empty: only the metal stays visible).
    Scene first = engine_scene();
    Scene second = first;
    second.transfer_function.points = {{0, {0, 0, 0}, 0}, {170, {0.7, 0.8, 1.0}, 0.0}, {200, {0.7, 0.8, 1.0}, 0.8}};
    GlRenderer renderer(first, *context_);
    RenderStats before, after, fresh;
    renderer.render(resolve_camera(first), first.image, {}, &before);
    renderer.set_transfer_functions(second.transfer_function, std::nullopt, std::nullopt);
    const Image changed = renderer.render(resolve_camera(second), second.image, {}, &after);
    const Image expected = render_glray(second, *context_, &fresh);
    EXPECT_EQ(max_abs_difference(changed, expected), 0.0);
    EXPECT_EQ(after.samples, fresh.samples);
    EXPECT_EQ(after.samples_skipped, fresh.samples_skipped);
    EXPECT_GT(after.samples_skipped, before.samples_skipped);
    EXPECT_LT(rmse(changed, render_cpu(second)), 5e-4);
    // The same for a 2D function (summed-area counts) and for gl3d's tables.
    Scene contours = engine_scene();
    contours.transfer_function_2d = IsovalueContours{{{60.0, {0.9, 0.6, 0.4}, 0.35, 1.5}}};
    GlRenderer contour_renderer(contours, *context_);
    contours.transfer_function_2d = IsovalueContours{{{170.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
    contour_renderer.set_transfer_functions(contours.transfer_function, contours.transfer_function_2d, std::nullopt);
    EXPECT_EQ(max_abs_difference(contour_renderer.render(resolve_camera(contours), contours.image),
                                 render_glray(contours, *context_)),
              0.0);
    Scene slices = first;
    slices.renderer = RendererKind::gl3d;
    GlRenderer slicer(slices, *context_);
    slices.transfer_function = second.transfer_function;
    slicer.set_transfer_functions(slices.transfer_function, std::nullopt, std::nullopt);
    GlRenderer fresh_slicer(slices, *context_);
    EXPECT_EQ(max_abs_difference(slicer.render(resolve_camera(slices), slices.image),
                                 fresh_slicer.render(resolve_camera(slices), slices.image)),
              0.0);
    // A change of kind needs other shaders: an error, and the renderer keeps working as before.
    EXPECT_THROW(renderer.set_transfer_functions(first.transfer_function, contours.transfer_function_2d, std::nullopt),
                 Error);
    EXPECT_EQ(max_abs_difference(renderer.render(resolve_camera(second), second.image), expected), 0.0);
}

TEST_F(GlRayTest, ConstantVolumeMeetsTheClosedForm) {
    // Orthographic view along -z through a constant slab 39 voxels deep: c (1 - T) + bg T with T = (1 - alpha)^39,
    // exactly (the lattice covers the chord with a shortened last segment), up to float rounding.
    Scene scene;
    GeneratorOptions options;
    options.dims = {16, 16, 40};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    const glm::dvec3 colour(0.9, 0.5, 0.1), background(0.2, 0.4, 0.9);
    const double alpha = 0.05;
    scene.transfer_function.points = {{0.0, colour, alpha}};
    scene.sampling.early_termination = 1.0;
    scene.image = {16, 16, background};
    scene.renderer = RendererKind::glray;
    Camera camera;
    camera.position = {7.5, 7.5, 100.0};
    camera.look_at = {7.5, 7.5, 0.0};
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 10.0;
    scene.camera = camera;
    const double transmittance = std::pow(1.0 - alpha, 39.0);
    const glm::dvec3 expected = colour * (1.0 - transmittance) + background * transmittance;
    for (double step : {0.5, 0.37, 3.0}) {
        scene.sampling.step = step;
        for (bool jitter : {false, true}) {
            scene.sampling.jitter = jitter;
            const Image image = render_glray(scene, *context_);
            for (const glm::vec4& pixel : image.pixels())
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(pixel[c], expected[c], 2e-5) << "step " << step;
        }
    }
}

// llvmpipe ends any shader loop after 65535 iterations: a ray needing more samples would stop early and darken the
// image silently (65531 of 80000 samples measured through a 9^3 volume at step 1e-4). glray refuses such a view
// there, naming the key, and still renders one whose rays stay within the limit.
TEST_F(GlRayTest, RaysLongerThanLlvmpipesLoopLimitAreRefusedNamingTheStep) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {9, 9, 9};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 0.05}};
    scene.sampling.early_termination = 1.0;
    scene.image = {4, 4, {0, 0, 0}};
    scene.renderer = RendererKind::glray;
    Camera camera;
    camera.position = {4.0, 4.0, 100.0};
    camera.look_at = {4.0, 4.0, 0.0};
    camera.height = 2.0;
    scene.camera = camera;
    scene.sampling.step = 1e-4;  // 80,000 samples along the 8-voxel chord
    RenderStats stats;
    GlRenderer renderer(scene, *context_);
    try {
        (void)renderer.render(camera, scene.image, {}, &stats);
        if (stats.gl.value().gl_renderer.find("llvmpipe") != std::string::npos) ADD_FAILURE() << "llvmpipe must refuse";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("sampling.step:"), std::string::npos) << e.what();
    }
    scene.sampling.step = 1.5e-4;  // 53,333 samples: within the limit, and exact
    const Image image = render_glray(scene, *context_);
    const double expected = 1.0 - std::pow(0.95, 8.0);
    // 53,333 float compositing steps of opacity 9.6e-7 each: measured within 1e-4 (relative rounding 2e-4).
    for (const glm::vec4& pixel : image.pixels())
        ASSERT_NEAR(pixel.r, expected, 5e-4);
}

TEST_F(GlRayTest, JitterIsTheCpusPerPixelOffset) {
    Scene scene = engine_scene();
    scene.sampling.step = 2.0;  // coarse, so that the offset shows
    scene.sampling.jitter = true;
    const Image first = render_glray(scene, *context_);
    EXPECT_EQ(max_abs_difference(first, render_glray(scene, *context_)), 0.0) << "jitter is deterministic";
    scene.sampling.jitter = false;
    const Image plain = render_glray(scene, *context_);
    EXPECT_GT(rmse(first, plain), 5e-3) << "jitter moves the samples";
    scene.sampling.jitter = true;
    EXPECT_LT(rmse(first, render_cpu(scene)), 1e-3) << "the same offsets as the CPU";
}

TEST_F(GlRayTest, StatsNameTheVariant) {
    Scene scene = engine_scene();
    scene.filter = Filter::tricubic_bspline;
    scene.classification = Classification::preintegrated;
    GlFrameStats gl_stats;
    RenderStats stats;
    render_glray(scene, *context_, &stats, &gl_stats);
    EXPECT_EQ(gl_stats.variant, "preintegrated 1d tricubic_bspline phong skipping early-termination");
    EXPECT_GT(stats.seconds, 0.0);
    EXPECT_EQ(gl_stats.slices_drawn, 0);
    EXPECT_FALSE(gl_stats.gl_renderer.empty());
}

TEST_F(GlRayTest, UnsupportedSettingsAreOneLineErrorsNamingTheKey) {
    auto message = [&](const Scene& scene) {
        try {
            GlRenderer renderer(scene, *context_);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    Scene scene = engine_scene();
    for (Classification classification : {Classification::pre, Classification::pre_grey}) {
        scene.classification = classification;
        const std::string text = message(scene);
        EXPECT_EQ(text.rfind("classification: '" + std::string(to_string(classification)) + "'", 0), 0u) << text;
        EXPECT_EQ(text.find('\n'), std::string::npos);
    }
    scene.classification = Classification::post;
    scene.filter = Filter::catmull_rom;
    EXPECT_EQ(message(scene).rfind("filter: 'catmull_rom'", 0), 0u) << message(scene);
    scene.filter = Filter::trilinear;
    scene.classification = Classification::preintegrated;
    scene.transfer_function_2d = Widgets2D{};
    EXPECT_EQ(message(scene).rfind("classification: preintegrated needs a 1d", 0), 0u) << message(scene);
    scene.transfer_function_2d.reset();
    scene.classification = Classification::post;
    scene.sampling.step = 1e-7;
    EXPECT_EQ(message(scene).rfind("sampling.step:", 0), 0u) << message(scene);
    scene.sampling.step = 0.5;
    scene.preintegration.resolution = 20000;  // 4e8 entries: beyond any texture buffer
    scene.classification = Classification::preintegrated;
    EXPECT_EQ(message(scene).rfind("preintegration.resolution:", 0), 0u) << message(scene);
}

TEST_F(GlRayTest, NanVoxelsAndZeroGradientsNeverReachPixels) {
    Scene scene;
    auto volume = std::make_shared<Volume>(glm::ivec3(9, 9, 9), ScalarType::float32);
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i)
                volume->set_value(i, j, k, i == 4 ? std::nan("") : (k < 5 ? 50.0 : 50.0 + i));
    scene.volume = volume;
    scene.transfer_function.points = {{0.0, {1, 0.5, 0.2}, 0.2}, {100.0, {0.2, 0.5, 1}, 0.6}};
    scene.shading = PhongShading{};
    scene.image = {24, 24, {0.3, 0.3, 0.3}};
    scene.renderer = RendererKind::glray;
    for (Filter filter : {Filter::nearest, Filter::trilinear, Filter::tricubic_bspline})
        for (Classification classification : {Classification::post, Classification::preintegrated}) {
            scene.filter = filter;
            scene.classification = classification;
            EXPECT_TRUE(finite_unit(render_glray(scene, *context_)));
        }
}

}  // namespace
}  // namespace volren
