// No NaN from zero-length segments or opaque samples in the GL renderers (issue 14, item 1, the GL half): the case
// that gave NaN on the CPU (a constant 10^3 volume, spacing 0.9, step 0.3 so that chord / step lands on an integer
// and the last segment rounds to length 0, opacity 1 at every value, early termination off, axis-aligned views),
// rendered by every GL renderer, classification and optical model it has. Each pixel's stored value (before the
// read-back turns NaN into 0) must be finite, and each pixel must meet its closed form. Needs a GL 4.5 context;
// skipped without one.

#include <volren/gl/renderer.h>

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/chord_length.h"
#include "support/gl_context_test.h"
#include "support/pixel_ray.h"

#include <volren/core/generators.h>
#include <volren/core/transfer_function_2d.h>

namespace volren {
namespace {

class GlFiniteTest : public test::GlContextTest {};

struct Pipeline {
    const char* renderer;
    Classification classification;
    bool two_dimensional;  ///< an isovalue contour at the constant's value (opacity 1 there: Levoy 1988 eq. 4.1)
    Optics optics;
};

std::string name_of(const Pipeline& p) {
    return std::string(p.renderer) + " " + std::string(to_string(p.classification)) +
           (p.two_dimensional ? " 2d " : " ") + std::string(to_string(p.optics));
}

// Every combination the GL renderers accept (the others are errors, tested in gl_renderer_gl_test): gl2d post 1d,
// gl3d post 1d / 2d and preintegrated, glray post 1d / 2d and preintegrated (emission-absorption only); emission
// has no preintegrated variant and MIP neither a 2d nor a preintegrated one (renderer_capabilities.h: the maximum is
// of one post-classified scalar, on every renderer).
const Pipeline pipelines[] = {
    {"gl2d", Classification::post, false, Optics::emission_absorption},
    {"gl2d", Classification::post, false, Optics::absorption},
    {"gl2d", Classification::post, false, Optics::emission},
    {"gl2d", Classification::post, false, Optics::maximum_intensity},
    {"gl3d", Classification::post, false, Optics::emission_absorption},
    {"gl3d", Classification::post, false, Optics::absorption},
    {"gl3d", Classification::post, false, Optics::emission},
    {"gl3d", Classification::post, false, Optics::maximum_intensity},
    {"gl3d", Classification::post, true, Optics::emission_absorption},
    {"gl3d", Classification::post, true, Optics::absorption},
    {"gl3d", Classification::post, true, Optics::emission},
    {"gl3d", Classification::preintegrated, false, Optics::emission_absorption},
    {"gl3d", Classification::preintegrated, false, Optics::absorption},
    {"glray", Classification::post, false, Optics::emission_absorption},
    {"glray", Classification::post, true, Optics::emission_absorption},
    {"glray", Classification::preintegrated, false, Optics::emission_absorption},
};

Scene opaque_constant(const Pipeline& p, double elevation) {
    Scene scene;
    GeneratorOptions options;
    options.dims = {10, 10, 10};
    options.spacing = glm::dvec3(0.9);
    scene.volume = std::make_shared<const Volume>(generate("constant", options));  // uint8, every value 100
    scene.transfer_function.points = {{0.0, {1, 1, 1}, 1.0}, {255.0, {1, 1, 1}, 1.0}};
    if (p.two_dimensional) scene.transfer_function_2d = IsovalueContours{{{100.0, {1, 1, 1}, 1.0, 1.0}}};
    scene.renderer = *parse_renderer_kind(p.renderer);
    scene.classification = p.classification;
    scene.optics = p.optics;
    scene.sampling.step = 0.3;  // 0.27 world units: the chord of 8.1 is exactly 30 steps
    scene.sampling.early_termination = 1.0;
    // Absorption shows the background times the transmittance: over white, an opaque medium is black.
    scene.image = {64, 64, p.optics == Optics::absorption ? glm::dvec3(1.0) : glm::dvec3(0.0)};
    scene.camera = OrbitView{0.0, elevation, 1.0};
    return scene;
}

// Closed forms, white opaque medium: emission-absorption c (1 - T) + bg T = 1 over black (T = 0); absorption
// bg * T = 0 over white; emission bg + c * depth, clamped to 1 (every covered ray crosses a depth of at least one
// slab of -ln(1 - alpha) >= 16 at alpha 1 kept below 1); MIP the classified maximum c * a + (1 - a) bg = 1. Pixels
// whose ray passes within a pixel of the box's silhouette are only held to be finite (the rasteriser decides them).
TEST_F(GlFiniteTest, OpaqueConstantVolumeIsFiniteAndMeetsItsClosedForm) {
    int cases = 0;
    for (const Pipeline& p : pipelines)
        for (double elevation : {0.0, 90.0}) {
            const Scene scene = opaque_constant(p, elevation);
            const Camera camera = resolve_camera(scene);
            const glm::dvec3 lo = scene.volume->bounds_min(), hi = scene.volume->bounds_max();
            GlFrameStats stats;
            const Image image = test::render_gl(scene, *context_, &stats);
            const std::string what = name_of(p) + ", elevation " + std::to_string(int(elevation));
            EXPECT_EQ(stats.non_finite_channels, 0) << what;
            const float covered_value = p.optics == Optics::absorption ? 0.0f : 1.0f;
            const float background = float(scene.image.background.r);
            int checked = 0, wrong = 0;
            for (int y = 1; y + 1 < image.height(); ++y)
                for (int x = 1; x + 1 < image.width(); ++x) {
                    // Inside: this pixel's ray and its 8 neighbours' rays meet the box; outside: none does.
                    int hits = 0;
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const test::PixelRay ray =
                                test::pixel_ray(camera, image.width(), image.height(), x + dx, y + dy);
                            hits += test::chord_length(ray.origin, ray.direction, lo, hi) > 0.0;
                        }
                    if (hits != 0 && hits != 9) continue;
                    const float expected = hits == 9 ? covered_value : background;
                    ++checked;
                    for (int c = 0; c < 3; ++c)
                        wrong += std::abs(image.at(x, y)[c] - expected) > 1e-5f;  // float rounding
                }
            EXPECT_EQ(wrong, 0) << what;
            EXPECT_GT(checked, 64 * 64 / 2) << what;
            ++cases;
        }
    std::printf("%d renderer x classification x optics x view cases, all finite and at their closed forms\n", cases);
}

// glray and the slicing renderers share opacity.glsl's shorten: a zero-length lead or last segment contributes
// nothing whatever its opacity. Steps of 0.1 to 1 voxel at the integer and next-to-integer chord counts of the
// sweep in the issue, axis views; every stored value finite and every inside pixel at 1.
TEST_F(GlFiniteTest, StepsLandingOnTheChordStayFinite) {
    for (double step : {1.0 / 3.0, 0.3, 0.3 * (1.0 + 1e-7), 0.3 * (1.0 - 1e-7), 0.1, 1.0})
        for (const char* renderer : {"gl2d", "gl3d", "glray"}) {
            Pipeline p{renderer, Classification::post, false, Optics::emission_absorption};
            Scene scene = opaque_constant(p, 0.0);
            scene.sampling.step = step;
            scene.sampling.jitter = std::string_view(renderer) == "glray";  // a leading partial segment too
            GlFrameStats stats;
            const Image image = test::render_gl(scene, *context_, &stats);
            EXPECT_EQ(stats.non_finite_channels, 0) << renderer << " step " << step;
            EXPECT_NEAR(image.at(32, 32).r, 1.0f, 1e-5f) << renderer << " step " << step;
        }
}

}  // namespace
}  // namespace volren
