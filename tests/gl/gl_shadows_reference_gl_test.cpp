// gl3d's half-angle shadows and glray's light volume against the brute-force eq. 3.7 (a ray to the light per
// sample, tests/support/shadow_reference.h), at each shadows quality, with the light on the viewer's side and from
// behind. The CPU's half: tests/cpu/shadows_reference_test.cpp. Needs a GL 4.5 context: skipped without one.

#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include <volren/gl/renderer.h>
#include <volren/cpu/raycaster.h>

#include "support/gl_context_test.h"
#include "support/image_checks.h"
#include "support/shadow_reference.h"

namespace volren {
namespace {

using test::LightSide;
using test::ShadowScene;

// gl3d's RMSE limits against the reference, per scene and quality (high, medium, low): about 1.3 times the worse
// light side measured (llvmpipe). What they allow:
// - the floor without shadows, higher than the CPU's (slices at 1/4 voxel along the half vector and the 1D table:
//   0.0046 / 0.0045 on the occluder, 0.0012 / 0.0015 on the blob), which shadows mostly darken;
// - the light buffer (a texel per 1, 2 or 4 voxels, read bilinearly) rounding the shadow's edge, and each slice's
//   own half slab sqrt(1 - alpha) (a midpoint rule along the light at the sampling step: exact for a medium
//   constant over the slab). gl3d classifies the interpolated value at every slice, as eq. 3.7 does, so the slab's
//   edges cost it nothing: occluder 0.0032 / 0.0028 (high), 0.0051 / 0.0050 (low); blob 0.0008 / 0.0007,
//   0.0011 / 0.0011, 0.0025 / 0.0024;
// - at medium on the occluder, whose slab and layer reach the box's y faces (parallel to the light there), the
//   texels just outside the slices' polygons are never drawn by the light pass and stay at transmittance 1, and the
//   bilinear read mixes them into the samples on those faces: a bright line along two faces (max 0.17 / 0.12,
//   RMSE 0.0098 / 0.0079). It depends on where the texel grid falls against the faces (high and low: max 0.012 to
//   0.029); not fixed here (docs/effects.md, section 2).
double gl3d_rmse_limit(ShadowScene scene, Shadows::Quality quality) {
    const int q = static_cast<int>(quality);
    constexpr double occluder[3] = {0.0042, 0.013, 0.0067}, blob[3] = {0.0011, 0.0015, 0.0033};
    return scene == ShadowScene::occluder ? occluder[q] : blob[q];
}

class GlShadowsReferenceTest : public test::GlContextTest, public ::testing::WithParamInterface<test::ShadowCase> {};

// gl3d within gl3d_rmse_limit and glray within the CPU's light_volume_rmse_limit (it sweeps the same light volume;
// gl_shadows_gl_test.cpp holds it to the CPU's image within 2e-5). Prints the table of docs/effects.md, section 2.
TEST_P(GlShadowsReferenceTest, RenderersMeetEq37) {
    const test::ShadowCase& c = GetParam();
    Scene scene = test::shadow_scene(c.scene, c.side);
    const auto [unlit_reference, lit_reference] = test::reference_images(scene);
    for (const char* renderer : {"gl3d", "glray"}) {
        scene.renderer = *parse_renderer_kind(renderer);
        Scene unlit = scene;
        unlit.shadows.reset();
        const Image unlit_image = test::render_gl(unlit, *context_);
        std::printf("%s %s %s no shadows: RMSE %.4f max %.4f\n", name(c.scene), name(c.side), renderer,
                    test::rmse(unlit_reference, unlit_image), test::max_rgb_difference(unlit_reference, unlit_image));
        for (Shadows::Quality quality : {Shadows::Quality::high, Shadows::Quality::medium, Shadows::Quality::low}) {
            scene.shadows = Shadows{quality};
            const Image image = test::render_gl(scene, *context_);
            const double error = test::rmse(lit_reference, image);
            const std::string quality_name(to_string(quality));
            std::printf("%s %s %s %s: RMSE %.4f max %.4f\n", name(c.scene), name(c.side), renderer,
                        quality_name.c_str(), error, test::max_rgb_difference(lit_reference, image));
            const double limit = scene.renderer == RendererKind::gl3d ? gl3d_rmse_limit(c.scene, quality)
                                                                      : test::light_volume_rmse_limit(c.scene, quality);
            const std::string case_name = std::string("shadows_reference_") + renderer + "_" + name(c.scene) + "_" +
                                          name(c.side) + "_" + quality_name;
            EXPECT_LE(error, limit) << renderer << " " << quality_name << ": "
                                    << test::write_comparison_images(case_name, lit_reference, image);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, GlShadowsReferenceTest, ::testing::ValuesIn(test::shadow_cases),
                         test::shadow_case_name);

}  // namespace
}  // namespace volren
