// The OpenGL renderers against the CPU raycaster and known answers. Needs a GL 4.5 context (EGL or OSMesa):
// without one every test is skipped, which ctest reports as skipped (SKIP_REGULAR_EXPRESSION), not passed.

#include <volren/gl/renderer.h>
#include <volren/core/scene_file.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/gl_context_test.h"
#include "support/image_checks.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>

namespace volren {
namespace {

using test::finite_unit;
using test::render_gl;
using test::rmse;

class GlTest : public test::GlContextTest {};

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
    scene.sampling.early_termination = 1.0;  // slicing has no early termination
    scene.image = {128, 128, {0.05, 0.05, 0.08}};
    scene.camera = OrbitView{30.0, 25.0, 1.2};
    return scene;
}

struct AgreementCase {
    const char* name;
    const char* renderer;
    Classification classification;
    bool two_dimensional;
    double max_rmse;  // measured on llvmpipe, with about 2x headroom (see the comment below)
};

// Remaining differences, and why: slices sample the volume on planes (gl3d) or voxel layers (gl2d) while rays
// sample at a lattice from each ray's entry, so the sample phases differ by up to a step; gl2d interpolates
// bilinearly within a layer instead of trilinearly, and its opacity correction assumes the view-axis spacing;
// gl3d and gl2d read NaN-free tables capped at GL_MAX_TEXTURE_SIZE entries. Measured RMSE (llvmpipe, rgba32f,
// 2026-12-13): gl3d post 0.0023, gl3d isovalue contours 0.0022, gl3d preintegrated 0.0016, gl2d post 0.0103.
// Each case runs on both headless paths (EGL and OSMesa), each skipped where it gives no context.
class CpuAgreement : public ::testing::TestWithParam<std::tuple<AgreementCase, GlContextKind>> {};

TEST_P(CpuAgreement, GlImageIsCloseToTheCpuImage) {
    const auto& [c, kind] = GetParam();
    std::string reason;
    const std::unique_ptr<GlContext> context = test::context_or_skip(kind, reason);
    if (!context) GTEST_SKIP() << "no " << to_string(kind) << " context: " << reason;
    Scene scene = engine_scene();
    scene.renderer = *parse_renderer_kind(c.renderer);
    scene.classification = c.classification;
    if (c.two_dimensional)
        scene.transfer_function_2d =
            IsovalueContours{{{60.0, {0.9, 0.6, 0.4}, 0.35, 1.5}, {170.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
    const Image cpu = render_cpu(scene);
    GlFrameStats stats;
    const Image gl = render_gl(scene, *context, &stats);
    EXPECT_TRUE(finite_unit(gl));
    const double error = rmse(cpu, gl);
    RecordProperty("rmse", std::to_string(error));
    std::printf("%s on %s: RMSE %.5f against the CPU, %d slices, %s\n", c.name, stats.context.c_str(), error,
                stats.slices_drawn, stats.gl_renderer.c_str());
    EXPECT_LE(error, c.max_rmse);
    EXPECT_GT(stats.slices_drawn, 10);
}

const AgreementCase agreement_cases[] = {
    {"gl3d_post_1d", "gl3d", Classification::post, false, 0.005},
    {"gl3d_post_isovalue", "gl3d", Classification::post, true, 0.005},
    {"gl3d_preintegrated", "gl3d", Classification::preintegrated, false, 0.004},
    {"gl2d_post_1d", "gl2d", Classification::post, false, 0.02},
};
INSTANTIATE_TEST_SUITE_P(Renderers, CpuAgreement,
                         ::testing::Combine(::testing::ValuesIn(agreement_cases),
                                            ::testing::Values(GlContextKind::egl, GlContextKind::osmesa)),
                         [](const auto& info) {
                             return std::string(std::get<0>(info.param).name) + "_" +
                                    std::string(to_string(std::get<1>(info.param)));
                         });

// Pre-integrated slabs end at the volume's box: a slice's slab is cut where its ray leaves the box, and the slice
// after the ray's entry adds the lead from the entry point (the slice before it misses the ray). Without that, on
// the high-frequency ramp (thin opaque sheets meeting the box's side faces) gl3d erred 4 times the CPU at the
// sheets' edges: RMSE 0.0192 against the converged image at 256 x 256 and step 1, the CPU 0.0044; with it 0.0047.
// Metric: RMSE (RGB) against the CPU's converged render (post, 1/16 voxel, no early termination); threshold 1.5x
// the CPU's own error at the same step and classification (measured here: see the printout).
TEST_F(GlTest, PreintegratedSlabsEndAtTheVolumesBox) {
    Scene scene = load_scene(std::string(VOLREN_SOURCE_DIR) + "/bench/scenes/ramp_high_frequency.json",
                             std::vector<std::string>{"image.width=128", "image.height=128"});
    scene.classification = Classification::post;
    scene.sampling.step = 1.0 / 16.0;
    scene.sampling.early_termination = 1.0;
    const Image converged = render_cpu(scene);
    scene.classification = Classification::preintegrated;
    scene.sampling.step = 1.0;
    const Image cpu = render_cpu(scene);
    scene.renderer = RendererKind::gl3d;
    const Image gl = render_gl(scene, *context_);
    const double cpu_error = rmse(cpu, converged), gl_error = rmse(gl, converged);
    std::printf("ramp, preintegrated, step 1: RMSE against the converged image: cpu %.5f, gl3d %.5f\n", cpu_error,
                gl_error);
    EXPECT_TRUE(finite_unit(gl));
    EXPECT_LE(gl_error, 1.5 * cpu_error);
    if (HasFailure()) test::write_comparison_images("gl3d_preintegrated_ramp", converged, gl);
}

TEST_F(GlTest, StackSwitchAt45DegreesLeavesNoHoles) {
    // Either side of the switch the two stacks must both cover the volume: the images agree with each other and
    // with the CPU's silhouette.
    Scene scene = engine_scene();
    scene.renderer = RendererKind::gl2d;
    Image images[2];
    int index = 0;
    for (double azimuth : {44.999, 45.001}) {
        scene.camera = OrbitView{azimuth, 0.0, 1.2};
        images[index] = render_gl(scene, *context_);
        EXPECT_TRUE(finite_unit(images[index]));
        const Image cpu = render_cpu(scene);
        int gl_covered = 0, cpu_covered = 0;
        for (std::size_t n = 0; n < cpu.pixels().size(); ++n) {
            gl_covered += images[index].pixels()[n].a > 0.02f;
            cpu_covered += cpu.pixels()[n].a > 0.02f;
        }
        EXPECT_NEAR(gl_covered, cpu_covered, 0.02 * cpu_covered) << "azimuth " << azimuth;
        ++index;
    }
    EXPECT_LT(rmse(images[0], images[1]), 0.02);
}

// A constant slab 16 x 16 x 40 seen orthographically along -z, 16 x 16 pixels all inside it (step 0.5).
Scene constant_slab(const glm::dvec3& colour, const glm::dvec3& background, double alpha) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {16, 16, 40};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, colour, alpha}};
    scene.sampling.step = 0.5;
    scene.image = {16, 16, background};
    Camera camera;
    camera.position = {7.5, 7.5, 100.0};
    camera.look_at = {7.5, 7.5, 0.0};
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 10.0;
    scene.camera = camera;
    return scene;
}

TEST_F(GlTest, ConstantVolumeMatchesTheClosedFormWithinOneSlice) {
    // Orthographic view along -z through a constant slab 39 voxels deep: each pixel must be c(1-T) + bg T,
    // T = (1-alpha)^(L/d), to within one slice's opacity (the slice planes need not start at the box face).
    const glm::dvec3 colour(0.9, 0.5, 0.1), background(0.2, 0.4, 0.9);
    const double alpha = 0.05;
    Scene scene = constant_slab(colour, background, alpha);
    const double transmittance = std::pow(1.0 - alpha, 39.0);
    const glm::dvec3 expected = colour * (1.0 - transmittance) + background * transmittance;
    const double one_slice = corrected_opacity(alpha, 0.5, 1.0);
    for (const char* renderer : {"gl3d", "gl2d"}) {
        scene.renderer = *parse_renderer_kind(renderer);
        const Image image = render_gl(scene, *context_);
        for (const glm::vec4& pixel : image.pixels())
            for (int c = 0; c < 3; ++c)
                ASSERT_NEAR(pixel[c], expected[c], one_slice) << renderer;
    }
}

TEST_F(GlTest, OpticalModelsMatchTheirClosedFormsWithinOneSlice) {
    // The same slab 39 voxels deep: absorption background * T (eq. 3.2), emission background + c tau L (eq. 3.4),
    // MIP the classified constant; each within one slice's contribution (gl2d's slices are voxel layers, one voxel
    // apart: twice gl3d's step of 0.5). The variant names the model's define.
    const glm::dvec3 colour(0.9, 0.5, 0.1), background(0.2, 0.4, 0.9);
    const double alpha = 0.01, tau = -std::log(1.0 - alpha);
    Scene scene = constant_slab(colour, background, alpha);
    // Shading is dropped for absorption and MIP (no gradient texture, no SHADING); emission is lit, and a constant
    // volume's zero gradient is lit as ambient + diffuse.
    scene.shading = PhongShading{};
    const double lit = scene.shading->ambient + scene.shading->diffuse;
    struct ModelCase {
        Optics optics;
        glm::dvec3 expected;
        double one_slice;
        const char* variant;
    };
    const ModelCase cases[] = {
        {Optics::absorption, background * std::pow(1.0 - alpha, 39.0), corrected_opacity(alpha, 0.5, 1.0),
         "ABSORPTION"},
        {Optics::emission, background + colour * lit * tau * 39.0, tau * 0.5, "SHADING EMISSION"},
        {Optics::maximum_intensity, colour * alpha + background * (1.0 - alpha), 1e-4, "MAXIMUM_INTENSITY"},
    };
    for (const ModelCase& model : cases)
        for (const char* renderer : {"gl3d", "gl2d"}) {
            scene.renderer = *parse_renderer_kind(renderer);
            scene.optics = model.optics;
            GlFrameStats stats;
            const Image image = render_gl(scene, *context_, &stats);
            const double tolerance = model.one_slice * (std::string_view(renderer) == "gl2d" ? 2.0 : 1.0);
            EXPECT_EQ(stats.variant,
                      std::string(std::string_view(renderer) == "gl2d" ? "STACK_2D " : "") + model.variant);
            for (const glm::vec4& pixel : image.pixels())
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(pixel[c], model.expected[c], tolerance) << renderer << " " << to_string(model.optics);
        }
    scene.shadows = Shadows{};
    scene.optics = Optics::emission_absorption;
    scene.renderer = RendererKind::gl2d;
    EXPECT_THROW(render_gl(scene, *context_), Error) << "gl2d has no shadows (gl_shadows_gl_test.cpp): an error";
}

TEST_F(GlTest, FramebufferPrecisionShowsInManyFaintSlices) {
    // 10,000 slices of opacity 1e-4 each (the accumulation case of the stability suite): the closed form is
    // 1 - (1 - 1e-4)^10000 = 0.632. An 8-bit target rounds every blend, so faint slices are lost or overcounted.
    Scene scene;
    GeneratorOptions options;
    options.dims = {4, 4, 1001};
    scene.volume = std::make_shared<const Volume>(generate("constant", options));
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 1e-4}};
    scene.transfer_function.opacity_unit_distance = 0.1;
    scene.sampling.step = 0.1;  // 10,000 slices through the 1000-voxel depth, each alpha 1e-4
    scene.renderer = RendererKind::gl3d;
    scene.image = {4, 4, {0, 0, 0}};
    Camera camera;
    camera.position = {1.5, 1.5, 2000.0};
    camera.look_at = {1.5, 1.5, 0.0};
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 2.0;
    scene.camera = camera;
    const double expected = 1.0 - std::pow(1.0 - 1e-4, 10000.0);
    double errors[3];
    int n = 0;
    for (auto format :
         {GlOptions::Framebuffer::rgba8, GlOptions::Framebuffer::rgba16f, GlOptions::Framebuffer::rgba32f}) {
        scene.gl.framebuffer = format;
        GlFrameStats stats;
        const Image image = render_gl(scene, *context_, &stats);
        errors[n] = std::abs(image.at(2, 2).r - expected);
        RecordProperty(std::string("error_") + std::string(to_string(format)), std::to_string(errors[n]));
        std::printf("%s: %d slices, value %.6f, closed form %.6f, error %.6f\n", std::string(to_string(format)).c_str(),
                    stats.slices_drawn, image.at(2, 2).r, expected, errors[n]);
        ++n;
    }
    EXPECT_LT(errors[2], 2e-3);  // float blending: the slice count rounding dominates
    EXPECT_GT(errors[0], 10.0 * errors[2]) << "8-bit accumulation must show its error here";
}

TEST(GlContexts, EglAndOsmesaRenderTheSameImage) {
    // Both headless paths, explicitly: each must give a 4.5 context here and render the same gl3d image.
    std::unique_ptr<GlContext> contexts[2];
    std::string reason;
    if (!test::both_headless_contexts(contexts, reason))
        GTEST_SKIP() << "both headless contexts are needed: " << reason;
    Scene scene = engine_scene();
    scene.renderer = RendererKind::gl3d;
    scene.image = {64, 64, {0.05, 0.05, 0.08}};
    Image images[2];
    for (int n = 0; n < 2; ++n) {
        contexts[n]->make_current();
        GlFrameStats stats;
        images[n] = render_gl(scene, *contexts[n], &stats);
        EXPECT_NE(stats.context.find(n == 0 ? "egl" : "osmesa"), std::string::npos);
        EXPECT_TRUE(finite_unit(images[n]));
    }
    EXPECT_LT(rmse(images[0], images[1]), 1e-4);
}

TEST_F(GlTest, UnsupportedSettingsAreErrors) {
    Scene scene = engine_scene();
    scene.renderer = RendererKind::gl3d;
    scene.classification = Classification::pre;
    EXPECT_THROW(GlRenderer(scene, *context_), Error);
    scene.classification = Classification::post;
    scene.filter = Filter::tricubic_bspline;
    EXPECT_THROW(GlRenderer(scene, *context_), Error);
    scene.filter = Filter::trilinear;
    scene.renderer = RendererKind::gl2d;
    scene.transfer_function_2d = Widgets2D{};
    EXPECT_THROW(GlRenderer(scene, *context_), Error);
    scene.transfer_function_2d.reset();
    scene.renderer = RendererKind::cpu;
    EXPECT_THROW(GlRenderer(scene, *context_), Error);
}

TEST_F(GlTest, NanVoxelsNeverReachPixels) {
    Scene scene;
    auto volume = std::make_shared<Volume>(glm::ivec3(9, 9, 9), ScalarType::float32);
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i)
                volume->set_value(i, j, k, i == 4 ? std::nan("") : 50.0 + i);
    scene.volume = volume;
    scene.transfer_function.points = {{0.0, {1, 0.5, 0.2}, 0.2}, {100.0, {0.2, 0.5, 1}, 0.6}};
    scene.shading = PhongShading{};
    scene.image = {24, 24, {0.3, 0.3, 0.3}};
    for (const char* renderer : {"gl2d", "gl3d"}) {
        scene.renderer = *parse_renderer_kind(renderer);
        EXPECT_TRUE(finite_unit(render_gl(scene, *context_)));
    }
    // gl3d's half-angle shadows (gl_shadows_gl_test.cpp): a light from above, below and the side, and unshaded.
    scene.renderer = RendererKind::gl3d;
    scene.shadows = Shadows{};
    for (const glm::dvec3 light : {glm::dvec3(0, 0, 1), glm::dvec3(0, 0, -1), glm::dvec3(1, 1, 0)}) {
        scene.shading = PhongShading{};
        scene.shading->headlight = false;
        scene.shading->light_direction = glm::normalize(light);
        EXPECT_TRUE(finite_unit(render_gl(scene, *context_))) << "shadows";
        scene.shading.reset();
        EXPECT_TRUE(finite_unit(render_gl(scene, *context_))) << "shadows, unshaded";
    }
}

}  // namespace
}  // namespace volren
