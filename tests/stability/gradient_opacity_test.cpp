// Gradient opacity (issue 18 item 3, the `gradient_opacity` key): each sample's opacity alpha becomes
// 1 - (1 - alpha)^g(|grad f|), g piecewise linear in the gradient magnitude (include/volren/core/gradient_opacity.h).
// The constant-medium closed form on every renderer and classification is in stability_test.cpp
// (GradientOpacityScalesAConstantMediumsExtinction); here:
//  - the function, its table and the opacity law, against values computed by hand;
//  - a ramp, whose gradient is the same vector everywhere inside and between half of it and all of it at the faces
//    (central differences, the border replicated): with g constant over those magnitudes, a scene with gradient
//    opacity must equal the scene without it whose transfer function's opacity is 1 - (1 - alpha)^g, on every
//    renderer and pipeline, shaded and shadowed (the law is the same for every step, so the two differ by float
//    rounding only);
//  - g = 0 over the ramp's magnitudes leaves nothing, and empty-space skipping passes over it;
//  - the scene file, the writer, the plan and the refusals.

#include <volren/cpu/raycaster.h>

#include <cmath>
#include <memory>
#include <string>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/pixel_ray.h"

#include <volren/core/error.h>
#include <volren/core/gradient_opacity.h>
#include <volren/core/render_plan.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/core/scene_file.h>
#include <volren/core/scene_writer.h>
#if VOLREN_WITH_GL
#include <volren/gl/renderer.h>

#include "support/gl_context_test.h"
#endif

namespace volren {
namespace {

// ---- The function, the table, the law ----------------------------------------------------------------------

TEST(GradientOpacity, IsPiecewiseLinearAndConstantBeyondItsEnds) {
    const GradientOpacity g{{{2.0, 0.0}, {6.0, 1.0}, {6.0, 0.25}, {10.0, 0.75}}};
    EXPECT_EQ(g.evaluate(0.0), 0.0);   // below the first point: its alpha
    EXPECT_EQ(g.evaluate(4.0), 0.5);   // halfway from (2, 0) to (6, 1)
    EXPECT_EQ(g.evaluate(6.0), 0.25);  // two points at one magnitude: a step, the later one wins at it
    EXPECT_EQ(g.evaluate(8.0), 0.5);
    EXPECT_EQ(g.evaluate(1e30), 0.75);  // beyond the last point: its alpha
    EXPECT_EQ(g.evaluate(std::nan("")), 0.0);
    EXPECT_EQ(GradientOpacity{}.evaluate(3.0), 1.0);  // no points: no modulation
}

TEST(GradientOpacity, TheTableReadsTheNearestEntryOverTheDatasMagnitudes) {
    const GradientOpacity g{{{0.0, 0.0}, {8.0, 1.0}}};  // slope 1/8 per unit of magnitude
    // The volume's largest magnitude (2) below the last point (8): the table spans the data's [0, 2], so its 4096
    // entries resolve the magnitudes samples have; beyond 2 (no sample's) it reads the last entry, g(2).
    const GradientOpacityTable table(g, 2.0);
    EXPECT_EQ(table.magnitude_max(), 2.0);
    // Nearest entry: the factor is off by at most half an entry's change, slope * span / (2 * 4095).
    const double bound = (1.0 / 8.0) * 2.0 / (2.0 * 4095.0) + 1e-7;
    for (double m = 0.0; m <= 2.0; m += 0.00173)
        EXPECT_NEAR(table.lookup(float(m)), g.evaluate(m), bound) << m;
    EXPECT_NEAR(table.lookup(5.0f), g.evaluate(2.0), 1e-7);
    // Without gradients (0): the function's own span.
    EXPECT_EQ(GradientOpacityTable(g, 0.0).magnitude_max(), 8.0);
    // A span a float scale cannot hold: taken as 1, so no lookup divides by nothing (no NaN index).
    EXPECT_EQ(GradientOpacityTable(GradientOpacity{{{1e-36, 0.5}}}, 1e-36).magnitude_max(), 1.0);
    EXPECT_EQ(GradientOpacityTable(GradientOpacity{{{1e-36, 0.5}}}, 1e-36).lookup(0.0f), 0.5f);
    // Zero over [0, m] exactly where the entries m maps to (and one beyond) are 0: only near the first.
    EXPECT_TRUE(GradientOpacityTable(GradientOpacity{{{0.0, 0.0}, {3.0, 0.0}, {4.0, 1.0}}}, 4.0).zero_over(0.f, 2.9f));
    EXPECT_FALSE(GradientOpacityTable(GradientOpacity{{{0.0, 0.0}, {3.0, 0.0}, {4.0, 1.0}}}, 4.0).zero_over(0.f, 3.1f));
    // No gradients at all (magnitude_max 0) and a function ending at 0: a span of 1, not a division by zero.
    EXPECT_EQ(GradientOpacityTable(GradientOpacity{{{0.0, 0.3}}}, 0.0).lookup(0.0f), 0.3f);
}

TEST(GradientOpacity, TheOpacityLawComposesAndNeverGivesNaN) {
    // 1 - (1 - a)^g: g = 1 keeps a (to float rounding), two factors compose as their product, 0 gives 0, an opaque
    // medium stays opaque at any g > 0, and no input in range (or out of it) gives NaN.
    for (float a : {1e-9f, 1e-4f, 0.3f, 0.9f, 0.999999f}) {
        EXPECT_NEAR(opacity_over(a, 1.0f), a, 2e-7f * a + 1e-12f);
        EXPECT_NEAR(opacity_over(opacity_over(a, 0.5f), 0.4f), opacity_over(a, 0.2f), 1e-6f);
        EXPECT_NEAR(opacity_over(a, 0.5f), 1.0 - std::sqrt(1.0 - double(a)), 1e-6);
        EXPECT_EQ(opacity_over(a, 0.0f), 0.0f);
    }
    EXPECT_EQ(opacity_over(1.0f, 1e-6f), 1.0f);
    EXPECT_EQ(opacity_over(1.0f, 0.0f), 0.0f);  // zero length of an opaque medium: nothing, not 1 - 0^0
    EXPECT_EQ(opacity_over(std::nanf(""), 0.5f), 0.0f);
    EXPECT_EQ(opacity_over(0.5f, std::nanf("")), 0.0f);
}

// ---- A ramp on every renderer ------------------------------------------------------------------------------

constexpr glm::ivec3 dims{24, 20, 16};
const glm::dvec3 slope{3.0, 2.0, 1.5};  // per voxel (spacing 1): |grad| = 3.9 inside, >= |slope / 2| = 1.95 at faces

std::shared_ptr<const Volume> ramp_volume() {
    auto volume = std::make_shared<Volume>(dims, ScalarType::float32);
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                volume->set_value(i, j, k, glm::dot(slope, glm::dvec3(i, j, k)) + 10.0);
    return volume;
}

constexpr double factor = 0.45;
/// g = factor for every magnitude from 1.5 on (the ramp's lie in [1.95, 3.91]), 0 at 0.
const GradientOpacity flat_over_the_ramp{{{0.0, 0.0}, {1.5, factor}}};

Scene ramp_scene(double alpha) {
    Scene scene;
    scene.volume = ramp_volume();
    // Colour varying with the value, opacity constant: the equivalent scene changes the opacity alone.
    scene.transfer_function.points = {{10.0, {0.9, 0.3, 0.1}, alpha}, {140.0, {0.2, 0.7, 1.0}, alpha}};
    scene.sampling.step = 0.5;
    scene.sampling.early_termination = 1.0;
    scene.image = {24, 20, {0.1, 0.1, 0.2}};
    scene.camera = OrbitView{35.0, 25.0, 1.1};
    return scene;
}

/// The scene with gradient opacity, and the one without whose transfer function carries its effect.
std::pair<Scene, Scene> equivalent_pair(double alpha) {
    Scene modulated = ramp_scene(alpha);
    modulated.gradient_opacity = flat_over_the_ramp;
    Scene carried = ramp_scene(1.0 - std::pow(1.0 - alpha, factor));
    return {modulated, carried};
}

double largest_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t n = 0; n < a.pixels().size(); ++n)
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, std::abs(double(a.pixels()[n][c]) - double(b.pixels()[n][c])));
    return worst;
}

double drawn_fraction(const Image& image, const glm::dvec3& background) {
    int drawn = 0;
    for (const glm::vec4& p : image.pixels())
        if (glm::length(glm::dvec3(p) - background) > 0.02) ++drawn;
    return double(drawn) / double(image.pixels().size());
}

PhongShading headlight() {
    PhongShading phong;
    phong.ambient = 0.3;
    phong.diffuse = 0.6;
    phong.specular = 0.3;
    phong.shininess = 16.0;
    return phong;
}

/// Every variant of the ramp pair a renderer takes: unshaded and shaded on every renderer; pre-classification and
/// the other optical models on the CPU; shadows on cpu, glray and gl3d.
template <class Render>
void expect_equivalent(RendererKind kind, const Render& render, double tolerance) {
    struct Variant {
        std::string name;
        Classification classification = Classification::post;
        Optics optics = Optics::emission_absorption;
        bool shaded = false, shadowed = false;
    };
    std::vector<Variant> variants = {{"post"},
                                     {"post, shaded", Classification::post, Optics::emission_absorption, true}};
    if (kind == RendererKind::cpu) {
        variants.push_back({"pre", Classification::pre});
        variants.push_back({"pre_grey, shaded", Classification::pre_grey, Optics::emission_absorption, true});
        variants.push_back({"absorption", Classification::post, Optics::absorption});
        variants.push_back({"emission", Classification::post, Optics::emission});
    }
    if (kind == RendererKind::gl2d || kind == RendererKind::gl3d)
        variants.push_back({"absorption", Classification::post, Optics::absorption});
    if (kind != RendererKind::gl2d)
        variants.push_back({"shaded, shadowed", Classification::post, Optics::emission_absorption, true, true});
    for (const Variant& variant : variants) {
        auto [modulated, carried] = equivalent_pair(0.2);
        for (Scene* scene : {&modulated, &carried}) {
            scene->renderer = kind;
            scene->classification = variant.classification;
            scene->optics = variant.optics;
            if (variant.shaded) scene->shading = headlight();
            if (variant.shadowed) scene->shadows = Shadows{};
        }
        const Image with = render(modulated), without = render(carried);
        const double difference = largest_difference(with, without);
        EXPECT_LE(difference, tolerance) << to_string(kind) << " " << variant.name;
        // Not an empty pair: the ramp is drawn (a third of the pixels at least; the box covers about half).
        EXPECT_GT(drawn_fraction(with, modulated.image.background), 0.3) << to_string(kind) << " " << variant.name;
        std::printf("%s %s: largest difference %.3g (bound %.3g)\n", std::string(to_string(kind)).c_str(),
                    variant.name.c_str(), difference, tolerance);
    }
}

TEST(GradientOpacity, OnARampItEqualsTheTransferFunctionThatCarriesItOnTheCpu) {
    // Float rounding of one log1p / expm1 per sample against the table's double, over 60 samples: measured below
    // 1e-6; 1e-5 would still catch a factor off by 1e-3 (a difference of about 2e-3 on these pixels).
    expect_equivalent(
        RendererKind::cpu, [](const Scene& scene) { return render_cpu(scene); }, 1e-5);
}

TEST(GradientOpacity, OnARampItEqualsTheTransferFunctionThatCarriesItOnEveryGlRenderer) {
#if VOLREN_WITH_GL
    static std::string reason;
    static const std::unique_ptr<GlContext> context = test::context_or_skip(std::nullopt, reason);
    if (!context) GTEST_SKIP() << "no OpenGL 4.5 context: " << reason;
    for (const RendererKind kind : {RendererKind::glray, RendererKind::gl3d, RendererKind::gl2d}) {
        // GLSL's opacity_over (shaders/opacity.glsl: log and exp in float, a series below 0.01) against the table
        // built in double: measured below 2e-6; 1e-4 is float's budget over the samples and still catches a
        // factor off by 1e-2.
        expect_equivalent(
            kind,
            [&](const Scene& scene) {
                GlRenderer renderer(scene, *context);
                return renderer.render(resolve_camera(scene), scene.image, {});
            },
            1e-4);
    }
#else
    GTEST_SKIP() << "built without GL (VOLREN_WITH_GL off)";
#endif
}

TEST(GradientOpacity, AZeroFactorLeavesNothingAndIsSkipped) {
    // g = 0 over every magnitude the ramp has (0 up to 5, the ramp's at most 3.91): the background alone, and the
    // macrocells know it (zero_over over each cell's largest magnitude), so no sample is classified.
    Scene scene = ramp_scene(0.5);
    scene.gradient_opacity = GradientOpacity{{{5.0, 0.0}, {6.0, 1.0}}};
    RenderStats stats;
    const Image image = render_cpu(scene, {}, &stats);
    for (const glm::vec4& p : image.pixels()) {
        EXPECT_NEAR(p.r, 0.1, 1e-6);
        EXPECT_EQ(p.a, 0.0f);
    }
    EXPECT_EQ(stats.samples, 0u);
    EXPECT_GT(stats.samples_skipped, 1000u);
    // The factor rising only above the ramp's magnitudes never skips a sample that counts: skipping on and off give
    // the same image bit for bit with a factor that varies across the ramp's magnitudes.
    scene.gradient_opacity = GradientOpacity{{{2.0, 0.0}, {3.5, 1.0}}};
    const Image skipped = render_cpu(scene);
    scene.sampling.empty_space_skipping = false;
    const Image marched = render_cpu(scene);
    EXPECT_EQ(largest_difference(skipped, marched), 0.0);
    EXPECT_GT(drawn_fraction(skipped, scene.image.background), 0.2);
}

TEST(GradientOpacity, EditingItOnALiveRendererEqualsANewOne) {
    Scene scene = ramp_scene(0.3);
    scene.gradient_opacity = GradientOpacity{{{0.0, 0.2}, {4.0, 1.0}}};
    CpuRaycaster raycaster(scene);
    const Camera camera = resolve_camera(scene);
    Scene edited = scene;
    edited.gradient_opacity = GradientOpacity{{{0.0, 1.0}, {4.0, 0.1}}};
    raycaster.set_transfer_functions(edited.transfer_function, std::nullopt, edited.gradient_opacity);
    EXPECT_EQ(largest_difference(raycaster.render(camera, scene.image), render_cpu(edited)), 0.0);
    // Adding or removing it needs a new renderer (its gradients and kernel variant): refused, the renderer unchanged.
    EXPECT_THROW(raycaster.set_transfer_functions(edited.transfer_function, std::nullopt, std::nullopt), Error);
    EXPECT_EQ(largest_difference(raycaster.render(camera, scene.image), render_cpu(edited)), 0.0);
}

// ---- The scene file, the writer, the plan, the refusals ---------------------------------------------------------

const std::string base_scene =
    R"({"volume": {"generate": "sphere", "dims": [16, 16, 16]}, "transfer_function": {"points": [{"value": 0, "alpha": 0.2}]})";

std::string error_of(const std::string& extra) {
    try {
        parse_scene(base_scene + ", " + extra + "}", "s.json", {});
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

TEST(GradientOpacity, TheSceneFileReadsWritesAndRefusesIt) {
    const Scene scene = parse_scene(
        base_scene + R"(, "gradient_opacity": {"points": [{"value": 0, "alpha": 0}, {"value": 12.5, "alpha": 0.8}]}})",
        "s.json", {});
    ASSERT_TRUE(scene.gradient_opacity);
    ASSERT_EQ(scene.gradient_opacity->points.size(), 2u);
    EXPECT_EQ(scene.gradient_opacity->points[1].gradient_magnitude, 12.5);
    EXPECT_EQ(scene.gradient_opacity->points[1].alpha, 0.8);
    const Scene again = parse_scene(scene_to_json(scene, "s.json"), "s.json", {});
    ASSERT_TRUE(again.gradient_opacity);
    EXPECT_EQ(again.gradient_opacity->points[1].gradient_magnitude, 12.5);
    EXPECT_EQ(again.gradient_opacity->points[1].alpha, 0.8);
    EXPECT_FALSE(parse_scene(scene_to_json(parse_scene(base_scene + "}", "s.json", {}), "s.json"), "s.json", {})
                     .gradient_opacity);

    EXPECT_NE(error_of(R"("gradient_opacity": {"points": [{"value": 3, "alpha": 1}, {"value": 1, "alpha": 0}]})")
                  .find("gradient_opacity.points.1.value: points must be sorted by gradient magnitude"),
              std::string::npos);
    EXPECT_NE(error_of(R"("gradient_opacity": {"points": [{"value": 1, "alpha": 1.5}]})")
                  .find("gradient_opacity.points.0.alpha"),
              std::string::npos);
    EXPECT_NE(error_of(R"("gradient_opacity": {"points": [{"value": -1, "alpha": 1}]})")
                  .find("gradient_opacity.points.0.value"),
              std::string::npos);
    EXPECT_NE(error_of(R"("gradient_opacity": {"points": []})").find("gradient_opacity.points"), std::string::npos);
    EXPECT_NE(
        error_of(R"("gradient_opacity": {"points": [{"value": 1, "alpha": 1}], "scale": 2})").find("gradient_opacity"),
        std::string::npos);
    const std::string points = R"("gradient_opacity": {"points": [{"value": 1, "alpha": 1}]})";
    EXPECT_NE(error_of(points + R"(, "classification": "preintegrated")")
                  .find("gradient_opacity: is not available with classification preintegrated"),
              std::string::npos);
    EXPECT_NE(error_of(points + R"(, "optics": "maximum_intensity")")
                  .find("gradient_opacity: scales the opacity of composited samples: optics maximum_intensity"),
              std::string::npos);
    EXPECT_NE(error_of(points + R"(, "sampling": {"max_error": 0.01})")
                  .find("sampling.max_error: was calibrated without gradient opacity"),
              std::string::npos);
    Scene two_dimensional = scene;
    two_dimensional.transfer_function_2d = IsovalueContours{{IsovalueSurface{}}};
    const auto unsupported = unsupported_setting(two_dimensional, RendererKind::cpu);
    ASSERT_TRUE(unsupported);
    EXPECT_NE(unsupported->message().find("gradient_opacity: needs a 1d transfer function"), std::string::npos);
}

TEST(GradientOpacity, ThePlanComputesGradientsForItAndNamesItsTable) {
    Scene scene = ramp_scene(0.3);
    const RenderPlan without = make_render_plan(scene);
    EXPECT_FALSE(without.gradients);  // unshaded, 1D: no gradients
    EXPECT_FALSE(without.stage("gradient_opacity_table"));
    scene.gradient_opacity = flat_over_the_ramp;
    const RenderPlan with = make_render_plan(scene);
    EXPECT_TRUE(with.gradients);
    ASSERT_TRUE(with.stage("gradients"));
    EXPECT_NE(with.stage("gradients")->why.find("gradient opacity"), std::string::npos);
    ASSERT_TRUE(with.stage("gradient_opacity_table"));
    EXPECT_TRUE(with.stage("gradient_opacity_table")->runs);
    EXPECT_EQ(with.stage("gradient_opacity_table")->estimated_bytes, gradient_opacity_entries * sizeof(float));
}

}  // namespace
}  // namespace volren
