// Shadows on gl3d by half-angle slicing (src/gl/half_angle.h) against a closed form, against the CPU's light
// volume, and their rules (NaN voxels with shadows: gl_renderer_gl_test.cpp,
// NanVoxelsNeverReachPixels). Needs a GL 4.5 context (EGL or OSMesa): without one every test is skipped, which ctest
// reports as skipped, not passed.

#include <volren/gl/renderer.h>

#include <cmath>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/engine_scene.h"
#include "support/gl_context_test.h"
#include "support/image_checks.h"

#include <volren/core/error.h>
#include <volren/core/generators.h>
#include <volren/cpu/raycaster.h>

namespace volren {
namespace {

using test::finite_unit;
using test::max_abs_difference;
using test::render_gl;
using test::rmse;

class GlShadowsTest : public test::GlContextTest {};

// The two branches of half-angle slicing: the light on the viewer's side (eye front to back, "under") and behind
// the volume (eye back to front, "over").
enum class LightSide { viewer, behind };
const char* name(LightSide side) {
    return side == LightSide::viewer ? "viewer_side" : "from_behind";
}

// A 48 x 16 x 24 float volume, nearest filtering, lit from above at an angle (to_light (0.6, 0, 0.8)): a lit layer
// (value 100, voxels z 2..5) under an occluder slab (value 200, voxels z 14..18, x 0..20) that emits nothing.
// Seen orthographically along the z axis, from below (the light behind the volume) or from above (the viewer's
// side). A layer point at x has its light path cross the whole slab (6.25 units: 5 voxels over cos = 0.8) for x up
// to about 8, and miss it beyond about 13 (the path leaves through the top face before x = 47 up to x 32).
constexpr double occluder_alpha = 0.1;  // per unit distance
Scene occluder_scene(LightSide side) {
    Scene scene;
    auto volume = std::make_shared<Volume>(glm::ivec3(48, 16, 24), ScalarType::float32);
    for (int k = 0; k < 24; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 48; ++i) {
                const bool layer = k >= 2 && k <= 5, occluder = k >= 14 && k <= 18 && i <= 20;
                volume->set_value(i, j, k, layer ? 100.0 : occluder ? 200.0 : 0.0);
            }
    // Off a round origin, so that no slice meets a voxel boundary exactly (nearest filtering would count that
    // sample on either side of it depending on rounding: a one-sample seam in a few columns).
    volume->set_origin({0.0213, 0.0, 0.0371});
    scene.volume = volume;
    // Plateaus around 100 and 200, so that the table's nearest entry is exactly the plateau.
    scene.transfer_function.points = {{0.0, {0, 0, 0}, 0.0},
                                      {80.0, {0, 0, 0}, 0.0},
                                      {90.0, {1.0, 0.8, 0.6}, 0.05},
                                      {110.0, {1.0, 0.8, 0.6}, 0.05},
                                      {180.0, {0, 0, 0}, occluder_alpha},
                                      {220.0, {0, 0, 0}, occluder_alpha}};
    scene.filter = Filter::nearest;
    scene.shading = PhongShading{0.0, 1.0, 0.0, 1.0, false, glm::normalize(glm::dvec3(0.6, 0.0, 0.8))};
    scene.shadows = Shadows{};
    scene.sampling.step = 0.125;
    scene.sampling.early_termination = 1.0;
    scene.renderer = RendererKind::gl3d;
    scene.image = {96, 32, {0.0, 0.0, 0.0}};
    Camera camera;
    camera.projection = Projection::orthographic;
    const double z = side == LightSide::viewer ? 200.0 : -200.0;
    camera.position = {23.5, 7.5, z};
    camera.look_at = {23.5, 7.5, 11.5};
    camera.up = {0.0, 1.0, 0.0};
    camera.height = 16.0;
    scene.camera = camera;
    return scene;
}

// The ratio of a shadowed layer pixel to a lit one is the occluder's transmittance along the light, exp(-tau 6.25)
// (thesis eq. 3.7); seen from above the occluder also absorbs on the way to the eye, exp(-tau 5) more. Compared on
// the mean over a band of columns on each side, away from the shadow's edge, rows away from the y faces.
class OccluderSlab : public GlShadowsTest, public ::testing::WithParamInterface<LightSide> {};

TEST_P(OccluderSlab, ShadowRatioIsTheOccludersTransmittance) {
    const LightSide side = GetParam();
    const Scene scene = occluder_scene(side);
    GlFrameStats stats;
    const Image image = render_gl(scene, *context_, &stats);
    ASSERT_TRUE(finite_unit(image));
    const CameraRays rays(std::get<Camera>(scene.camera), scene.image.width, scene.image.height);
    auto shadow_ratio = [&](const Image& picture) {
        double shadowed = 0.0, lit = 0.0;
        int shadowed_count = 0, lit_count = 0;
        for (int y = 0; y < picture.height(); ++y)
            for (int x = 0; x < picture.width(); ++x) {
                const glm::dvec3 p = rays.pixel_ray(x, y).origin;
                if (p.y < 2.0 || p.y > 13.0) continue;
                if (p.x > 1.0 && p.x < 7.0) {
                    shadowed += picture.at(x, y).r;
                    ++shadowed_count;
                } else if (p.x > 23.0 && p.x < 30.0) {
                    lit += picture.at(x, y).r;
                    ++lit_count;
                }
            }
        EXPECT_GT(shadowed_count, 50);
        EXPECT_GT(lit_count, 50);
        EXPECT_GT(lit, 0.0);
        return (shadowed / shadowed_count) / (lit / lit_count);
    };
    const double tau = -std::log(1.0 - occluder_alpha);
    const double depth = 6.25 + (side == LightSide::viewer ? 5.0 : 0.0);
    const double expected = std::exp(-tau * depth), ratio = shadow_ratio(image);
    std::printf("%s: ratio %.5f (the CPU's %.5f), closed form %.5f, %d slices, light buffer %d\n", name(side), ratio,
                shadow_ratio(render_cpu(scene)), expected, stats.slices_drawn, stats.light_buffer_size);
    RecordProperty("ratio", std::to_string(ratio));
    // Each light path crosses the slab in 6.25 / 0.125 = 50 slices; a path's count can be off by one where a slice
    // meets the slab's face (one slice's optical depth, tau * 0.125 = 1.3%), which averages out over the band's
    // columns as the slices' phase moves along them. Measured (llvmpipe, 2026-12-13): 0.05% from the viewer's
    // side, 0.07% from behind (the CPU's light volume: 0.2% and 0.1%). The limit 0.5% is 7 times that, and a
    // third of what the light pass would be off if its opacity were corrected for the slices' spacing along the half
    // vector instead of along the light (1 / cos 18 degrees: 5% more depth, a ratio 3.5% lower).
    EXPECT_NEAR(ratio / expected, 1.0, 5e-3);
}

INSTANTIATE_TEST_SUITE_P(LightSides, OccluderSlab, ::testing::Values(LightSide::viewer, LightSide::behind),
                         [](const auto& info) { return std::string(name(info.param)); });

// The engine-like test volume with shadows from a fixed light about 45 degrees off the view direction, on the
// viewer's side or behind the volume.
Scene engine_with_shadows(LightSide side) {
    Scene scene = test::engine_scene(true, 96, 96);
    scene.renderer = RendererKind::gl3d;
    scene.shadows = Shadows{};
    scene.sampling.early_termination = 1.0;  // slicing has no early termination
    scene.image.background = {0.05, 0.05, 0.08};
    const glm::dvec3 forward = CameraRays(resolve_camera(scene), 96, 96).view_direction();
    const glm::dvec3 across = glm::normalize(glm::cross(forward, glm::dvec3(0, 0, 1)));
    scene.shading->headlight = false;
    scene.shading->light_direction =
        glm::normalize((side == LightSide::viewer ? -forward : forward) + 0.8 * across + glm::dvec3(0, 0, 0.3));
    return scene;
}

struct CpuCase {
    const char* name;
    Classification classification;
    Optics optics;
    bool shaded;  ///< unshaded: the light is a headlight (the CPU's rule), always on the viewer's side
    LightSide side;
    double max_rmse;
    bool perspective = false;  // measured on llvmpipe with about 1.5-2x headroom (see below)
};

// gl3d with shadows against the CPU with shadows, same scene. What differs, and why: the CPU's light volume has a
// cell per voxel and sweeps it with a trapezoidal rule along the axis nearest the light, then interpolates it
// trilinearly, while gl3d attenuates slice by slice at the sampling step and reads a light buffer of a texel per
// voxel; at the surfaces of this volume the two put the light's fall-off a fraction of a voxel apart. Where the light
// comes from the viewer's side those lit surfaces are what is seen, so the difference is larger than from behind.
// gl3d is the nearer of the two to the continuous model (DenserCpuLightCellsComeCloserToGl3d below). Plus the
// unshadowed differences of gl3d (gl_renderer_gl_test.cpp, CpuAgreement: 0.002).
// Measured RMSE (llvmpipe, rgba32f, 2026-12-13), viewer's side / from behind: post 0.0122 / 0.0024, preintegrated
// 0.0119 / 0.0020, isovalue contours - / 0.0020, emission 0.0044 / 0.0030, unshaded with a headlight 0.0298 / -,
// perspective 0.0119 / 0.0021.
// Limits: about 1.5-2 times those.
class CpuShadows : public GlShadowsTest, public ::testing::WithParamInterface<CpuCase> {};

TEST_P(CpuShadows, GlImageIsCloseToTheCpuImage) {
    const CpuCase& c = GetParam();
    const LightSide side = c.side;
    Scene scene = engine_with_shadows(side);
    scene.classification = c.classification;
    scene.optics = c.optics;
    if (!c.shaded) scene.shading.reset();
    if (c.perspective) std::get<OrbitView>(scene.camera).projection = Projection::perspective;
    // Emission adds up unattenuated: a fainter medium keeps the pixels below 1 (the GL image is clamped there).
    if (c.optics == Optics::emission) scene.transfer_function.opacity_unit_distance = 20.0;
    if (std::string_view(c.name) == "isovalue_contours")
        scene.transfer_function_2d =
            IsovalueContours{{{100.0, {0.9, 0.6, 0.4}, 0.35, 1.5}, {170.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
    const Image cpu = render_cpu(scene);
    GlFrameStats stats;
    const Image gl = render_gl(scene, *context_, &stats);
    EXPECT_TRUE(finite_unit(gl));
    const double error = rmse(cpu, gl);
    RecordProperty("rmse", std::to_string(error));
    std::printf("%s %s: RMSE %.5f against the CPU, %d slices, variant %s\n", c.name, name(side), error,
                stats.slices_drawn, stats.variant.c_str());
    EXPECT_NE(stats.variant.find("SHADOWS"), std::string::npos);
    const std::string case_name = std::string("gl_shadows_") + c.name + "_" + name(side);
    EXPECT_LE(error, c.max_rmse) << test::write_comparison_images(case_name, cpu, gl);  // evaluated on failure only
}

const CpuCase cpu_cases[] = {
    {"post", Classification::post, Optics::emission_absorption, true, LightSide::viewer, 0.02},
    {"post", Classification::post, Optics::emission_absorption, true, LightSide::behind, 0.005},
    {"preintegrated", Classification::preintegrated, Optics::emission_absorption, true, LightSide::viewer, 0.02},
    {"preintegrated", Classification::preintegrated, Optics::emission_absorption, true, LightSide::behind, 0.005},
    {"isovalue_contours", Classification::post, Optics::emission_absorption, true, LightSide::behind, 0.005},
    {"emission", Classification::post, Optics::emission, true, LightSide::viewer, 0.008},
    {"emission", Classification::post, Optics::emission, true, LightSide::behind, 0.006},
    {"post_unshaded_headlight", Classification::post, Optics::emission_absorption, false, LightSide::viewer, 0.045},
    // Perspective: the slices are sorted for every ray (each ray is within 45 + 15 degrees of the half vector).
    {"post_perspective", Classification::post, Optics::emission_absorption, true, LightSide::viewer, 0.02, true},
    {"post_perspective", Classification::post, Optics::emission_absorption, true, LightSide::behind, 0.005, true},
};
INSTANTIATE_TEST_SUITE_P(Cases, CpuShadows, ::testing::ValuesIn(cpu_cases),
                         [](const auto& info) { return std::string(info.param.name) + "_" + name(info.param.side); });

// Why gl3d and the CPU differ most where lit surfaces are seen: resampling the volume at half-voxel spacing (the
// values the trilinear filter reconstructs, so the same continuous field) gives the CPU light cells twice as dense;
// its image then moves towards gl3d's, whose light integral is classified along the light at every slice already.
// Measured (llvmpipe, 2026-12-13): CPU to gl3d 0.0298, CPU to the resampled CPU 0.0203, resampled CPU to gl3d 0.0114.
TEST_F(GlShadowsTest, DenserCpuLightCellsComeCloserToGl3d) {
    Scene scene = engine_with_shadows(LightSide::viewer);
    scene.shading.reset();  // a headlight: the lit surfaces are the seen ones
    const Volume& volume = *scene.volume;
    const glm::ivec3 dims = volume.dims();
    auto fine = std::make_shared<Volume>(2 * dims - 1, ScalarType::float32, volume.spacing() * 0.5, volume.origin());
    for (int k = 0; k < 2 * dims.z - 1; ++k)
        for (int j = 0; j < 2 * dims.y - 1; ++j)
            for (int i = 0; i < 2 * dims.x - 1; ++i) {
                // Trilinear at the half-voxel positions: the mean of the voxels on either side along each odd axis.
                const glm::ivec3 low(i / 2, j / 2, k / 2);
                const glm::ivec3 high = glm::min(low + glm::ivec3(i & 1, j & 1, k & 1), dims - 1);
                double sum = 0.0;
                for (int c = 0; c < 8; ++c)
                    sum += volume.value((c & 1) ? high.x : low.x, (c & 2) ? high.y : low.y, (c & 4) ? high.z : low.z);
                fine->set_value(i, j, k, sum / 8.0);
            }
    const Image cpu = render_cpu(scene), gl = render_gl(scene, *context_);
    Scene fine_scene = scene;
    fine_scene.volume = fine;
    const Image cpu_fine = render_cpu(fine_scene);
    std::printf("RMSE CPU-gl3d %.4f, CPU-resampled CPU %.4f, resampled CPU-gl3d %.4f\n", rmse(cpu, gl),
                rmse(cpu, cpu_fine), rmse(cpu_fine, gl));
    EXPECT_LT(rmse(cpu_fine, gl), 0.6 * rmse(cpu, gl));
}

// glray sweeps the CPU's light volume on the GPU (shaders/light_volume.comp.glsl) and reads it as the CPU does, so
// its shadows are the CPU's up to float rounding (the sweep's exp and the trilinear fetch's 8-bit weights on the
// light volume, the same as for the volume itself). Measured RMSE (llvmpipe, 2026-12-13): 6.8e-7 to 4.1e-6 for
// the cases below; the limit 2e-5 leaves 5 times the worst, far under any real difference (gl3d's half-angle
// slicing differs from the CPU by 0.002 and more).
struct GlrayCase {
    const char* name;
    Classification classification;
    bool shaded, two_dimensional;
    Shadows::Quality quality;
    LightSide side;
};
class GlrayShadows : public GlShadowsTest, public ::testing::WithParamInterface<GlrayCase> {};

TEST_P(GlrayShadows, MatchTheCpu) {
    const GlrayCase& c = GetParam();
    Scene scene = engine_with_shadows(c.side);
    scene.renderer = RendererKind::glray;
    scene.classification = c.classification;
    scene.shadows = Shadows{c.quality};
    scene.sampling.early_termination = 0.99;  // glray terminates rays as the CPU does
    if (!c.shaded) scene.shading.reset();
    if (c.two_dimensional)
        scene.transfer_function_2d =
            IsovalueContours{{{100.0, {0.9, 0.6, 0.4}, 0.35, 1.5}, {170.0, {0.7, 0.8, 1.0}, 1.0, 1.0}}};
    RenderStats cpu_stats, gl_stats;
    const Image cpu = render_cpu(scene, {}, &cpu_stats);
    GlRenderer renderer(scene, *context_);
    const Image gl = renderer.render(resolve_camera(scene), scene.image, {}, &gl_stats);
    const GlFrameStats gl_details = gl_stats.gl.value();
    EXPECT_TRUE(finite_unit(gl));
    const double error = rmse(cpu, gl);
    std::printf("glray %s %s: RMSE %.2e against the CPU, variant %s\n", c.name, name(c.side), error,
                gl_details.variant.c_str());
    RecordProperty("rmse", std::to_string(error));
    EXPECT_NE(gl_details.variant.find("shadows"), std::string::npos);
    // The light volume is a stage as on the CPU: the same bytes, per frame exactly for a headlight.
    const StageMeasurement* light = nullptr;
    for (const StageMeasurement& stage : gl_stats.stages)
        if (stage.name == "light_volume") light = &stage;
    ASSERT_NE(light, nullptr);
    for (const StageMeasurement& stage : cpu_stats.stages)
        if (stage.name == "light_volume") {
            EXPECT_EQ(light->bytes, stage.bytes);
            EXPECT_EQ(light->per_frame, stage.per_frame);
        }
    EXPECT_EQ(light->per_frame, !c.shaded);
    const std::string case_name = std::string("glray_shadows_") + c.name + "_" + name(c.side);
    EXPECT_LE(error, 2e-5) << test::write_comparison_images(case_name, cpu, gl);  // evaluated on failure only
}

const GlrayCase glray_cases[] = {
    {"post", Classification::post, true, false, Shadows::Quality::high, LightSide::viewer},
    {"post", Classification::post, true, false, Shadows::Quality::high, LightSide::behind},
    {"post_low", Classification::post, true, false, Shadows::Quality::low, LightSide::behind},
    {"preintegrated", Classification::preintegrated, true, false, Shadows::Quality::medium, LightSide::viewer},
    {"isovalue_contours", Classification::post, true, true, Shadows::Quality::high, LightSide::behind},
    {"unshaded_headlight", Classification::post, false, false, Shadows::Quality::high, LightSide::viewer},
};
INSTANTIATE_TEST_SUITE_P(Cases, GlrayShadows, ::testing::ValuesIn(glray_cases),
                         [](const auto& info) { return std::string(info.param.name) + "_" + name(info.param.side); });

TEST_F(GlShadowsTest, AnisotropicVolumeAwayFromTheOriginAgreesWithTheCpu) {
    // World units everywhere: the slices, the light buffer's projection and the light volume's sweep must follow the
    // spacing and the origin. Measured RMSE (llvmpipe, 2026-12-13): gl3d 0.0118 (viewer's side) / 0.0017 (from
    // behind), glray 1.1e-6 / 7.1e-7; the limits of the isotropic cases (0.02 for gl3d, 2e-5 for glray).
    for (LightSide side : {LightSide::viewer, LightSide::behind}) {
        Scene scene = engine_with_shadows(side);
        GeneratorOptions options;
        options.dims = {48, 48, 24};
        options.spacing = {1.0, 0.7, 1.6};
        options.origin = {250.0, -120.0, 40.0};
        scene.volume = std::make_shared<const Volume>(generate("engine_like", options));
        const Image cpu = render_cpu(scene);
        for (const char* renderer : {"gl3d", "glray"}) {
            scene.renderer = *parse_renderer_kind(renderer);
            scene.sampling.early_termination = scene.renderer == RendererKind::glray ? 0.99 : 1.0;
            const Image cpu_image = scene.renderer == RendererKind::glray ? render_cpu(scene) : cpu;
            const Image gl = render_gl(scene, *context_);
            const double error = rmse(cpu_image, gl), limit = scene.renderer == RendererKind::glray ? 2e-5 : 0.02;
            std::printf("anisotropic %s %s: RMSE %.2e\n", renderer, name(side), error);
            const std::string case_name = std::string("gl_shadows_anisotropic_") + renderer + "_" + name(side);
            EXPECT_LE(error, limit) << test::write_comparison_images(case_name, cpu_image, gl);
        }
    }
}

TEST_F(GlShadowsTest, HalfAngleSlicingWithoutAttenuationMatchesViewAlignedSlicing) {
    // A medium too faint to shadow anything (opacity 1e-3 per unit: the light loses under 5% across the volume):
    // half-angle slices, composited under or over, must give the view-aligned slices' image up to that loss and the
    // slice planes' different phase.
    for (LightSide side : {LightSide::viewer, LightSide::behind}) {
        Scene scene = engine_with_shadows(side);
        for (auto& point : scene.transfer_function.points)
            point.alpha = std::min(point.alpha, 1e-3);
        GlFrameStats with_stats, without_stats;
        const Image with = render_gl(scene, *context_, &with_stats);
        scene.shadows.reset();
        const Image without = render_gl(scene, *context_, &without_stats);
        EXPECT_EQ(without_stats.variant.find("SHADOWS"), std::string::npos);
        EXPECT_EQ(without_stats.light_buffer_size, 0);
        const double worst = max_abs_difference(with, without);
        std::printf("%s: max difference %.6f\n", name(side), worst);
        EXPECT_LT(worst, 2e-3) << name(side);
    }
}

TEST_F(GlShadowsTest, NewTransferFunctionsReachTheLightPass) {
    // set_transfer_functions rebuilds the tables both of gl3d's passes read, and glray's light volume for a fixed
    // light: the image equals a new renderer's, and it changed.
    for (const char* name : {"gl3d", "glray"}) {
        Scene scene = engine_with_shadows(LightSide::behind);
        scene.renderer = *parse_renderer_kind(name);
        scene.image = {48, 48, {0, 0, 0}};
        GlRenderer renderer(scene, *context_);
        const Image before = renderer.render(resolve_camera(scene), scene.image);
        for (auto& point : scene.transfer_function.points)
            point.alpha = std::min(1.0, point.alpha * 3.0);
        renderer.set_transfer_functions(scene.transfer_function, std::nullopt, std::nullopt);
        const Image changed = renderer.render(resolve_camera(scene), scene.image);
        EXPECT_EQ(max_abs_difference(changed, render_gl(scene, *context_)), 0.0) << name;
        EXPECT_GT(max_abs_difference(changed, before), 0.05) << name;
    }
}

TEST_F(GlShadowsTest, EveryFramebufferFormatComposites) {
    // Front to back ("under") reads the destination's alpha: every eye-buffer format must hold it. 8 and 16 bits
    // round each blend (docs/gl-backend.md). Measured RMSE against rgba32f (llvmpipe, 2026-12-13): rgba8 0.0028 /
    // 0.0024 (viewer's side / from behind), rgba16f 0.0003 / 0.0002; the limit 0.01 is 3.5 times the worst, and a
    // format without alpha under "under" would add every slice at full weight (far above it).
    for (LightSide side : {LightSide::viewer, LightSide::behind}) {
        Scene scene = engine_with_shadows(side);
        scene.image = {48, 48, {0.05, 0.05, 0.08}};
        const Image reference = render_gl(scene, *context_);
        for (auto format : {GlOptions::Framebuffer::rgba8, GlOptions::Framebuffer::rgba16f}) {
            scene.gl.framebuffer = format;
            const Image image = render_gl(scene, *context_);
            EXPECT_TRUE(finite_unit(image));
            std::printf("%s %s: RMSE %.5f against rgba32f\n", std::string(to_string(format)).c_str(), name(side),
                        rmse(image, reference));
            EXPECT_LT(rmse(image, reference), 0.01) << to_string(format) << " " << name(side);
        }
    }
}

TEST_F(GlShadowsTest, QualityLevelsSetTheLightBufferSize) {
    // One light texel per 1, 2 or 4 voxels across the bounding sphere (the CPU light volume's strides).
    Scene scene = engine_with_shadows(LightSide::viewer);
    scene.image = {32, 32, {0, 0, 0}};
    int sizes[3];
    int n = 0;
    for (auto quality : {Shadows::Quality::high, Shadows::Quality::medium, Shadows::Quality::low}) {
        scene.shadows = Shadows{quality};
        GlFrameStats stats;
        EXPECT_TRUE(finite_unit(render_gl(scene, *context_, &stats)));
        sizes[n++] = stats.light_buffer_size;
    }
    const double diameter = glm::length(scene.volume->bounds_max() - scene.volume->bounds_min());
    EXPECT_EQ(sizes[0], int(std::ceil(diameter)));
    EXPECT_NEAR(sizes[1], sizes[0] / 2.0, 1.0);
    EXPECT_NEAR(sizes[2], sizes[0] / 4.0, 1.0);
}

TEST(GlShadowsContexts, EglAndOsmesaRenderTheSameShadows) {
    // Both headless paths, explicitly: gl3d's light buffer (float target, blending, sampling) and glray's compute
    // sweep on each.
    std::unique_ptr<GlContext> contexts[2];
    std::string reason;
    if (!test::both_headless_contexts(contexts, reason))
        GTEST_SKIP() << "both headless contexts are needed: " << reason;
    for (const char* renderer : {"gl3d", "glray"}) {
        Image images[2];
        for (int n = 0; n < 2; ++n) {
            contexts[n]->make_current();
            Scene scene = occluder_scene(LightSide::behind);
            scene.renderer = *parse_renderer_kind(renderer);
            images[n] = render_gl(scene, *contexts[n]);
            EXPECT_TRUE(finite_unit(images[n])) << renderer;
        }
        EXPECT_LT(rmse(images[0], images[1]), 1e-4) << renderer;
    }
}

std::string error_of(const Scene& scene, GlContext& context) {
    try {
        render_gl(scene, context);
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

TEST_F(GlShadowsTest, WhatCannotBeDoneIsAnErrorNamingShadows) {
    Scene scene = engine_with_shadows(LightSide::viewer);
    scene.image = {16, 16, {0, 0, 0}};
    scene.renderer = RendererKind::gl2d;
    EXPECT_NE(
        error_of(scene, *context_).find("shadows: not available in gl2d: half-angle slicing needs slices at any angle"),
        std::string::npos);
    scene.renderer = RendererKind::gl3d;
    scene.optics = Optics::absorption;  // a scene built in code skips the parser's check
    EXPECT_NE(error_of(scene, *context_).find("shadows: absorption has no emission"), std::string::npos);
    scene.optics = Optics::emission_absorption;
    // A perspective camera inside the volume sees the half-angle slices in both orders: an error when rendering
    // starts, never a wrong image.
    Camera inside;
    inside.projection = Projection::perspective;
    inside.position = 0.5 * (scene.volume->bounds_min() + scene.volume->bounds_max());
    inside.look_at = inside.position + glm::dvec3(1, 0, 0);
    inside.up = {0, 0, 1};
    scene.camera = inside;
    EXPECT_NE(error_of(scene, *context_).find("gl3d: shadows: the perspective camera is inside"), std::string::npos);
}

}  // namespace
}  // namespace volren
