// The GL renderers' precision limits (issue 14, item 6): MIP's maximum kept in the render target, measured against the
// CPU's MIP of the same table. Needs a GL 4.5 context; skipped without one.

#include <volren/gl/renderer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "support/gl_context_test.h"
#include "support/pixel_ray.h"

#include <volren/core/generators.h>

namespace volren {
namespace {

class GlPrecisionTest : public test::GlContextTest {};

// A float32 ramp 0..255 along x, seen along z: each pixel's maximum is its column's value, 96 distinct values.
// The transfer function's colour rises linearly over the range, so a maximum off by d of the range is a colour off
// by d. The CPU's MIP classifies the same maximum with the same table: what is left is the target's precision.
// Before (the target of gl.framebuffer kept the maximum as 1 + t): rgba16f max 9.7e-4 (2^-10 of the range), rgba8
// 0.99 (the 8-bit target clamps 1 + t to 1, which reads as "nothing drawn"; it was refused); now 32-bit float
// whatever gl.framebuffer says: measured 3.5e-5 (llvmpipe, 2026-12-18), the float 1 + t's rounding (2^-23 of [1, 2])
// moving the maximum against the CPU's double arithmetic.
TEST_F(GlPrecisionTest, MaximumIntensityKeepsTheMaximumInFloat) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {96, 8, 8};
    options.type = ScalarType::float32;
    scene.volume = std::make_shared<const Volume>(generate("ramp", options));
    scene.transfer_function.points = {{0.0, {0, 0, 0}, 1.0}, {255.0, {1, 1, 1}, 1.0}};
    scene.optics = Optics::maximum_intensity;
    scene.sampling.early_termination = 1.0;
    scene.image = {96, 8, {0, 0, 0}};
    scene.camera = test::orthographic_camera({47.5, 3.5, 100.0}, {47.5, 3.5, 0.0}, 8.0);
    const Image cpu = render_cpu(scene);
    for (const char* renderer : {"gl2d", "gl3d"})
        for (auto format : {GlOptions::Framebuffer::rgba8, GlOptions::Framebuffer::rgba16f}) {
            scene.renderer = *parse_renderer_kind(renderer);
            scene.gl.framebuffer = format;
            GlFrameStats stats;
            const Image gl = test::render_gl(scene, *context_, &stats);
            // Inside pixels only: the outermost rows and columns lie on the box's faces (rasteriser's choice).
            double error = 0.0;
            for (int y = 1; y + 1 < gl.height(); ++y)
                for (int x = 1; x + 1 < gl.width(); ++x)
                    for (int c = 0; c < 3; ++c)
                        error = std::max(error, double(std::abs(gl.at(x, y)[c] - cpu.at(x, y)[c])));
            std::printf("%s MIP, gl.framebuffer %s: target %s, max difference from the CPU %.2e\n", renderer,
                        std::string(to_string(format)).c_str(), stats.framebuffer.c_str(), error);
            EXPECT_EQ(stats.framebuffer, "rgba32f");
            EXPECT_LT(error, 1e-4) << renderer;  // 3x the float rounding measured; 10x below the half float's 9.7e-4
        }
}

}  // namespace
}  // namespace volren
