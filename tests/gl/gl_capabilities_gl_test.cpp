// The GL renderers against the capability table (renderer_capabilities.h): every combination it allows renders
// finite pixels through make_renderer, every other is refused with the table's message. Skipped without a context.
#include <cmath>

#include <gtest/gtest.h>

#include <volren/core/error.h>
#include <volren/core/renderer_capabilities.h>
#include <volren/renderers/make_renderer.h>

#include "support/capability_grid.h"
#include "support/gl_context_test.h"

namespace volren {
namespace {

class GlCapabilities : public test::GlContextTest {};

TEST_F(GlCapabilities, WhatTheTableAllowsRendersAndTheRestIsRefusedWithItsMessage) {
    int rendered = 0;
    for (RendererKind kind : {RendererKind::gl2d, RendererKind::gl3d, RendererKind::glray}) {
        for (const test::CapabilityCase& c : test::capability_grid()) {
            Scene scene = test::capability_scene(c);
            scene.renderer = kind;
            const std::string name = std::string(to_string(kind)) + " " + c.name();
            const auto unsupported = unsupported_setting(scene, kind);
            if (unsupported) {
                try {
                    GlRenderer renderer(scene, *context_);
                    ADD_FAILURE() << name << ": the table refuses it (" << unsupported->message()
                                  << ") but the renderer did not";
                } catch (const Error& e) {
                    EXPECT_EQ(std::string(e.what()), unsupported->message()) << name;
                }
                continue;
            }
            const std::unique_ptr<Renderer> renderer = make_renderer(scene, context_);
            EXPECT_EQ(renderer->kind(), kind);
            RenderStats stats;
            const Image image = renderer->render(resolve_camera(scene), scene.image, {}, &stats);
            ASSERT_TRUE(stats.gl) << name << ": a GL renderer reports its GL figures";
            EXPECT_EQ(stats.gl->non_finite_channels, 0) << name;
            for (const glm::vec4& p : image.pixels())
                for (int channel = 0; channel < 4; ++channel)
                    // Emission adds light without attenuating it (eq. 3.4): it alone may exceed 1.
                    ASSERT_TRUE(std::isfinite(p[channel]) && p[channel] >= 0.0f &&
                                (c.optics == Optics::emission || p[channel] <= 1.0f))
                        << name;
            ++rendered;
        }
    }
    EXPECT_EQ(rendered, 8 + 28 + 21);  // renderer_capabilities_test.cpp counts them from the documented table
}

TEST_F(GlCapabilities, ATableBeyondTheTextureBufferLimitIsRefusedBeforeItIsBuilt) {
    // 20000^2 = 4e8 entries: beyond any GL_MAX_TEXTURE_BUFFER_SIZE (the parser caps the resolution at 4096; a scene
    // built in code does not go through it). Refused by name, and before the 6.4 GB table would be built.
    for (RendererKind kind : {RendererKind::gl3d, RendererKind::glray}) {
        Scene scene = test::capability_scene(
            {Classification::preintegrated, Filter::trilinear, Optics::emission_absorption, false, false});
        scene.renderer = kind;
        scene.preintegration.resolution = 20000;
        try {
            GlRenderer renderer(scene, *context_);
            ADD_FAILURE() << to_string(kind) << ": no refusal";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()).rfind("preintegration.resolution: a table of 400000000 entries exceeds "
                                                  "GL_MAX_TEXTURE_BUFFER_SIZE",
                                                  0),
                      0u)
                << to_string(kind) << ": " << e.what();
        }
    }
}

}  // namespace
}  // namespace volren
