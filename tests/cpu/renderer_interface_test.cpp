// The CPU raycaster through the Renderer interface: every combination the capability table allows renders,
// every other is refused with the table's message, and new transfer functions give the image a new renderer gives.
#include <cmath>

#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/cpu/raycaster.h>
#include <volren/renderers/make_renderer.h>

#include "support/capability_grid.h"

namespace volren {
namespace {

// Finite and non-negative; within [0, 1] except for emission, which adds light without attenuating it (eq. 3.4).
bool finite_in_range(const Image& image, bool bounded_by_one) {
    for (const glm::vec4& p : image.pixels())
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(p[c]) || p[c] < 0.0f || (bounded_by_one && p[c] > 1.0f)) return false;
    return true;
}

double max_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t n = 0; n < a.pixels().size(); ++n)
        for (int c = 0; c < 4; ++c)
            worst = std::max(worst, double(std::abs(a.pixels()[n][c] - b.pixels()[n][c])));
    return worst;
}

TEST(CpuRendererCapabilities, WhatTheTableAllowsRendersAndTheRestIsRefusedWithItsMessage) {
    for (const test::CapabilityCase& c : test::capability_grid()) {
        const Scene scene = test::capability_scene(c);
        const auto unsupported = unsupported_setting(scene, RendererKind::cpu);
        if (unsupported) {
            try {
                CpuRaycaster raycaster(scene);
                ADD_FAILURE() << c.name() << ": the table refuses it (" << unsupported->message()
                              << ") but the renderer did not";
            } catch (const Error& e) {
                EXPECT_EQ(std::string(e.what()), unsupported->message()) << c.name();
            }
            continue;
        }
        const std::unique_ptr<Renderer> renderer = make_renderer(scene);
        EXPECT_EQ(renderer->kind(), RendererKind::cpu);
        const Image image = renderer->render(resolve_camera(scene), scene.image);
        EXPECT_TRUE(finite_in_range(image, c.optics != Optics::emission)) << c.name();
    }
}

TEST(MakeRenderer, AGlRendererNeedsAContext) {
    Scene scene =
        test::capability_scene({Classification::post, Filter::trilinear, Optics::emission_absorption, false, false});
    scene.renderer = RendererKind::glray;
    try {
        make_renderer(scene);
        FAIL() << "no context";
    } catch (const Error& e) {
        const std::string expected = has_gl_renderers()
                                         ? "renderer glray: needs an OpenGL context"
                                         : "renderer glray: this build has no OpenGL backend (VOLREN_WITH_GL=OFF)";
        EXPECT_EQ(std::string(e.what()), expected);
    }
}

// A function that differs from the scene's in colour, opacity and transparent range (more of the volume is
// empty, so the macrocells' classification changes too).
TransferFunction1D edited_function(const TransferFunction1D& original) {
    TransferFunction1D edited = original;
    edited.points = {{0.0, {0.0, 0.0, 0.0}, 0.0}, {140.0, {0.2, 0.4, 1.0}, 0.0}, {255.0, {1.0, 1.0, 0.2}, 0.9}};
    return edited;
}

struct EditCase {
    const char* name;
    Classification classification;
    Optics optics;
    bool shadows;
    bool two_dimensional;
};

class TransferFunctionEdit : public ::testing::TestWithParam<EditCase> {};

TEST_P(TransferFunctionEdit, RendersWhatANewRendererRendersBitForBit) {
    const EditCase& c = GetParam();
    Scene scene = test::capability_scene({c.classification, Filter::trilinear, c.optics, c.two_dimensional, c.shadows});
    scene.image.width = scene.image.height = 48;
    if (c.shadows) scene.shading->headlight = false, scene.shading->light_direction = {0.6, 0.0, 0.8};
    CpuRaycaster raycaster(scene);
    RenderStats before;
    const Camera camera = resolve_camera(scene);
    const Image first = raycaster.render(camera, scene.image, {}, &before);

    Scene edited = scene;
    edited.transfer_function = edited_function(scene.transfer_function);
    if (c.two_dimensional) edited.transfer_function_2d = IsovalueContours{{{200.0, {0.2, 0.9, 0.4}, 0.6, 2.0}}};
    raycaster.set_transfer_functions(edited.transfer_function, edited.transfer_function_2d, edited.gradient_opacity);
    RenderStats after;
    const Image changed = raycaster.render(camera, scene.image, {}, &after);
    const Image expected = CpuRaycaster(edited).render(camera, edited.image);
    EXPECT_EQ(max_difference(changed, expected), 0.0) << "the edited renderer renders a new renderer's image";
    EXPECT_GT(max_difference(changed, first), 0.01) << "and the edit shows";

    // The volume's stages were not run again: the same measurements, while the tables were rebuilt.
    auto stage = [](const RenderStats& stats, const std::string& name) -> const StageMeasurement* {
        for (const StageMeasurement& s : stats.stages)
            if (s.name == name) return &s;
        return nullptr;
    };
    const StageMeasurement* gradients_before = stage(before, "gradients");
    const StageMeasurement* gradients_after = stage(after, "gradients");
    ASSERT_EQ(gradients_before != nullptr, gradients_after != nullptr);
    if (gradients_before) {
        EXPECT_EQ(gradients_before->seconds, gradients_after->seconds) << "gradients kept";
    }
    EXPECT_EQ(stage(before, "value_range")->seconds, stage(after, "value_range")->seconds);
}

INSTANTIATE_TEST_SUITE_P(
    Pipelines, TransferFunctionEdit,
    ::testing::Values(EditCase{"post", Classification::post, Optics::emission_absorption, false, false},
                      EditCase{"pre", Classification::pre, Optics::emission_absorption, false, false},
                      EditCase{"pre_grey", Classification::pre_grey, Optics::emission_absorption, false, false},
                      EditCase{"preintegrated", Classification::preintegrated, Optics::emission_absorption, false,
                               false},
                      EditCase{"post_shadows", Classification::post, Optics::emission_absorption, true, false},
                      EditCase{"pre_shadows", Classification::pre, Optics::emission_absorption, true, false},
                      EditCase{"post_2d", Classification::post, Optics::emission_absorption, false, true},
                      EditCase{"absorption", Classification::post, Optics::absorption, false, false},
                      EditCase{"maximum_intensity", Classification::post, Optics::maximum_intensity, false, false}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(TransferFunctionEdit, AChangeOfKindIsRefusedAndLeavesTheRendererAsItWas) {
    const Scene scene =
        test::capability_scene({Classification::post, Filter::trilinear, Optics::emission_absorption, false, false});
    CpuRaycaster raycaster(scene);
    const Camera camera = resolve_camera(scene);
    const Image before = raycaster.render(camera, scene.image);
    const std::optional<TransferFunction2D> contours = IsovalueContours{{{128.0, {1.0, 1.0, 1.0}, 0.8, 1.5}}};
    try {
        raycaster.set_transfer_functions(scene.transfer_function, contours, std::nullopt);
        FAIL() << "1d to 2D";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "transfer_function: cannot change from a 1d function to a 2D one in renderer "
                  "cpu (make a new renderer)");
    }
    EXPECT_EQ(max_difference(raycaster.render(camera, scene.image), before), 0.0);
}

TEST(TransferFunctionEdit, AnErrorBudgetSceneIsPlannedAgain) {
    // sampling.max_error's step depends on the transfer function (its pilot measures it): the edited renderer
    // chooses the step a new one chooses.
    Scene scene =
        test::capability_scene({Classification::post, Filter::trilinear, Optics::emission_absorption, false, false});
    scene.sampling_max_error = 0.01;
    CpuRaycaster raycaster(scene);
    Scene edited = scene;
    edited.transfer_function = edited_function(scene.transfer_function);
    raycaster.set_transfer_functions(edited.transfer_function, std::nullopt, std::nullopt);
    const CpuRaycaster fresh(edited);
    EXPECT_EQ(raycaster.plan().step, fresh.plan().step);
    const Camera camera = resolve_camera(edited);
    EXPECT_EQ(max_difference(raycaster.render(camera, edited.image), fresh.render(camera, edited.image)), 0.0);
}

}  // namespace
}  // namespace volren
